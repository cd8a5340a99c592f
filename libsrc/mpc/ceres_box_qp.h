#pragma once
// Ceres backend for the box-constrained QP of box_qp.h, used to cross-check the own solver and as the
// template for nonlinear MPC extensions. The QP   min ½ xᵀHx + fᵀx, lb ≤ x ≤ ub   is written as the
// bounded least-squares problem   min ½‖R x − b‖²  with H = RᵀR (upper Cholesky factor R) and
// b = −R⁻ᵀ f, which has the same minimiser (the objectives differ by the constant ½‖b‖²); the bounds
// become Problem::SetParameterLowerBound / SetParameterUpperBound on the single parameter block.
// Ceres' bounded minimiser can stall on the boundary (ceres-solver issue #187); solve() then holds the
// variables that sit on a bound with a correctly signed multiplier and solves again (a few rounds).
// Same setup-once / update / warm start / solve interface as BoxQpSolver; unlike it this backend
// allocates in every solve (Ceres builds its problem and workspaces).
#include <Eigen/Dense>
#include <string>

namespace snaprom {

struct CeresBoxQpOptions {
  // Levenberg–Marquardt iterations. Bounds are handled by Ceres' projected trust-region steps, which
  // need a few dozen iterations when many bounds are active.
  int max_iterations = 1000;
  // Ceres convergence tolerances, set far below the 1e-7 agreement the cross-check asks for.
  double function_tolerance = 1e-20;
  double gradient_tolerance = 1e-20;
  double parameter_tolerance = 1e-16;
  // The solve is accepted when the projected gradient ‖·‖∞ ≤ kkt_tolerance·(1 + ‖f‖∞ + ‖H‖max(1 + ‖x‖∞)).
  double kkt_tolerance = 1e-12;

  void validate() const;
};

struct CeresBoxQpSummary {
  bool converged = false;  // projected gradient below kkt_tolerance
  int iterations = 0;      // Ceres iterations over all rounds
  int rounds = 0;          // bounded Ceres solves (1 unless the repair of issue #187 was needed)
  double kkt_residual = 0.0;
  double objective = 0.0;  // ½ xᵀHx + fᵀx
  std::string message;     // Ceres' one-line report
  std::string summary() const;
};

class CeresBoxQpSolver {
 public:
  explicit CeresBoxQpSolver(Eigen::Index n, CeresBoxQpOptions options = {});

  Eigen::Index size() const { return n_; }
  // Throws NumericalError if H is not positive definite.
  void setHessian(const Eigen::Ref<const Eigen::MatrixXd>& H);
  void setLinear(const Eigen::Ref<const Eigen::VectorXd>& f);
  void setBounds(const Eigen::Ref<const Eigen::VectorXd>& lb, const Eigen::Ref<const Eigen::VectorXd>& ub);
  void warmStart(const Eigen::Ref<const Eigen::VectorXd>& x0);

  const CeresBoxQpSummary& solve();
  const Eigen::VectorXd& solution() const { return x_; }

 private:
  Eigen::Index n_;
  CeresBoxQpOptions options_;
  Eigen::MatrixXd H_, R_;
  Eigen::VectorXd f_, b_, lb_, ub_, x_;
  bool have_hessian_ = false;
  CeresBoxQpSummary summary_;
};

}  // namespace snaprom
