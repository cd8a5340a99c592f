#pragma once
// Dense box-constrained convex QP   min ½ xᵀ H x + fᵀ x   s.t.  lb ≤ x ≤ ub   (H symmetric positive
// definite), the problem an MPC step solves (seed 003 eq. (24) condensed). Primal active-set method
// on the bound constraints (Nocedal & Wright, Numerical Optimization, 2nd ed., Algorithm 16.3,
// specialised to bounds): each iteration Cholesky-factors the free block H_FF and either steps to the
// subspace minimiser (stopping at the first blocking bound) or, at a subspace minimiser, releases the
// bound with the most negative multiplier. The solution is exact up to rounding and x is always inside
// the box (assignments, never projections of a violated point).
//
// OSQP-style use: construct once for a size n (allocates every workspace), then per MPC step
// setHessian (only when the model changed) / setLinear / setBounds / warmStart / solve. None of these
// allocate on the heap (tests/mpc/box_qp_alloc_test.cc counts operator new). Pass Eigen vectors and
// matrices (not expressions) so that the Ref arguments bind without a temporary.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace snaprom {

struct BoxQpOptions {
  // Upper bound on active-set iterations; each adds or releases one bound, so a cold start needs about
  // as many iterations as there are active bounds at the solution. A warm start from the shifted
  // previous MPC solution usually needs 1–3.
  int max_iterations = 500;
  // A bound is released when its multiplier is below −dual_tolerance·scale, scale = 1 + ‖f‖∞ +
  // ‖H‖max·‖x‖∞. Relative to the gradient's magnitude; 1e-13 is a few ulps of a well-scaled problem.
  double dual_tolerance = 1e-13;

  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

enum class BoxQpStatus { solved, max_iterations, not_solved };
const char* toString(BoxQpStatus s);

struct BoxQpSummary {
  BoxQpStatus status = BoxQpStatus::not_solved;
  int iterations = 0;
  int active_lower = 0, active_upper = 0;  // bounds active at the solution
  double objective = 0.0;                  // ½ xᵀHx + fᵀx
  double kkt_residual = 0.0;  // ‖projected gradient‖∞ (0 at the exact solution, up to rounding)
  std::string summary() const;
};

class BoxQpSolver {
 public:
  explicit BoxQpSolver(Eigen::Index n, BoxQpOptions options = {});

  Eigen::Index size() const { return n_; }
  const BoxQpOptions& options() const { return options_; }

  // Copies H (n × n, symmetric; the lower triangle is read). Throws NumericalError if H is not
  // positive definite (checked by a Cholesky factorisation).
  void setHessian(const Eigen::Ref<const Eigen::MatrixXd>& H);
  void setLinear(const Eigen::Ref<const Eigen::VectorXd>& f);
  // ±infinity allowed. Throws InputError when lb_i > ub_i or a bound is NaN.
  void setBounds(const Eigen::Ref<const Eigen::VectorXd>& lb, const Eigen::Ref<const Eigen::VectorXd>& ub);
  // Starting point (clamped into the box). Without a call the previous solution is used (0 at first).
  void warmStart(const Eigen::Ref<const Eigen::VectorXd>& x0);

  const BoxQpSummary& solve();
  const Eigen::VectorXd& solution() const { return x_; }
  const BoxQpSummary& summary() const { return summary_; }

 private:
  bool factorFree();  // Cholesky of H_FF into chol_, false if not positive definite
  void solveFree(Eigen::VectorXd& rhs) const;
  void gradient();

  Eigen::Index n_;
  BoxQpOptions options_;
  Eigen::MatrixXd H_, chol_;
  Eigen::VectorXd f_, lb_, ub_, x_, g_, p_, rhs_;
  std::vector<signed char> state_;  // 0 free, −1 at lower, +1 at upper, 2 fixed (lb = ub)
  std::vector<Eigen::Index> free_;
  Eigen::Index nfree_ = 0;
  double h_max_ = 0.0;
  bool have_hessian_ = false;
  BoxQpSummary summary_;
};

}  // namespace snaprom
