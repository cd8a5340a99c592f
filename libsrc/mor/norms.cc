#include "mor/norms.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "linalg/lyapunov.h"
#include "mor/stable_split.h"

namespace snaprom {

double h2Norm(const StateSpace& g0) {
  StateSpace g = g0;
  g.validate("H2 norm");
  if (g.continuous() && g.D.squaredNorm() > 0) return std::numeric_limits<double>::infinity();
  if (g.nx() == 0) return g.continuous() ? 0.0 : g.D.norm();
  if (g.continuous()) {
    const Eigen::MatrixXd X = solveContinuousLyapunov(g.A, g.B * g.B.transpose());
    return std::sqrt(std::max(0.0, (g.C * X * g.C.transpose()).trace()));
  }
  const Eigen::MatrixXd X = solveDiscreteLyapunov(g.A, g.B * g.B.transpose());
  return std::sqrt(std::max(0.0, (g.C * X * g.C.transpose()).trace() + g.D.squaredNorm()));
}

double h2NormShifted(const StateSpace& g, double sigma) {
  return h2Norm(shifted(g, sigma));
}

double l2Norm(const StateSpace& g0) {
  StateSpace g = g0;
  g.validate("L2 norm");
  if (!g.continuous()) throw InputError("L2 norm: only continuous-time systems are supported");
  if (g.D.squaredNorm() > 0) return std::numeric_limits<double>::infinity();
  Eigen::EigenSolver<Eigen::MatrixXd> es(g.A, false);
  for (Eigen::Index i = 0; i < g.nx(); ++i)
    if (std::abs(es.eigenvalues()(i).real()) <= 1e-12 * std::max(1.0, std::abs(es.eigenvalues()(i))))
      return std::numeric_limits<double>::infinity();
  StableSplitOptions so;
  so.margin = 0.0;
  const StableSplitResult sp = stableSplit(g, so);
  double s2 = 0;
  if (sp.n_stable > 0) {
    StateSpace s = sp.stable;
    s.D.setZero();
    s2 += std::pow(h2Norm(s), 2);
  }
  if (sp.n_unstable > 0) {
    // G_u(−s) = −C_u (sI + A_u)⁻¹ B_u is stable with the same values on the imaginary axis.
    StateSpace u{-sp.unstable.A, sp.unstable.B, -sp.unstable.C, Eigen::MatrixXd::Zero(g.ny(), g.nu()), 0.0};
    s2 += std::pow(h2Norm(u), 2);
  }
  return std::sqrt(s2);
}

void HinfOptions::validate() const {
  if (!(tol > 0 && tol < 0.1)) throw OptionError("hinf.tol", std::to_string(tol), "must be in (0, 0.1)");
  if (!(imag_tol > 0)) throw OptionError("hinf.imag_tol", std::to_string(imag_tol), "must be > 0");
  if (max_iterations < 1)
    throw OptionError("hinf.max_iterations", std::to_string(max_iterations), "must be ≥ 1");
}

std::string HinfResult::summary() const {
  std::ostringstream s;
  s << (stable ? "H∞" : "L∞") << " norm " << value << " at ω = " << peak_frequency << " rad/s (" << iterations
    << " level-set iterations)";
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

namespace {

double sigmaMaxOf(const Eigen::MatrixXcd& G) {
  if (G.size() == 0) return 0.0;
  if (G.rows() == 1 || G.cols() == 1) return G.norm();
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G);
  return svd.singularValues()(0);
}

// Level-set iteration on a continuous system; returns (value, peak ω).
HinfResult hinfContinuous(const StateSpace& g, const HinfOptions& opt) {
  HinfResult r;
  const Eigen::Index n = g.nx(), nu = g.nu(), ny = g.ny();
  const double dmax = g.D.size() ? sigmaMaxOf(g.D.cast<std::complex<double>>()) : 0.0;
  if (n == 0) {
    r.value = dmax;
    r.upper_bound = dmax;
    return r;
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(g.A, false);
  const Eigen::VectorXcd poles = es.eigenvalues();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double re = poles(i).real();
    if (std::abs(re) <= 1e-13 * std::max(1.0, std::abs(poles(i)))) {
      r.value = std::numeric_limits<double>::infinity();
      r.upper_bound = r.value;
      r.peak_frequency = std::abs(poles(i).imag());
      r.stable = false;
      r.warnings.push_back({"pole_on_axis", "pole on the imaginary axis: the norm is infinite"});
      return r;
    }
    if (re > 0) r.stable = false;
  }
  FrequencyResponse fr(g);
  double lb = dmax, wpk = std::numeric_limits<double>::infinity();
  auto consider = [&](double w) {
    const double s = fr.sigmaMax(w);
    if (s > lb) {
      lb = s;
      wpk = w;
    }
  };
  consider(0.0);
  // Initial lower bound from the pole frequencies (the light damping peaks are there).
  for (Eigen::Index i = 0; i < n; ++i) {
    if (poles(i).imag() < 0) continue;
    consider(std::abs(poles(i).imag()));
    if (poles(i).imag() > 0) consider(std::abs(poles(i)));
  }
  const Eigen::MatrixXd I_u = Eigen::MatrixXd::Identity(nu, nu), I_y = Eigen::MatrixXd::Identity(ny, ny);
  bool certified = false;
  for (r.iterations = 0; r.iterations < opt.max_iterations; ++r.iterations) {
    const double gamma = (1.0 + 2.0 * opt.tol) * std::max(lb, 1e-300);
    const Eigen::MatrixXd R = g.D.transpose() * g.D - gamma * gamma * I_u;
    const Eigen::MatrixXd S = g.D * g.D.transpose() - gamma * gamma * I_y;
    const Eigen::MatrixXd RiDtC = R.ldlt().solve(g.D.transpose() * g.C);
    const Eigen::MatrixXd RiBt = R.ldlt().solve(g.B.transpose());
    const Eigen::MatrixXd SiC = S.ldlt().solve(g.C);
    Eigen::MatrixXd H(2 * n, 2 * n);
    H.topLeftCorner(n, n) = g.A - g.B * RiDtC;
    H.topRightCorner(n, n) = -gamma * g.B * RiBt;
    H.bottomLeftCorner(n, n) = gamma * g.C.transpose() * SiC;
    H.bottomRightCorner(n, n) = -g.A.transpose() + g.C.transpose() * g.D * RiBt;
    Eigen::EigenSolver<Eigen::MatrixXd> hs(H, false);
    std::vector<double> w;
    for (Eigen::Index i = 0; i < 2 * n; ++i) {
      const auto l = hs.eigenvalues()(i);
      if (l.imag() >= 0 && std::abs(l.real()) <= opt.imag_tol * std::max(1.0, std::abs(l)))
        w.push_back(l.imag());
    }
    if (w.empty()) {
      certified = true;
      break;
    }
    std::sort(w.begin(), w.end());
    const double before = lb;
    if (w.size() == 1) {
      consider(w[0]);
    } else {
      for (std::size_t i = 0; i + 1 < w.size(); ++i) consider(0.5 * (w[i] + w[i + 1]));
    }
    if (lb <= before * (1.0 + opt.tol)) {
      certified = true;  // the midpoints no longer raise the bound: converged to the tolerance
      break;
    }
  }
  if (!certified)
    r.warnings.push_back({"hinf_not_converged", "level-set iteration stopped after " +
                                                    std::to_string(opt.max_iterations) + " iterations"});
  // Local golden-section refinement of the peak frequency.
  if (std::isfinite(wpk) && wpk > 0) {
    double a = wpk * (1 - 1e-3), b = wpk * (1 + 1e-3);
    const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
    double f1 = fr.sigmaMax(x1), f2 = fr.sigmaMax(x2);
    for (int it = 0; it < 80 && (b - a) > 1e-15 * wpk; ++it) {
      if (f1 > f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - phi * (b - a);
        f1 = fr.sigmaMax(x1);
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + phi * (b - a);
        f2 = fr.sigmaMax(x2);
      }
    }
    const double xm = 0.5 * (a + b);
    const double fm = fr.sigmaMax(xm);
    if (fm > lb) {
      lb = fm;
      wpk = xm;
    }
  }
  if (!std::isfinite(wpk)) wpk = std::numeric_limits<double>::infinity();  // D dominates (ω → ∞)
  r.value = lb;
  r.peak_frequency = wpk;
  r.upper_bound = certified ? (1.0 + 2.0 * opt.tol) * lb : std::numeric_limits<double>::quiet_NaN();
  return r;
}

}  // namespace

HinfResult hinfNorm(const StateSpace& g0, const HinfOptions& opt) {
  opt.validate();
  StateSpace g = g0;
  g.validate("H∞ norm");
  if (g.continuous()) return hinfContinuous(g, opt);
  // Discrete: the bilinear map preserves the H∞ norm; check the unit circle first.
  Eigen::EigenSolver<Eigen::MatrixXd> es(g.A, false);
  bool stable = true;
  for (Eigen::Index i = 0; i < g.nx(); ++i) {
    const double m = std::abs(es.eigenvalues()(i));
    if (std::abs(m - 1.0) <= 1e-13) {
      HinfResult r;
      r.value = std::numeric_limits<double>::infinity();
      r.stable = false;
      r.peak_frequency = std::abs(std::arg(es.eigenvalues()(i))) / g.dt;
      r.warnings.push_back({"pole_on_circle", "pole on the unit circle: the norm is infinite"});
      return r;
    }
    if (m > 1.0) stable = false;
  }
  HinfResult r = hinfContinuous(bilinearToContinuous(g), opt);
  r.stable = stable;
  r.peak_frequency = std::isfinite(r.peak_frequency) ? 2.0 * std::atan(r.peak_frequency) / g.dt : M_PI / g.dt;
  return r;
}

HinfResult hinfNormShifted(const StateSpace& g, double sigma, const HinfOptions& opt) {
  return hinfNorm(shifted(g, sigma), opt);
}

namespace {
Eigen::MatrixXcd invSqrtOfIplus(const Eigen::MatrixXcd& M) {
  // (I + M)^{-1/2} for Hermitian PSD M.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(M);
  const Eigen::VectorXd d = (1.0 + es.eigenvalues().array().max(0.0)).rsqrt();
  return es.eigenvectors() * d.cast<std::complex<double>>().asDiagonal() * es.eigenvectors().adjoint();
}
}  // namespace

double chordalDistance(const Eigen::Ref<const Eigen::MatrixXcd>& P1,
                       const Eigen::Ref<const Eigen::MatrixXcd>& P2) {
  const Eigen::MatrixXcd L = invSqrtOfIplus(P2 * P2.adjoint());
  const Eigen::MatrixXcd R = invSqrtOfIplus(P1.adjoint() * P1);
  return sigmaMaxOf(L * (P1 - P2) * R);
}

NuGapResult nuGapPerFrequency(const StateSpace& p1, const StateSpace& p2,
                              const Eigen::Ref<const Eigen::VectorXd>& omega) {
  if (p1.nu() != p2.nu() || p1.ny() != p2.ny() || p1.dt != p2.dt)
    throw InputError("ν-gap: systems differ in n_u, n_y or dt");
  const FrequencyResponse f1(p1), f2(p2);
  return nuGapPerFrequency(f1.at(omega), f2.at(omega), omega);
}

NuGapResult nuGapPerFrequency(const std::vector<Eigen::MatrixXcd>& p1,
                              const std::vector<Eigen::MatrixXcd>& p2,
                              const Eigen::Ref<const Eigen::VectorXd>& omega) {
  const std::size_t nw = static_cast<std::size_t>(omega.size());
  if (p1.size() != nw || p2.size() != nw)
    throw InputError("ν-gap: " + std::to_string(p1.size()) + " and " + std::to_string(p2.size()) +
                     " responses for " + std::to_string(nw) + " frequencies");
  NuGapResult r;
  r.omega = omega;
  r.kappa.resize(omega.size());
  for (Eigen::Index k = 0; k < omega.size(); ++k) {
    const auto& a = p1[static_cast<std::size_t>(k)];
    const auto& b = p2[static_cast<std::size_t>(k)];
    if (a.rows() != b.rows() || a.cols() != b.cols())
      throw InputError("ν-gap: responses of " + std::to_string(a.rows()) + " x " + std::to_string(a.cols()) +
                       " and " + std::to_string(b.rows()) + " x " + std::to_string(b.cols()));
    r.kappa(k) = chordalDistance(a, b);
    if (r.kappa(k) > r.max) {
      r.max = r.kappa(k);
      r.argmax = omega(k);
    }
  }
  return r;
}

}  // namespace snaprom
