#include "mor/butterworth.h"

#include <cmath>
#include <complex>

#include "core/error.h"

namespace snaprom {

StateSpace butterworth(int order, double wc, Eigen::Index channels, double dt) {
  if (order < 1 || order > 12)
    throw OptionError("butterworth.order", std::to_string(order), "must be in [1, 12]");
  if (!(wc > 0)) throw OptionError("butterworth.cutoff", std::to_string(wc), "must be > 0 rad/s");
  if (channels < 1) throw OptionError("butterworth.channels", std::to_string(channels), "must be ≥ 1");
  if (dt > 0 && !(wc * dt < M_PI))
    throw OptionError("butterworth.cutoff", std::to_string(wc), "must be below the Nyquist frequency π/dt");
  const double wa = dt > 0 ? 2.0 / dt * std::tan(0.5 * wc * dt) : wc;
  // Normalized prototype 1/∏(s − p_k) in controllable canonical form, then s → s/ω_a.
  Eigen::VectorXcd poly = Eigen::VectorXcd::Zero(order + 1);  // coefficients, poly(0) = leading 1
  poly(0) = 1.0;
  for (int k = 1; k <= order; ++k) {
    const std::complex<double> p = std::polar(1.0, M_PI * (2.0 * k + order - 1) / (2.0 * order));
    for (int i = k; i >= 1; --i) poly(i) -= p * poly(i - 1);
  }
  const int N = order;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
  for (int i = 0; i + 1 < N; ++i) A(i, i + 1) = 1.0;
  for (int j = 0; j < N; ++j) A(N - 1, j) = -poly(N - j).real();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(N, 1);
  B(N - 1, 0) = 1.0;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, N);
  C(0, 0) = poly(N).real();  // unit DC gain
  A *= wa;
  B *= wa;
  StateSpace f{A, B, C, Eigen::MatrixXd::Zero(1, 1), 0.0};
  if (dt > 0) {
    // Tustin: Ad = (I − aA)⁻¹(I + aA), Bd = √(2a)(I − aA)⁻¹B, Cd = √(2a) C (I − aA)⁻¹, Dd = D + a C(I −
    // aA)⁻¹B.
    const double a = 0.5 * dt;
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(N, N);
    const Eigen::MatrixXd M = (I - a * f.A).inverse();
    StateSpace d;
    d.A = M * (I + a * f.A);
    d.B = std::sqrt(2 * a) * M * f.B;
    d.C = std::sqrt(2 * a) * f.C * M;
    d.D = f.D + a * f.C * M * f.B;
    d.dt = dt;
    f = d;
  }
  StateSpace out;
  out.dt = dt;
  const Eigen::Index n = N * channels;
  out.A = Eigen::MatrixXd::Zero(n, n);
  out.B = Eigen::MatrixXd::Zero(n, channels);
  out.C = Eigen::MatrixXd::Zero(channels, n);
  out.D = Eigen::MatrixXd::Zero(channels, channels);
  for (Eigen::Index c = 0; c < channels; ++c) {
    out.A.block(c * N, c * N, N, N) = f.A;
    out.B.block(c * N, c, N, 1) = f.B;
    out.C.block(c, c * N, 1, N) = f.C;
    out.D(c, c) = f.D(0, 0);
  }
  return out;
}

}  // namespace snaprom
