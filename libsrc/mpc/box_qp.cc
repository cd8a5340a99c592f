#include "mpc/box_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace snaprom {

void BoxQpOptions::validate() const {
  if (max_iterations < 1)
    throw OptionError("max_iterations", std::to_string(max_iterations), "must be at least 1");
  if (!(dual_tolerance >= 0.0) || !std::isfinite(dual_tolerance))
    throw OptionError("dual_tolerance", std::to_string(dual_tolerance), "must be finite and ≥ 0");
}

const char* toString(BoxQpStatus s) {
  switch (s) {
    case BoxQpStatus::solved:
      return "solved";
    case BoxQpStatus::max_iterations:
      return "max_iterations";
    case BoxQpStatus::not_solved:
      return "not_solved";
  }
  return "not_solved";
}

std::string BoxQpSummary::summary() const {
  std::ostringstream os;
  os << "box QP: " << toString(status) << " after " << iterations << " iteration(s), " << active_lower
     << " lower / " << active_upper << " upper bound(s) active, objective " << objective << ", KKT residual "
     << kkt_residual;
  return os.str();
}

BoxQpSolver::BoxQpSolver(Eigen::Index n, BoxQpOptions options) : n_(n), options_(options) {
  if (n < 1) throw InputError("BoxQpSolver: problem size n = " + std::to_string(n) + " must be ≥ 1");
  options_.validate();
  const double inf = std::numeric_limits<double>::infinity();
  H_.setZero(n, n);
  chol_.setZero(n, n);
  f_.setZero(n);
  lb_.setConstant(n, -inf);
  ub_.setConstant(n, inf);
  x_.setZero(n);
  g_.setZero(n);
  p_.setZero(n);
  rhs_.setZero(n);
  state_.assign(static_cast<std::size_t>(n), 0);
  free_.assign(static_cast<std::size_t>(n), 0);
}

void BoxQpSolver::setHessian(const Eigen::Ref<const Eigen::MatrixXd>& H) {
  if (H.rows() != n_ || H.cols() != n_)
    throw InputError("BoxQpSolver::setHessian: H is " + std::to_string(H.rows()) + " × " +
                     std::to_string(H.cols()) + ", expected " + std::to_string(n_) + " × " +
                     std::to_string(n_));
  h_max_ = 0.0;
  for (Eigen::Index j = 0; j < n_; ++j)
    for (Eigen::Index i = j; i < n_; ++i) {
      const double v = H(i, j);
      H_(i, j) = v;
      H_(j, i) = v;
      h_max_ = std::max(h_max_, std::abs(v));
    }
  nfree_ = n_;
  for (Eigen::Index i = 0; i < n_; ++i) free_[static_cast<std::size_t>(i)] = i;
  if (!factorFree()) {
    have_hessian_ = false;
    throw NumericalError("BoxQpSolver::setHessian: H is not positive definite (Cholesky failed)");
  }
  have_hessian_ = true;
}

void BoxQpSolver::setLinear(const Eigen::Ref<const Eigen::VectorXd>& f) {
  if (f.size() != n_)
    throw InputError("BoxQpSolver::setLinear: f has " + std::to_string(f.size()) + " entries, expected " +
                     std::to_string(n_));
  for (Eigen::Index i = 0; i < n_; ++i) f_(i) = f(i);
}

void BoxQpSolver::setBounds(const Eigen::Ref<const Eigen::VectorXd>& lb,
                            const Eigen::Ref<const Eigen::VectorXd>& ub) {
  if (lb.size() != n_ || ub.size() != n_)
    throw InputError("BoxQpSolver::setBounds: bounds have " + std::to_string(lb.size()) + "/" +
                     std::to_string(ub.size()) + " entries, expected " + std::to_string(n_));
  for (Eigen::Index i = 0; i < n_; ++i) {
    if (std::isnan(lb(i)) || std::isnan(ub(i)) || lb(i) > ub(i)) {
      std::ostringstream os;
      os << "BoxQpSolver::setBounds: bound " << i << ": lb = " << lb(i) << ", ub = " << ub(i)
         << " (need lb ≤ ub, not NaN)";
      throw InputError(os.str());
    }
    lb_(i) = lb(i);
    ub_(i) = ub(i);
  }
}

void BoxQpSolver::warmStart(const Eigen::Ref<const Eigen::VectorXd>& x0) {
  if (x0.size() != n_)
    throw InputError("BoxQpSolver::warmStart: x0 has " + std::to_string(x0.size()) + " entries, expected " +
                     std::to_string(n_));
  for (Eigen::Index i = 0; i < n_; ++i) x_(i) = x0(i);
}

bool BoxQpSolver::factorFree() {
  // Lower Cholesky factor of H_FF in the leading nfree × nfree block of chol_.
  const Eigen::Index m = nfree_;
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Index fj = free_[static_cast<std::size_t>(j)];
    double d = H_(fj, fj);
    for (Eigen::Index k = 0; k < j; ++k) d -= chol_(j, k) * chol_(j, k);
    if (!(d > 0.0)) return false;
    const double ljj = std::sqrt(d);
    chol_(j, j) = ljj;
    for (Eigen::Index i = j + 1; i < m; ++i) {
      double s = H_(free_[static_cast<std::size_t>(i)], fj);
      for (Eigen::Index k = 0; k < j; ++k) s -= chol_(i, k) * chol_(j, k);
      chol_(i, j) = s / ljj;
    }
  }
  return true;
}

void BoxQpSolver::solveFree(Eigen::VectorXd& r) const {
  const Eigen::Index m = nfree_;
  for (Eigen::Index i = 0; i < m; ++i) {
    double s = r(i);
    for (Eigen::Index k = 0; k < i; ++k) s -= chol_(i, k) * r(k);
    r(i) = s / chol_(i, i);
  }
  for (Eigen::Index i = m - 1; i >= 0; --i) {
    double s = r(i);
    for (Eigen::Index k = i + 1; k < m; ++k) s -= chol_(k, i) * r(k);
    r(i) = s / chol_(i, i);
  }
}

void BoxQpSolver::gradient() {
  for (Eigen::Index i = 0; i < n_; ++i) g_(i) = f_(i);
  for (Eigen::Index j = 0; j < n_; ++j) {
    const double xj = x_(j);
    if (xj == 0.0) continue;
    for (Eigen::Index i = 0; i < n_; ++i) g_(i) += H_(i, j) * xj;
  }
}

const BoxQpSummary& BoxQpSolver::solve() {
  if (!have_hessian_) throw InputError("BoxQpSolver::solve: setHessian was not called");
  summary_ = BoxQpSummary{};
  // Feasible start and initial working set from the (warm-start) point.
  for (Eigen::Index i = 0; i < n_; ++i) {
    auto& s = state_[static_cast<std::size_t>(i)];
    if (lb_(i) == ub_(i)) {
      x_(i) = lb_(i);
      s = 2;
    } else if (x_(i) <= lb_(i)) {
      x_(i) = lb_(i);
      s = -1;
    } else if (x_(i) >= ub_(i)) {
      x_(i) = ub_(i);
      s = 1;
    } else {
      s = 0;
    }
  }
  double f_max = 0.0;
  for (Eigen::Index i = 0; i < n_; ++i) f_max = std::max(f_max, std::abs(f_(i)));

  bool at_min = false;
  int it = 0;
  summary_.status = BoxQpStatus::max_iterations;
  while (it < options_.max_iterations) {
    ++it;
    gradient();
    if (!at_min) {
      nfree_ = 0;
      for (Eigen::Index i = 0; i < n_; ++i)
        if (state_[static_cast<std::size_t>(i)] == 0) free_[static_cast<std::size_t>(nfree_++)] = i;
      if (nfree_ > 0) {
        if (!factorFree()) throw NumericalError("BoxQpSolver::solve: free block of H not positive definite");
        for (Eigen::Index a = 0; a < nfree_; ++a) rhs_(a) = -g_(free_[static_cast<std::size_t>(a)]);
        solveFree(rhs_);
        // Longest feasible fraction of the Newton step on the free variables.
        double alpha = 1.0;
        Eigen::Index block = -1;
        signed char side = 0;
        for (Eigen::Index a = 0; a < nfree_; ++a) {
          const Eigen::Index i = free_[static_cast<std::size_t>(a)];
          const double p = rhs_(a);
          if (p < 0.0 && std::isfinite(lb_(i))) {
            const double t = (lb_(i) - x_(i)) / p;
            if (t < alpha) {
              alpha = t;
              block = i;
              side = -1;
            }
          } else if (p > 0.0 && std::isfinite(ub_(i))) {
            const double t = (ub_(i) - x_(i)) / p;
            if (t < alpha) {
              alpha = t;
              block = i;
              side = 1;
            }
          }
        }
        alpha = std::max(alpha, 0.0);
        for (Eigen::Index a = 0; a < nfree_; ++a) {
          const Eigen::Index i = free_[static_cast<std::size_t>(a)];
          x_(i) = std::clamp(x_(i) + alpha * rhs_(a), lb_(i), ub_(i));
        }
        if (block >= 0) {
          x_(block) = side < 0 ? lb_(block) : ub_(block);
          state_[static_cast<std::size_t>(block)] = side;
          continue;
        }
      }
      at_min = true;
      continue;  // gradient at the subspace minimiser, then the multiplier test
    }
    // At the minimiser over the free variables: release the most violated bound, if any.
    double x_max = 0.0;
    for (Eigen::Index i = 0; i < n_; ++i) x_max = std::max(x_max, std::abs(x_(i)));
    double worst = -options_.dual_tolerance * (1.0 + f_max + h_max_ * x_max);
    Eigen::Index release = -1;
    for (Eigen::Index i = 0; i < n_; ++i) {
      const signed char s = state_[static_cast<std::size_t>(i)];
      const double lambda = s == -1 ? g_(i) : s == 1 ? -g_(i) : 0.0;
      if (lambda < worst) {
        worst = lambda;
        release = i;
      }
    }
    if (release < 0) {
      summary_.status = BoxQpStatus::solved;
      break;
    }
    state_[static_cast<std::size_t>(release)] = 0;
    at_min = false;
  }
  gradient();
  summary_.iterations = it;
  double obj = 0.0, kkt = 0.0;
  for (Eigen::Index i = 0; i < n_; ++i) {
    obj += 0.5 * x_(i) * (g_(i) + f_(i));
    const signed char s = state_[static_cast<std::size_t>(i)];
    double r = 0.0;
    if (s == 0) r = std::abs(g_(i));
    if (s == -1) r = std::max(0.0, -g_(i)), ++summary_.active_lower;
    if (s == 1) r = std::max(0.0, g_(i)), ++summary_.active_upper;
    kkt = std::max(kkt, r);
  }
  summary_.objective = obj;
  summary_.kkt_residual = kkt;
  return summary_;
}

}  // namespace snaprom
