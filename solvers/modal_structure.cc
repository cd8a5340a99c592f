#include "solvers/modal_structure.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Gauss–Legendre nodes and weights on [0, s] (Newton on P_n, Golub–Welsch-free).
void gaussLegendre(int n, double s, Eigen::VectorXd& x, Eigen::VectorXd& w) {
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1.0);
      const double dt = p1 / dp;
      t -= dt;
      if (std::abs(dt) < 1e-16) break;
    }
    {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1.0);
    }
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
  Eigen::VectorXd xq, wq;
  gaussLegendre(cfg.quadrature_points, s, xq, wq);
  const int nq = cfg.quadrature_points;
  Eigen::MatrixXd Phi(nq, nb), Psi(nq, nt);
  for (int g = 0; g < nq; ++g) {
    for (int n = 0; n < nb; ++n) Phi(g, n) = cantileverShape(n, S.beta[n], s, xq[g]);
    for (int n = 0; n < nt; ++n) Psi(g, n) = std::sin((2.0 * n + 1.0) * kPi * xq[g] / (2.0 * s));
  }
  const Eigen::MatrixXd Ipp = Phi.transpose() * wq.asDiagonal() * Phi;
  const Eigen::MatrixXd Ipt = Phi.transpose() * wq.asDiagonal() * Psi;
  const Eigen::MatrixXd Itt = Psi.transpose() * wq.asDiagonal() * Psi;
  const double d = (cfg.x_cg - cfg.x_ea) * cfg.chord;  // CG aft of the EA
  S.Mr.setZero(nr, nr);
  S.Mr.topLeftCorner(nb, nb) = cfg.mass * Ipp;
  S.Mr.topRightCorner(nb, nt) = -cfg.mass * d * Ipt;
  S.Mr.bottomLeftCorner(nt, nb) = -cfg.mass * d * Ipt.transpose();
  S.Mr.bottomRightCorner(nt, nt) = cfg.pitch_inertia * Itt;
  S.Kr.setZero(nr, nr);
  for (int n = 0; n < nb; ++n) S.Kr(n, n) = cfg.EI * std::pow(S.beta[n], 4) * Ipp(n, n);
  for (int n = 0; n < nt; ++n) {
    const double k = (2.0 * n + 1.0) * kPi / (2.0 * s);
    S.Kr(nb + n, nb + n) = cfg.GJ * k * k * Itt(n, n);
  }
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
