#include "signals/dryden.h"

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/error.h"
#include "signals/detail/random.h"

namespace snaprom::signals {

DrydenComponent drydenComponentFromString(const std::string& s) {
  if (s == "u" || s == "longitudinal") return DrydenComponent::longitudinal;
  if (s == "v" || s == "lateral") return DrydenComponent::lateral;
  if (s == "w" || s == "vertical") return DrydenComponent::vertical;
  throw OptionError("component", s, "expected u, v, w (longitudinal, lateral, vertical)");
}

void DrydenOptions::validate() const {
  if (samples < 1) throw OptionError("samples", std::to_string(samples), "must be >= 1");
  if (!(dt > 0.0)) throw OptionError("dt", std::to_string(dt), "must be > 0");
  if (!(speed > 0.0)) throw OptionError("speed", std::to_string(speed), "must be > 0");
  if (!(sigma >= 0.0)) throw OptionError("sigma", std::to_string(sigma), "must be >= 0");
  if (!(length > 0.0)) throw OptionError("length", std::to_string(length), "must be > 0");
}

double drydenPsd(DrydenComponent c, double sigma, double L, double V, double omega) {
  const double r = L * omega / V;
  if (c == DrydenComponent::longitudinal) return sigma * sigma * 2.0 * L / (M_PI * V) / (1.0 + r * r);
  return sigma * sigma * L / (M_PI * V) * (1.0 + 3.0 * r * r) / ((1.0 + r * r) * (1.0 + r * r));
}

DrydenFilter drydenFilter(const DrydenOptions& o) {
  o.validate();
  const double tau = o.length / o.speed;
  // Continuous shaping filter x' = A x + B n, y = C x, n white with two-sided PSD S0 = π, which makes
  // the output's one-sided PSD in rad/s exactly |H(jω)|² = Φ(ω).
  Eigen::MatrixXd A, B, C;
  if (o.component == DrydenComponent::longitudinal) {
    A = Eigen::MatrixXd::Constant(1, 1, -1.0 / tau);
    B = Eigen::MatrixXd::Ones(1, 1);
    C = Eigen::MatrixXd::Constant(1, 1, o.sigma * std::sqrt(2.0 * o.length / (M_PI * o.speed)) / tau);
  } else {
    A.resize(2, 2);
    A << 0.0, 1.0, -1.0 / (tau * tau), -2.0 / tau;
    B.resize(2, 1);
    B << 0.0, 1.0;
    const double K = o.sigma * std::sqrt(o.length / (M_PI * o.speed)) / (tau * tau);
    C.resize(1, 2);
    C << K, K * std::sqrt(3.0) * tau;
  }
  const Eigen::Index n = A.rows();
  const double S0 = M_PI;
  // Van Loan (1978): exp([[-A, BS0Bᵀ], [0, Aᵀ]] dt) = [[·, G12], [0, G22]], Φ = G22ᵀ, Qd = Φ G12.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A * o.dt;
  M.topRightCorner(n, n) = B * S0 * B.transpose() * o.dt;
  M.bottomRightCorner(n, n) = A.transpose() * o.dt;
  const Eigen::MatrixXd E = M.exp();
  DrydenFilter f;
  f.Phi = E.bottomRightCorner(n, n).transpose();
  f.Qd = f.Phi * E.topRightCorner(n, n);
  f.Qd = 0.5 * (f.Qd + f.Qd.transpose());
  // Stationary covariance: A P + P Aᵀ + B S0 Bᵀ = 0 (Kronecker form, n ≤ 2).
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd K(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      K.block(i * n, j * n, n, n) = A(i, j) * I + (i == j ? A : Eigen::MatrixXd::Zero(n, n));
  // vec(AP + PAᵀ) = (I⊗A + A⊗I) vec(P); the loop above builds A⊗I + I⊗A block-wise.
  const Eigen::MatrixXd Q = B * S0 * B.transpose();
  Eigen::VectorXd vq = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  Eigen::VectorXd vp = K.fullPivLu().solve(-vq);
  f.P = Eigen::Map<Eigen::MatrixXd>(vp.data(), n, n);
  f.P = 0.5 * (f.P + f.P.transpose());
  f.C = C.row(0);
  return f;
}

Eigen::RowVectorXd dryden(const DrydenOptions& o) {
  const DrydenFilter f = drydenFilter(o);
  const Eigen::Index n = f.Phi.rows();
  const Eigen::MatrixXd& Phi = f.Phi;
  const Eigen::MatrixXd& P = f.P;
  const Eigen::MatrixXd& Qd = f.Qd;
  const Eigen::MatrixXd C = f.C;
  auto factor = [](const Eigen::MatrixXd& S) {  // S = L Lᵀ for PSD S (eigen-based, tolerates rank loss)
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
    return Eigen::MatrixXd(es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal());
  };
  const Eigen::MatrixXd Lq = factor(Qd), Lp = factor(P);
  internal::SeededRng rng(o.seed);
  auto draw = [&rng, n]() {
    Eigen::VectorXd z(n);
    for (Eigen::Index i = 0; i < n; ++i) z(i) = rng.normal();
    return z;
  };
  Eigen::VectorXd x = Lp * draw();
  Eigen::RowVectorXd y(o.samples);
  for (int k = 0; k < o.samples; ++k) {
    y(k) = (C * x)(0, 0);
    x = Phi * x + Lq * draw();
  }
  return y;
}

}  // namespace snaprom::signals
