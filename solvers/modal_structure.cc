#include "solvers/modal_structure.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Legendre P_n(t) and P_{n−1}(t) by the three-term recurrence.
void legendre(int n, double t, double& pn, double& pn1) {
  double p0 = 1.0, p1 = t;
  for (int k = 2; k <= n; ++k) {
    const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  pn = p1;
  pn1 = p0;
}

// Gauss–Legendre nodes and weights on [0, s] (Newton on P_n, Golub–Welsch-free).
void gaussLegendre(int n, double s, Eigen::VectorXd& x, Eigen::VectorXd& w) {
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double p1 = 0.0, p0 = 0.0, dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      legendre(n, t, p1, p0);
      dp = n * (t * p1 - p0) / (t * t - 1.0);
      const double dt = p1 / dp;
      t -= dt;
      if (std::abs(dt) < 1e-16) break;
    }
    legendre(n, t, p1, p0);
    dp = n * (t * p1 - p0) / (t * t - 1.0);
    x[i] = 0.5 * s * (1.0 - t);
    w[i] = s / ((1.0 - t * t) * dp * dp);
  }
}

}  // namespace

double cantileverRoot(int n) {
  // cos x cosh x = −1  ⇔  f(x) = cos x + 1/cosh x = 0, root near (n + ½)π.
  double x = (n + 0.5) * kPi;
  if (n == 0) x = 1.875;
  for (int it = 0; it < 100; ++it) {
    const double f = std::cos(x) + 1.0 / std::cosh(x);
    const double df = -std::sin(x) - std::tanh(x) / std::cosh(x);
    const double d = f / df;
    x -= d;
    if (std::abs(d) < 1e-15 * x) break;
  }
  return x;
}

double cantileverShape(int /*n*/, double beta, double s, double eta) {
  // φ = cosh βη − cos βη − σ(sinh βη − sin βη), σ = (cosh βs + cos βs)/(sinh βs + sin βs),
  // written as ½[(1−σ)e^{βη} + (1+σ)e^{−βη}] − cos βη + σ sin βη to avoid cancellation.
  const double X = beta * s, x = beta * eta;
  const double den = std::sinh(X) + std::sin(X);
  const double sigma = (std::cosh(X) + std::cos(X)) / den;
  const double one_minus_sigma = (-std::exp(-X) + std::sin(X) - std::cos(X)) / den;
  return 0.5 * (one_minus_sigma * std::exp(x) + (1.0 + sigma) * std::exp(-x)) - std::cos(x) +
         sigma * std::sin(x);
}

double ModalStructure::bending(int m, double eta) const {
  double h = 0.0;
  for (Eigen::Index n = 0; n < beta.size(); ++n)
    h += cantileverShape(static_cast<int>(n), beta[n], semi_span, eta) * X(n, m);
  return h;
}

double ModalStructure::twist(int m, double eta) const {
  double t = 0.0;
  const Eigen::Index nb = beta.size(), nt = X.rows() - nb;
  for (Eigen::Index n = 0; n < nt; ++n)
    t += std::sin((2.0 * n + 1.0) * kPi * eta / (2.0 * semi_span)) * X(nb + n, m);
  return t;
}

RitzBeamIntegrals ritzBeamIntegrals(const RitzBeamSpec& b) {
  RitzBeamIntegrals R;
  const double s = b.semi_span;
  const int nb = b.bending, nt = b.torsion, nr = nb + nt, nq = b.quadrature_points;
  R.beta.resize(nb);
  for (int n = 0; n < nb; ++n) R.beta[n] = cantileverRoot(n) / s;
  gaussLegendre(nq, s, R.eta, R.weights);
  R.Phi.resize(nq, nb);
  R.Psi.resize(nq, nt);
  for (int g = 0; g < nq; ++g) {
    for (int n = 0; n < nb; ++n) R.Phi(g, n) = cantileverShape(n, R.beta[n], s, R.eta[g]);
    for (int n = 0; n < nt; ++n) R.Psi(g, n) = std::sin((2.0 * n + 1.0) * kPi * R.eta[g] / (2.0 * s));
  }
  const Eigen::VectorXd& wq = R.weights;
  const Eigen::MatrixXd Ipp = R.Phi.transpose() * wq.asDiagonal() * R.Phi;
  const Eigen::MatrixXd Ipt = R.Phi.transpose() * wq.asDiagonal() * R.Psi;
  const Eigen::MatrixXd Itt = R.Psi.transpose() * wq.asDiagonal() * R.Psi;
  const double d = b.cg_offset;
  R.M.setZero(nr, nr);
  R.M.topLeftCorner(nb, nb) = b.mass * Ipp;
  R.M.topRightCorner(nb, nt) = -b.mass * d * Ipt;
  R.M.bottomLeftCorner(nt, nb) = -b.mass * d * Ipt.transpose();
  R.M.bottomRightCorner(nt, nt) = b.pitch_inertia * Itt;
  R.K.setZero(nr, nr);
  for (int n = 0; n < nb; ++n) R.K(n, n) = b.EI * std::pow(R.beta[n], 4) * Ipp(n, n);
  for (int n = 0; n < nt; ++n) {
    const double k = (2.0 * n + 1.0) * kPi / (2.0 * s);
    R.K(nb + n, nb + n) = b.GJ * k * k * Itt(n, n);
  }
  return R;
}

ModalStructure buildModalStructure(const WingConfig& cfg) {
  ModalStructure S;
  const double s = cfg.semi_span;
  S.semi_span = s;
  const int nb = cfg.ritz_bending, nt = cfg.ritz_torsion, nr = nb + nt;
  if (cfg.modes > nr)
    throw OptionError("modes", std::to_string(cfg.modes),
                      "must not exceed ritz_bending + ritz_torsion = " + std::to_string(nr));
  S.beta.resize(nb);
  for (int n = 0; n < nb; ++n) S.beta[n] = cantileverRoot(n) / s;
  if (cfg.modes == 0) {
    S.omega.resize(0);
    S.X.resize(nr, 0);
    return S;
  }
  RitzBeamSpec spec;
  spec.semi_span = s;
  spec.EI = cfg.EI;
  spec.GJ = cfg.GJ;
  spec.mass = cfg.mass;
  spec.pitch_inertia = cfg.pitch_inertia;
  spec.cg_offset = (cfg.x_cg - cfg.x_ea) * cfg.chord;  // CG aft of the EA
  spec.bending = nb;
  spec.torsion = nt;
  spec.quadrature_points = cfg.quadrature_points;
  RitzBeamIntegrals R = ritzBeamIntegrals(spec);
  S.Mr = std::move(R.M);
  S.Kr = std::move(R.K);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(S.Kr, S.Mr);
  if (es.info() != Eigen::Success) throw NumericalError("Ritz eigenproblem K x = w^2 M x failed");
  S.ritz_omega = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const int nm = cfg.modes;
  S.omega = S.ritz_omega.head(nm);
  S.X = es.eigenvectors().leftCols(nm);  // Xᵀ M X = I
  for (int m = 0; m < nm; ++m) {
    Eigen::Index imax;
    S.X.col(m).cwiseAbs().maxCoeff(&imax);
    if (S.X(imax, m) < 0.0) S.X.col(m) *= -1.0;
  }
  return S;
}

}  // namespace snaprom
