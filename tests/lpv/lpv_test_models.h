#pragma once
// Small LPV models built for the lpv tests: a "true" high-order system whose matrices and trims are
// exactly affine in ρ (so linear and PCHIP interpolation between grid points are exact), and its
// gridded reduced form in coordinates x = x̄(ρ) + Q z with an orthogonal Q (V = W = Q, z̄ = Qᵀ x̄).
#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "lpv/lpv_model.h"

namespace snaprom::test {

struct AffineSystem {
  // A(ρ) = A0 + ρ A1, etc.; x̄(ρ) = xb0 + ρ xb1, ū, ȳ likewise.
  Eigen::MatrixXd A0, A1, B0, B1, R0, R1, C0, C1, D0, D1, P0, P1;
  Eigen::VectorXd xb0, xb1, ub0, ub1, yb0, yb1;
  Eigen::MatrixXd Q;  // orthogonal n_x × n_x
  double rho_scale = 50.0;

  template <typename M0>
  static M0 aff(const M0& a, const M0& b, double r) {
    return a + r * b;
  }
  LocalModel frozen(double r) const {  // reduced coordinates z = Qᵀ (x − x̄)
    LocalModel m;
    m.F = Q.transpose() * aff(A0, A1, r) * Q;
    m.G = Q.transpose() * aff(B0, B1, r);
    m.L = Q.transpose() * aff(R0, R1, r);
    m.H = aff(C0, C1, r) * Q;
    m.D = aff(D0, D1, r);
    m.P = aff(P0, P1, r);
    m.xbar = aff(xb0, xb1, r);
    m.zbar = Q.transpose() * m.xbar;
    m.ubar = aff(ub0, ub1, r);
    m.ybar = aff(yb0, yb1, r);
    m.W = Q;
    return m;
  }
};

inline AffineSystem makeAffineSystem(int nx, int nu, int ny, unsigned seed, bool algebraic = true) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> nd;
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = nd(gen);
    return m;
  };
  AffineSystem s;
  // Stable for ρ in [0, 50]: A(ρ) = 0.5 I + 0.3 S0/‖S0‖ + ρ/50 · 0.15 S1/‖S1‖ has ‖A‖₂ ≤ 0.95.
  Eigen::MatrixXd S0 = rnd(nx, nx), S1 = rnd(nx, nx);
  s.A0 = 0.5 * Eigen::MatrixXd::Identity(nx, nx) + 0.3 * S0 / S0.operatorNorm();
  s.A1 = (0.15 / 50.0) * S1 / S1.operatorNorm();
  s.B0 = rnd(nx, nu);
  s.B1 = rnd(nx, nu) / 50.0;
  s.R0 = algebraic ? rnd(nx, nu) : Eigen::MatrixXd::Zero(nx, nu);
  s.R1 = algebraic ? Eigen::MatrixXd(rnd(nx, nu) / 50.0) : Eigen::MatrixXd::Zero(nx, nu);
  s.C0 = rnd(ny, nx);
  s.C1 = rnd(ny, nx) / 50.0;
  s.D0 = rnd(ny, nu);
  s.D1 = rnd(ny, nu) / 50.0;
  s.P0 = algebraic ? rnd(ny, nu) : Eigen::MatrixXd::Zero(ny, nu);
  s.P1 = algebraic ? Eigen::MatrixXd(rnd(ny, nu) / 50.0) : Eigen::MatrixXd::Zero(ny, nu);
  s.xb0 = rnd(nx, 1);
  s.xb1 = rnd(nx, 1) / 10.0;
  s.ub0 = rnd(nu, 1);
  s.ub1 = rnd(nu, 1) / 10.0;
  s.yb0 = rnd(ny, 1);
  s.yb1 = rnd(ny, 1) / 10.0;
  s.Q = Eigen::HouseholderQR<Eigen::MatrixXd>(rnd(nx, nx)).householderQ();
  return s;
}

// Inputs n_u × T1: a sine per channel plus seeded Gaussian noise (O(1) amplitudes).
inline Eigen::MatrixXd inputs(int nu, int T1, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd u(nu, T1);
  for (int k = 0; k < T1; ++k)
    for (int i = 0; i < nu; ++i) u(i, k) = std::sin(0.07 * k * (i + 1)) + 0.3 * nd(gen);
  return u;
}

inline LpvModel gridModel(const AffineSystem& s, const std::vector<double>& grid, bool algebraic = true) {
  LpvModel m;
  m.method = "test_affine";
  m.dt = 0.01;
  m.grid = Grid::fromValues(grid, "V");
  for (double r : grid) {
    LocalModel p = s.frozen(r);
    if (!algebraic) {
      p.L.resize(0, 0);
      p.P.resize(0, 0);
    }
    m.points.push_back(p);
  }
  m.V = s.Q;
  return m;
}

}  // namespace snaprom::test
