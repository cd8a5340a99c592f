// Diagnostics: frozen poles equal the eigenvalues of designed F_j (and exp(s·dt) = λ for the
// continuous equivalents), unstable points and large jumps are warned, principal angles between
// test spaces rotated by a known angle equal that angle.
#include "lpv/lpv_diagnostics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

LpvModel diagonalModel(const std::vector<std::vector<double>>& eigs, double dt) {
  LpvModel m;
  m.dt = dt;
  std::vector<double> g;
  for (std::size_t j = 0; j < eigs.size(); ++j) g.push_back(10.0 * (j + 1));
  m.grid = Grid::fromValues(g);
  for (const auto& e : eigs) {
    LocalModel p;
    const int n = static_cast<int>(e.size());
    p.F = Eigen::Map<const Eigen::VectorXd>(e.data(), n).asDiagonal();
    p.G = Eigen::MatrixXd::Ones(n, 1);
    p.H = Eigen::MatrixXd::Ones(1, n);
    p.D = Eigen::MatrixXd::Zero(1, 1);
    p.zbar = Eigen::VectorXd::Zero(n);
    p.ubar = p.ybar = Eigen::VectorXd::Zero(1);
    m.points.push_back(p);
  }
  return m;
}

TEST(LpvDiagnostics, FrozenPolesAndContinuousEquivalents) {
  const LpvModel m = diagonalModel({{0.9, -0.3, 0.5}, {0.95, -0.2, 0.4}, {1.05, 0.1, 0.2}}, 0.01);
  const auto d = diagnose(m);
  ASSERT_EQ(d.points.size(), 3u);
  EXPECT_NEAR(d.points[0].poles(0).real(), 0.9, 1e-14);  // sorted by modulus
  EXPECT_NEAR(d.points[0].poles(1).real(), 0.5, 1e-14);
  EXPECT_NEAR(d.points[0].poles(2).real(), -0.3, 1e-14);
  for (const auto& p : d.points)
    for (Eigen::Index i = 0; i < p.poles.size(); ++i)
      EXPECT_LT(std::abs(std::exp(p.continuous_poles(i) * m.dt) - p.poles(i)), 1e-13);
  // A negative real pole maps to Im s = π/dt (principal branch).
  EXPECT_NEAR(d.points[0].continuous_poles(2).imag(), M_PI / 0.01, 1e-9);
  EXPECT_NEAR(d.points[2].spectral_radius, 1.05, 1e-14);
  EXPECT_FALSE(d.points[2].stable);
  EXPECT_FALSE(d.all_stable);
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_EQ(d.warnings[0].code, "unstable_local_model");
  EXPECT_NE(d.warnings[0].message.find("P002"), std::string::npos);
  EXPECT_NE(d.summary().find("UNSTABLE"), std::string::npos);
}

TEST(LpvDiagnostics, ContinuousTimeStability) {
  const LpvModel m = diagonalModel({{-1.0, -2.0}, {-0.5, 0.1}}, 0.0);
  const auto d = diagnose(m);
  EXPECT_TRUE(d.points[0].stable);
  EXPECT_FALSE(d.points[1].stable);
  EXPECT_NEAR(d.points[1].spectral_radius, 0.1, 1e-14);
}

TEST(LpvDiagnostics, JumpsBetweenNeighbours) {
  const auto sys = test::makeAffineSystem(5, 2, 2, 8);
  LpvModel m = test::gridModel(sys, {20, 30, 40, 50});
  auto d = diagnose(m);
  ASSERT_EQ(d.neighbours.size(), 3u);
  EXPECT_EQ(d.neighbours[1].a, 1);
  EXPECT_EQ(d.neighbours[1].b, 2);
  // The affine family changes little between neighbours: F jump = ‖10 Qᵀ A1 Q‖ / ‖F‖ ≤ 0.03/0.5.
  EXPECT_LT(d.neighbours[0].relative_jump[0], 0.1);
  for (const auto& w : d.warnings) EXPECT_NE(w.code, "large_jump") << w.message;
  // A sign flip of H at one point (basis vector reversed without its test vector) is flagged.
  m.points[2].H *= -1;
  d = diagnose(m);
  // ‖H2 + H3‖/‖H‖ ≈ 2 for neighbours that differ little.
  EXPECT_NEAR(d.neighbours[1].relative_jump[3], 2.0, 0.2);
  int n = 0;
  for (const auto& w : d.warnings) n += w.code == "large_jump";
  EXPECT_EQ(n, 2);  // 1-2 and 2-3
}

TEST(LpvDiagnostics, PrincipalAnglesOfRotatedTestSpaces) {
  const auto sys = test::makeAffineSystem(6, 1, 1, 4);
  LpvModel m = test::gridModel(sys, {1, 2, 3});
  // Two-dimensional test spaces: W_1 spans e1, e2; W_2 rotates e2 towards e3 by 30°; W_3 by 70°.
  const double deg = M_PI / 180;
  for (int j = 0; j < 3; ++j) {
    const double th = (j == 0 ? 0 : (j == 1 ? 30 : 70)) * deg;
    Eigen::MatrixXd W(6, 2);
    W.col(0) = Eigen::VectorXd::Unit(6, 0);
    W.col(1) = std::cos(th) * Eigen::VectorXd::Unit(6, 1) + std::sin(th) * Eigen::VectorXd::Unit(6, 2);
    m.points[j].W = W;
  }
  // Make the rest of the model 2-state so W fits n_z = 2.
  for (auto& p : m.points) {
    p.F = p.F.topLeftCorner(2, 2).eval();
    p.G = p.G.topRows(2).eval();
    p.L = p.L.topRows(2).eval();
    p.H = p.H.leftCols(2).eval();
    p.zbar = p.zbar.head(2).eval();
    p.xbar = Eigen::VectorXd::Zero(6);
  }
  m.V = Eigen::MatrixXd::Identity(6, 2);
  LpvDiagnosticsOptions o;
  o.angle_warning_deg = 35;
  const auto d = diagnose(m, o);
  ASSERT_EQ(d.neighbours.size(), 2u);
  EXPECT_NEAR(d.neighbours[0].principal_angles(0), 0.0, 1e-6);
  EXPECT_NEAR(d.neighbours[0].principal_angles(1), 30.0, 1e-9);
  EXPECT_NEAR(d.neighbours[1].principal_angles(1), 40.0, 1e-9);
  EXPECT_NEAR(d.max_principal_angle_deg, 40.0, 1e-9);
  int n = 0;
  for (const auto& w : d.warnings) n += w.code == "test_space_angle";
  EXPECT_EQ(n, 1);
}

TEST(LpvDiagnostics, RectilinearNeighbours) {
  // 2 × 3 grid: neighbours are the 7 axis-adjacent pairs.
  Eigen::MatrixXd pts(6, 2);
  pts << 0, 0, 0, 1, 0, 2, 1, 0, 1, 1, 1, 2;
  LpvModel m = diagonalModel({{0.1}, {0.2}, {0.3}, {0.4}, {0.5}, {0.6}}, 1.0);
  m.grid = Grid(pts);
  EXPECT_EQ(diagnose(m).neighbours.size(), 7u);
}

}  // namespace
}  // namespace snaprom
