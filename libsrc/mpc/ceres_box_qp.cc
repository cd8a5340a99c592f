#include "mpc/ceres_box_qp.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace snaprom {

namespace {

// r(x) = R x − b, Jacobian R (constant): the least-squares form of the QP.
class QpResidual final : public ceres::CostFunction {
 public:
  QpResidual(const Eigen::MatrixXd& R, const Eigen::VectorXd& b) : R_(R), b_(b) {
    set_num_residuals(static_cast<int>(R.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(R.cols()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Index n = R_.cols();
    Eigen::Map<const Eigen::VectorXd> x(parameters[0], n);
    Eigen::Map<Eigen::VectorXd> r(residuals, R_.rows());
    r.noalias() = R_ * x - b_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[0],
                                                                                           R_.rows(), n);
      J = R_;
    }
    return true;
  }

 private:
  const Eigen::MatrixXd& R_;
  const Eigen::VectorXd& b_;
};

}  // namespace

void CeresBoxQpOptions::validate() const {
  if (max_iterations < 1)
    throw OptionError("max_iterations", std::to_string(max_iterations), "must be at least 1");
  auto positive = [](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) throw OptionError(name, std::to_string(v), "must be finite and > 0");
  };
  positive("function_tolerance", function_tolerance);
  positive("gradient_tolerance", gradient_tolerance);
  positive("parameter_tolerance", parameter_tolerance);
  positive("kkt_tolerance", kkt_tolerance);
}

std::string CeresBoxQpSummary::summary() const {
  std::ostringstream os;
  os << "Ceres box QP: " << (converged ? "converged" : "not converged") << " after " << iterations
     << " iteration(s) in " << rounds << " round(s), KKT residual " << kkt_residual << ", objective "
     << objective << " (" << message << ")";
  return os.str();
}

CeresBoxQpSolver::CeresBoxQpSolver(Eigen::Index n, CeresBoxQpOptions options) : n_(n), options_(options) {
  if (n < 1) throw InputError("CeresBoxQpSolver: problem size n = " + std::to_string(n) + " must be ≥ 1");
  options_.validate();
  const double inf = std::numeric_limits<double>::infinity();
  H_.setZero(n, n);
  R_.setZero(n, n);
  f_.setZero(n);
  b_.setZero(n);
  lb_.setConstant(n, -inf);
  ub_.setConstant(n, inf);
  x_.setZero(n);
}

void CeresBoxQpSolver::setHessian(const Eigen::Ref<const Eigen::MatrixXd>& H) {
  if (H.rows() != n_ || H.cols() != n_)
    throw InputError("CeresBoxQpSolver::setHessian: H is " + std::to_string(H.rows()) + " × " +
                     std::to_string(H.cols()) + ", expected " + std::to_string(n_) + " × " +
                     std::to_string(n_));
  H_ = H.selfadjointView<Eigen::Lower>();
  Eigen::LLT<Eigen::MatrixXd> llt(H_);
  if (llt.info() != Eigen::Success) {
    have_hessian_ = false;
    throw NumericalError("CeresBoxQpSolver::setHessian: H is not positive definite (Cholesky failed)");
  }
  R_ = llt.matrixU();
  have_hessian_ = true;
}

void CeresBoxQpSolver::setLinear(const Eigen::Ref<const Eigen::VectorXd>& f) {
  if (f.size() != n_)
    throw InputError("CeresBoxQpSolver::setLinear: f has " + std::to_string(f.size()) +
                     " entries, expected " + std::to_string(n_));
  f_ = f;
}

void CeresBoxQpSolver::setBounds(const Eigen::Ref<const Eigen::VectorXd>& lb,
                                 const Eigen::Ref<const Eigen::VectorXd>& ub) {
  if (lb.size() != n_ || ub.size() != n_)
    throw InputError("CeresBoxQpSolver::setBounds: bounds have " + std::to_string(lb.size()) + "/" +
                     std::to_string(ub.size()) + " entries, expected " + std::to_string(n_));
  for (Eigen::Index i = 0; i < n_; ++i)
    if (std::isnan(lb(i)) || std::isnan(ub(i)) || lb(i) > ub(i)) {
      std::ostringstream os;
      os << "CeresBoxQpSolver::setBounds: bound " << i << ": lb = " << lb(i) << ", ub = " << ub(i)
         << " (need lb ≤ ub, not NaN)";
      throw InputError(os.str());
    }
  lb_ = lb;
  ub_ = ub;
}

void CeresBoxQpSolver::warmStart(const Eigen::Ref<const Eigen::VectorXd>& x0) {
  if (x0.size() != n_)
    throw InputError("CeresBoxQpSolver::warmStart: x0 has " + std::to_string(x0.size()) +
                     " entries, expected " + std::to_string(n_));
  x_ = x0;
}

namespace {

// One bounded Ceres solve of ½‖Rx − b‖² with the variables in `fixed` held at their current value.
ceres::Solver::Summary ceresSolve(const Eigen::MatrixXd& R, const Eigen::VectorXd& b,
                                  const Eigen::VectorXd& lb, const Eigen::VectorXd& ub,
                                  const std::vector<int>& fixed, const CeresBoxQpOptions& o,
                                  Eigen::VectorXd& x, bool bounded = true) {
  const int n = static_cast<int>(x.size());
  ceres::Problem problem;
  problem.AddResidualBlock(new QpResidual(R, b), nullptr, x.data());
  std::vector<char> is_fixed(static_cast<std::size_t>(n), 0);
  for (int i : fixed) is_fixed[static_cast<std::size_t>(i)] = 1;
  for (int i = 0; i < n; ++i) {
    if (is_fixed[static_cast<std::size_t>(i)] || !bounded) continue;
    if (std::isfinite(lb(i))) problem.SetParameterLowerBound(x.data(), i, lb(i));
    if (std::isfinite(ub(i))) problem.SetParameterUpperBound(x.data(), i, ub(i));
  }
  if (static_cast<int>(fixed.size()) == n) {
    problem.SetParameterBlockConstant(x.data());
  } else if (!fixed.empty()) {
    problem.SetManifold(x.data(), new ceres::SubsetManifold(n, fixed));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  return sum;
}

}  // namespace

const CeresBoxQpSummary& CeresBoxQpSolver::solve() {
  if (!have_hessian_) throw InputError("CeresBoxQpSolver::solve: setHessian was not called");
  // b = −R⁻ᵀ f, so that Rᵀ b = −f and ½‖Rx − b‖² = ½xᵀHx + fᵀx + ½‖b‖².
  b_ = -R_.transpose().triangularView<Eigen::Lower>().solve(f_);
  x_ = x_.cwiseMax(lb_).cwiseMin(ub_);
  summary_ = CeresBoxQpSummary{};
  const double scale =
      1.0 + f_.lpNorm<Eigen::Infinity>() + H_.cwiseAbs().maxCoeff() * (1.0 + x_.lpNorm<Eigen::Infinity>());
  // Ceres' bounded trust-region minimiser can stop at a non-stationary point on the boundary
  // (ceres-solver issue #187: its projected line search follows the unprojected step). Repair round:
  // hold the variables that sit on a bound with a multiplier of the right sign, solve the rest again
  // with bounds; repeat until the projected gradient vanishes.
  std::vector<int> fixed;
  // Projected gradient at x_; also refreshes `fixed` (variables on a bound with a correct multiplier).
  auto kktCheck = [&]() {
    const Eigen::VectorXd g = H_ * x_ + f_;
    double kkt = 0.0;
    fixed.clear();
    for (Eigen::Index i = 0; i < n_; ++i) {
      const bool at_lb = x_(i) <= lb_(i), at_ub = x_(i) >= ub_(i);
      double r = std::abs(g(i));
      if (at_lb && at_ub)
        r = 0.0;
      else if (at_lb)
        r = std::max(0.0, -g(i));
      else if (at_ub)
        r = std::max(0.0, g(i));
      kkt = std::max(kkt, r);
      if ((at_lb && g(i) >= 0.0) || (at_ub && g(i) <= 0.0)) fixed.push_back(static_cast<int>(i));
    }
    summary_.kkt_residual = kkt;
    return kkt <= options_.kkt_tolerance * scale;
  };
  auto run = [&](bool bounded) {
    const auto sum = ceresSolve(R_, b_, lb_, ub_, fixed, options_, x_, bounded);
    summary_.iterations += static_cast<int>(sum.iterations.size());
    summary_.message = sum.message;
    ++summary_.rounds;
  };
  const int rounds = 2 * static_cast<int>(n_) + 5;
  run(true);
  for (int round = 0; round < rounds && !(summary_.converged = kktCheck()); ++round) {
    // Try the held set as the final active set: minimise over the other variables F without bounds,
    // written as ½‖R_F x_F − b_F‖² with H_FF = R_FᵀR_F, whose residual vanishes at the minimiser (so
    // Ceres' cost-decrease test is not lost in rounding, as it is for ½‖Rx − b‖² once bounds are
    // active); accept if that point is feasible.
    std::vector<char> held(static_cast<std::size_t>(n_), 0);
    for (int i : fixed) held[static_cast<std::size_t>(i)] = 1;
    std::vector<Eigen::Index> fr;
    for (Eigen::Index i = 0; i < n_; ++i)
      if (!held[static_cast<std::size_t>(i)]) fr.push_back(i);
    if (fr.empty()) break;
    const Eigen::Index m = static_cast<Eigen::Index>(fr.size());
    Eigen::MatrixXd Hff(m, m);
    Eigen::VectorXd c(m), xf(m);
    for (Eigen::Index a = 0; a < m; ++a) {
      c(a) = f_(fr[a]);
      for (int j : fixed) c(a) += H_(fr[a], j) * x_(j);
      for (Eigen::Index b = 0; b < m; ++b) Hff(a, b) = H_(fr[a], fr[b]);
      xf(a) = x_(fr[a]);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(Hff);
    const Eigen::MatrixXd Rf = llt.matrixU();
    const Eigen::VectorXd bf = -Rf.transpose().triangularView<Eigen::Lower>().solve(c);
    const auto sum = ceresSolve(Rf, bf, Eigen::VectorXd(), Eigen::VectorXd(), {}, options_, xf, false);
    summary_.iterations += static_cast<int>(sum.iterations.size());
    ++summary_.rounds;
    const Eigen::VectorXd keep = x_;
    for (Eigen::Index a = 0; a < m; ++a) x_(fr[a]) = xf(a);
    if ((x_.array() >= lb_.array()).all() && (x_.array() <= ub_.array()).all()) {
      if ((summary_.converged = kktCheck())) break;
    } else {
      x_ = keep;
      kktCheck();
    }
    run(true);
  }
  summary_.objective = 0.5 * x_.dot(H_ * x_) + f_.dot(x_);
  return summary_;
}

}  // namespace snaprom
