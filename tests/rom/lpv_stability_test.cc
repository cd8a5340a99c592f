// Stability checks and correction of LPV models (rom/lpv_stability.h, issue 16 item 2), against
// references built into the test data: matrices with designed spectra (the clipped spectrum is known
// exactly), a model whose one unstable point must be corrected while the others stay bit-identical,
// the refitted input terms satisfying the normal equations, and two stable ends whose linear
// interpolation is unstable (the documented case the correction cannot fix: a warning).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>

#include "core/error.h"
#include "linalg/gaussian_sketch.h"
#include "rom/lpv_stability.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr double kEig = 1e-10;  // eigenvalues of 6×6 matrices with a well-conditioned eigenbasis

Eigen::MatrixXd rotation(double r, double th) {
  Eigen::MatrixXd B(2, 2);
  B << r * std::cos(th), -r * std::sin(th), r * std::sin(th), r * std::cos(th);
  return B;
}

// Eigenvalues sorted by (modulus, argument) for comparison.
std::vector<std::complex<double>> sortedEigs(const Eigen::MatrixXd& F) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(F);
  std::vector<std::complex<double>> v;
  for (Eigen::Index i = 0; i < F.rows(); ++i) v.push_back(es.eigenvalues()(i));
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    return std::abs(a) != std::abs(b) ? std::abs(a) < std::abs(b) : std::arg(a) < std::arg(b);
  });
  return v;
}

Eigen::MatrixXd designed(const std::vector<double>& reals,
                         const std::vector<std::pair<double, double>>& pairs, std::uint64_t seed) {
  const Eigen::Index n = static_cast<Eigen::Index>(reals.size() + 2 * pairs.size());
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  Eigen::Index i = 0;
  for (double r : reals) D(i, i) = r, ++i;
  for (auto [r, th] : pairs) D.block(i, i, 2, 2) = rotation(r, th), i += 2;
  const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(n, n) + 0.3 * gaussianMatrix(n, n, seed);
  return S * D * S.inverse();
}

TEST(LpvStability, ClipMovesOnlyTheOutsideEigenvaluesOntoTheCircle) {
  const std::uint64_t seed = test::testSeed(16);
  const Eigen::MatrixXd F = designed({1.2, 0.5}, {{1.1, 0.7}, {0.3, 2.0}}, seed);
  const Eigen::MatrixXd Fc = internal::clipSpectralRadius(F, 0.9);
  const Eigen::MatrixXd ref = designed({0.9, 0.5}, {{0.9, 0.7}, {0.3, 2.0}}, seed);
  const auto a = sortedEigs(Fc), b = sortedEigs(ref);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_LT(std::abs(a[i] - b[i]), kEig) << i << ": " << a[i] << " vs " << b[i];
  // A stable matrix is returned unchanged (up to the Schur round trip).
  const Eigen::MatrixXd S = designed({0.8, -0.5}, {{0.95, 1.0}, {0.3, 2.0}}, seed + 1);
  EXPECT_TRUE(test::matricesNear(internal::clipSpectralRadius(S, 0.99), S, 1e-13, "stable F"));
}

// Three points, n_x = n_z = 4 (V = I): point 1 is unstable.
struct ThreePoints {
  LpvModel m;
  RomData data;
  ThreePoints() {
    const Eigen::Index n = 4, nu = 1, ny = 1, N = 60;
    std::vector<double> rho = {1.0, 2.0, 3.0};
    m.grid = Grid::fromValues(rho, "V");
    data.grid = m.grid;
    m.V = Eigen::MatrixXd::Identity(n, n);
    for (int j = 0; j < 3; ++j) {
      LocalModel lm;
      lm.F = designed({}, {{j == 1 ? 1.05 : 0.8, 0.4 + 0.05 * j}, {0.5, 1.5}}, 100 + j);
      lm.G = gaussianMatrix(n, nu, 200 + j);
      lm.L = gaussianMatrix(n, nu, 300 + j);
      lm.H = gaussianMatrix(ny, n, 400 + j);
      lm.D = Eigen::MatrixXd::Zero(ny, nu);
      lm.P = Eigen::MatrixXd::Zero(ny, nu);
      lm.zbar = Eigen::VectorXd::Zero(n);
      lm.ubar = Eigen::VectorXd::Zero(nu);
      lm.ybar = Eigen::VectorXd::Zero(ny);
      SnapshotSet s;
      const Eigen::MatrixXd u = gaussianMatrix(nu, N + 1, 500 + j);
      s.X0.resize(n, N);
      s.X1.resize(n, N);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
      for (Eigen::Index k = 0; k < N; ++k) {
        s.X0.col(k) = x;
        x = lm.F * x + lm.G * u.col(k) + lm.L * u.col(k + 1);
        s.X1.col(k) = x;
      }
      s.U0 = u.leftCols(N);
      s.U1 = u.rightCols(N);
      s.Y0 = lm.H * s.X0;
      s.trim.x = Eigen::VectorXd::Zero(n);
      s.trim.u = Eigen::VectorXd::Zero(nu);
      s.trim.y = Eigen::VectorXd::Zero(ny);
      s.run_offsets = {0, N};
      data.points.push_back(s);
      m.points.push_back(lm);
    }
  }
};

TEST(LpvStability, UnstablePointCorrectedOthersUntouchedInputTermsRefitted) {
  ThreePoints t;
  const LpvModel before = t.m;
  const LpvStabilityReport chk = checkLpvStability(t.m);
  EXPECT_FALSE(chk.stable);
  EXPECT_NEAR(chk.max_point_radius_before, 1.05, 1e-10);
  const LpvStabilityReport rep = enforceLpvStability(t.m, t.data);
  ASSERT_EQ(rep.corrected_points, std::vector<int>{1});
  EXPECT_TRUE(rep.stable) << rep.summary();
  EXPECT_LT(rep.max_sweep_radius, 1.0);
  EXPECT_LE(lpvSpectralRadius(t.m.points[1].F), 0.999 + 1e-12);
  for (int j : {0, 2}) {
    EXPECT_EQ(t.m.points[j].F, before.points[j].F);
    EXPECT_EQ(t.m.points[j].G, before.points[j].G);
    EXPECT_EQ(t.m.points[j].L, before.points[j].L);
  }
  // Normal equations of the refit: the residual Z1 − F Z0 − [G L][U0; U1] is orthogonal to [U0; U1].
  const SnapshotSet& s = t.data.points[1];
  const LocalModel& lm = t.m.points[1];
  Eigen::MatrixXd Phi(2, s.pairs());
  Phi << s.U0, s.U1;
  Eigen::MatrixXd GL(4, 2);
  GL << lm.G, lm.L;
  const Eigen::MatrixXd res = s.X1 - lm.F * s.X0 - GL * Phi;
  EXPECT_LT((res * Phi.transpose()).cwiseAbs().maxCoeff(), 1e-9 * res.norm() * Phi.norm());
  EXPECT_EQ(rep.warnings.front().code, "stability_corrected");
  EXPECT_EQ(t.m.points[1].H, before.points[1].H);  // output terms unchanged
}

TEST(LpvStability, UnstableInterpolationOfStableEndsIsAWarning) {
  LpvModel m;
  m.grid = Grid::fromValues({0.0, 1.0});
  for (int j = 0; j < 2; ++j) {
    LocalModel lm;
    lm.F = Eigen::MatrixXd::Constant(2, 2, 0.0);
    lm.F(0, 0) = lm.F(1, 1) = 0.5;
    (j == 0 ? lm.F(0, 1) : lm.F(1, 0)) = 4.0;  // midpoint [[.5, 2], [2, .5]]: eigenvalue 2.5
    lm.G = lm.L = Eigen::MatrixXd::Ones(2, 1);
    lm.H = Eigen::MatrixXd::Ones(1, 2);
    lm.D = lm.P = Eigen::MatrixXd::Zero(1, 1);
    lm.zbar = Eigen::VectorXd::Zero(2);
    lm.ubar = lm.ybar = Eigen::VectorXd::Zero(1);
    m.points.push_back(lm);
  }
  const LpvStabilityReport rep = checkLpvStability(m);
  EXPECT_NEAR(rep.max_point_radius, 0.5, 1e-12);
  EXPECT_NEAR(rep.max_sweep_radius, 2.5, 1e-12);  // exactly at the midpoint (20 steps: 10/20)
  EXPECT_NEAR(rep.worst_rho, 0.5, 1e-12);
  ASSERT_FALSE(rep.warnings.empty());
  EXPECT_EQ(rep.warnings.front().code, "interpolated_unstable");
  LpvStabilityOptions o;
  o.enforce = false;
  RomData none;
  none.points.resize(2);
  EXPECT_FALSE(enforceLpvStability(m, none, o).stable);
  LpvStabilityOptions bad;
  bad.max_radius = 1.5;
  EXPECT_THROW(bad.validate(), OptionError);
}

}  // namespace
}  // namespace snaprom
