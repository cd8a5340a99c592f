#include "mor/stable_split.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace snaprom {

void StableSplitOptions::validate() const {
  if (!(margin >= 0) || !(margin < 1))
    throw OptionError("stable_split.margin", std::to_string(margin), "must be in [0, 1)");
  if (!(tol > 0)) throw OptionError("stable_split.tol", std::to_string(tol), "must be > 0");
  if (max_iterations < 1)
    throw OptionError("stable_split.max_iterations", std::to_string(max_iterations), "must be ≥ 1");
}

std::string StableSplitResult::summary() const {
  std::ostringstream s;
  s << "stable/unstable split: " << n_stable << " stable, " << n_unstable << " unstable or marginal modes, "
    << iterations << " sign iterations, cond(T) = " << cond_T << ", decoupling residual "
    << decoupling_residual;
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

namespace {
// Orthonormal basis of the range of a projector of known rank (QR with column pivoting).
Eigen::MatrixXd rangeBasis(const Eigen::MatrixXd& P, Eigen::Index rank) {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(P);
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(P.rows(), rank);
  return Q;
}
}  // namespace

StableSplitResult stableSplit(const StateSpace& g0, const StableSplitOptions& opt) {
  opt.validate();
  StateSpace g = g0;
  g.validate("stable split");
  const Eigen::Index n = g.nx();
  StableSplitResult r;
  Eigen::EigenSolver<Eigen::MatrixXd> es(g.A, false);
  const Eigen::VectorXcd ev = es.eigenvalues();
  Eigen::Index ns = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool stable = g.continuous() ? ev(i).real() < -opt.margin : std::abs(ev(i)) < 1.0 - opt.margin;
    if (stable) ++ns;
  }
  auto finish = [&](const Eigen::MatrixXd& T, const Eigen::MatrixXd& Tinv, Eigen::Index nst) {
    r.T = T;
    r.Tinv = Tinv;
    r.n_stable = nst;
    r.n_unstable = n - nst;
    const Eigen::MatrixXd At = Tinv * g.A * T;
    const Eigen::MatrixXd Bt = Tinv * g.B;
    const Eigen::MatrixXd Ct = g.C * T;
    const double an = std::max(g.A.norm(), 1e-300);
    const Eigen::Index nu = n - nst;
    r.decoupling_residual =
        std::sqrt(At.topRightCorner(nst, nu).squaredNorm() + At.bottomLeftCorner(nu, nst).squaredNorm()) / an;
    if (r.decoupling_residual > 1e-8)
      r.warnings.push_back({"poor_decoupling", "stable/unstable blocks couple with relative size " +
                                                   std::to_string(r.decoupling_residual) +
                                                   " (eigenvalues close to the stability boundary?)"});
    r.stable = StateSpace{At.topLeftCorner(nst, nst), Bt.topRows(nst), Ct.leftCols(nst), g.D, g.dt};
    r.unstable = StateSpace{At.bottomRightCorner(nu, nu), Bt.bottomRows(nu), Ct.rightCols(nu),
                            Eigen::MatrixXd::Zero(g.ny(), g.nu()), g.dt};
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(T);
    const auto& sv = svd.singularValues();
    r.cond_T = sv.size() ? sv(0) / std::max(sv(sv.size() - 1), 1e-300) : 1.0;
    if (r.cond_T > 1e10)
      r.warnings.push_back({"ill_conditioned_split", "cond(T) = " + std::to_string(r.cond_T)});
  };
  if (ns == n || ns == 0) {
    finish(Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n, n), ns);
    return r;
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Z;
  if (g.continuous()) {
    Z = g.A + opt.margin * I;
  } else {
    const double rad = 1.0 - opt.margin;
    Z = (g.A + rad * I).partialPivLu().solve(g.A - rad * I);
  }
  int extra = 0;
  for (r.iterations = 0; r.iterations < opt.max_iterations; ++r.iterations) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    const Eigen::MatrixXd Zi = lu.inverse();
    double c = 1.0;
    if (extra == 0) {
      // Determinant scaling |det Z|^{-1/n} accelerates the early iterations.
      double logdet = 0;
      const Eigen::MatrixXd& LU = lu.matrixLU();
      for (Eigen::Index i = 0; i < n; ++i) logdet += std::log(std::abs(LU(i, i)));
      c = std::exp(-logdet / double(n));
      if (!std::isfinite(c) || c <= 0) c = 1.0;
    }
    const Eigen::MatrixXd Zn = 0.5 * (c * Z + Zi / c);
    const double change = (Zn - Z).cwiseAbs().colwise().sum().maxCoeff();
    const double size = Zn.cwiseAbs().colwise().sum().maxCoeff();
    Z = Zn;
    if (extra > 0) {
      if (++extra > 2) break;
    } else if (change <= opt.tol * size * 1e3) {
      extra = 1;
    }
  }
  if (r.iterations >= opt.max_iterations)
    r.warnings.push_back({"sign_not_converged", "matrix sign iteration did not converge in " +
                                                    std::to_string(opt.max_iterations) + " iterations"});
  const Eigen::MatrixXd Ps = 0.5 * (I - Z);
  const Eigen::MatrixXd Pu = 0.5 * (I + Z);
  const Eigen::Index ns_sign = static_cast<Eigen::Index>(std::llround(Ps.trace()));
  if (ns_sign != ns)
    r.warnings.push_back({"split_count", "sign function gives " + std::to_string(ns_sign) +
                                             " stable modes, eigenvalues give " + std::to_string(ns)});
  Eigen::MatrixXd T(n, n);
  T.leftCols(ns) = rangeBasis(Ps, ns);
  T.rightCols(n - ns) = rangeBasis(Pu, n - ns);
  finish(T, T.partialPivLu().inverse(), ns);
  return r;
}

}  // namespace snaprom
