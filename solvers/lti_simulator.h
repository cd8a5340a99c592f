#pragma once
// Generic discrete-time LTI simulator for user-supplied matrices (docs/design.md §1 solvers/), in either form
//   descriptor:  E x_{k+1} = F x_k + G u_k + H u_{k+1},  y_k = C x_k + D u_k + P u_{k+1}
//   explicit:    x_{k+1} = A x_k + B u_k + R u_{k+1},    y_k = C x_k + D u_k + P u_{k+1}
// (docs/plant.md §2.5). E is LU-factorised once; the explicit form of a descriptor system is
// A = E⁻¹F, B = E⁻¹G, R = E⁻¹H. Empty E means I; empty H, D, P mean 0. The output at the last
// sample needs u_{T+1}, which is not given: it is taken as u_T (hold, default) or 0.
#include <Eigen/Dense>
#include <string>

#include "core/dataset.h"
#include "core/trajectory.h"

namespace snaprom {

struct DescriptorSystem {
  Eigen::MatrixXd E, F, G, H, C, D, P;
};

enum class LastInput { hold, zero };

struct LtiSimulationOptions {
  LastInput last_input = LastInput::hold;  // u_{T+1} for y_T when P ≠ 0
  bool check_finite = true;                // NumericalError naming the sample when x becomes NaN/Inf
};

class LtiSimulator {
 public:
  // Throws InputError naming the matrix and its dimension when sizes disagree, NumericalError when
  // E is singular.
  explicit LtiSimulator(const DescriptorSystem& sys);
  explicit LtiSimulator(const LinearModel& model);

  Eigen::Index nx() const { return A_.rows(); }
  Eigen::Index nu() const { return B_.cols(); }
  Eigen::Index ny() const { return C_.rows(); }
  // The explicit operators (A, B, R, C, D, P; R, D, P zero-filled when absent).
  LinearModel explicitModel() const;

  // U: n_u × (T+1); x0 empty = 0. Returns x, u, y for k = 0..T.
  Trajectory simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                      const Eigen::Ref<const Eigen::VectorXd>& x0 = Eigen::VectorXd(),
                      const LtiSimulationOptions& options = {}) const;

  // Consistent steady state x = (I − A)⁻¹ (B + R) u0 (NumericalError if I − A is singular).
  Eigen::VectorXd steadyState(const Eigen::Ref<const Eigen::VectorXd>& u0) const;

 private:
  Eigen::MatrixXd A_, B_, R_, C_, D_, P_;
  void checkAndFill(const std::string& what);
};

// A = E⁻¹F, B = E⁻¹G, R = E⁻¹H with the same C, D, P.
LinearModel toExplicit(const DescriptorSystem& sys);

}  // namespace snaprom
