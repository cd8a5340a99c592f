// Interpolation of gridded local models: linear and PCHIP (Fritsch–Carlson / Butland) are exact on
// affine families; PCHIP keeps monotone data monotone without overshoot and is C¹ at the nodes;
// out-of-grid policies.
#include "lpv/interpolation.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "lpv/lpv_model.h"
#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Affine data are reproduced up to rounding: the interpolants are sums of a few O(1) terms.
constexpr double kExact = 1e-13;

TEST(Pchip, MonotoneDataWithoutOvershoot) {
  // A step-like monotone profile where a natural cubic spline overshoots.
  Eigen::VectorXd x(7), y(7);
  x << 0, 1, 2, 3, 3.5, 5, 6;
  y << 0, 0, 0.05, 0.9, 1, 1, 1;
  double prev = -1;
  for (int i = 0; i <= 600; ++i) {
    const double xq = 6.0 * i / 600.0;
    const double v = pchipInterpolate(x, y, xq);
    EXPECT_GE(v, prev - 1e-15) << "not monotone at x = " << xq;
    EXPECT_GE(v, 0.0 - 1e-15) << "undershoot at x = " << xq;
    EXPECT_LE(v, 1.0 + 1e-15) << "overshoot at x = " << xq;
    prev = v;
  }
  // Flat pieces stay flat (zero slopes at local extrema / equal neighbours).
  EXPECT_EQ(pchipInterpolate(x, y, 0.5), 0.0);
  EXPECT_EQ(pchipInterpolate(x, y, 5.5), 1.0);
  // Interpolates the nodes.
  for (int i = 0; i < x.size(); ++i) EXPECT_NEAR(pchipInterpolate(x, y, x(i)), y(i), 1e-15);
}

TEST(Pchip, ContinuouslyDifferentiableAtNodes) {
  Eigen::VectorXd x(5), y(5);
  x << 10, 20, 35, 40, 60;
  y << 1, 3, 2, 2.5, 7;
  const Eigen::MatrixXd d = pchipSlopes(x, y);
  for (int i = 1; i + 1 < x.size(); ++i) {
    const double e = 1e-6;  // one-sided difference quotients agree with d_i to O(e)
    const double left = (y(i) - pchipInterpolate(x, y, x(i) - e)) / e;
    const double right = (pchipInterpolate(x, y, x(i) + e) - y(i)) / e;
    EXPECT_NEAR(left, d(i, 0), 1e-4);
    EXPECT_NEAR(right, d(i, 0), 1e-4);
  }
  EXPECT_EQ(d(2, 0), 0.0);  // local maximum at x = 35 (secants change sign)
}

TEST(Pchip, FritschCarlsonMonotonicityRegion) {
  // Fritsch & Carlson (1980), Lemma 2: the cubic on an interval is monotone iff (α, β) =
  // (d_i/m_i, d_{i+1}/m_i) lies in the region α, β ≥ 0 and (α + β ≤ 3 or φ(α, β) ≥ 0) with
  // φ = α − (2α + β − 3)² / (3(α + β − 2)). The Butland harmonic mean keeps α, β ≤ 3.
  std::mt19937_64 gen(test::testSeed());
  std::uniform_real_distribution<double> ud(0.01, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd x(8), y(8);
    x(0) = 0;
    y(0) = 0;
    for (int i = 1; i < 8; ++i) {
      x(i) = x(i - 1) + ud(gen);
      y(i) = y(i - 1) + std::pow(ud(gen), 3);
    }
    const Eigen::MatrixXd d = pchipSlopes(x, y);
    for (int i = 0; i + 1 < 8; ++i) {
      const double m = (y(i + 1) - y(i)) / (x(i + 1) - x(i));
      const double a = d(i, 0) / m, b = d(i + 1, 0) / m;
      EXPECT_GE(a, 0.0);
      EXPECT_GE(b, 0.0);
      EXPECT_LE(std::max(a, b), 3.0 + 1e-12) << "trial " << trial << " interval " << i;
      const double phi = a + b <= 3 ? 1.0 : a - std::pow(2 * a + b - 3, 2) / (3 * (a + b - 2));
      EXPECT_GE(phi, -1e-12) << "trial " << trial << " interval " << i;
    }
  }
}

class AffineInterpolation : public ::testing::TestWithParam<Interpolation> {};

TEST_P(AffineInterpolation, ExactOnAffineMatrixFamilies) {
  const auto sys = test::makeAffineSystem(5, 2, 3, 11);
  LpvModel m = test::gridModel(sys, {10, 20, 35, 50});
  m.interpolation = GetParam();
  for (double r : {10.0, 12.5, 20.0, 27.3, 35.0, 49.99, 50.0}) {
    const LocalModel a = m.at(r), e = sys.frozen(r);
    EXPECT_TRUE(test::matricesNear(a.F, e.F, kExact, "F")) << r;
    EXPECT_TRUE(test::matricesNear(a.G, e.G, kExact, "G")) << r;
    EXPECT_TRUE(test::matricesNear(a.L, e.L, kExact, "L")) << r;
    EXPECT_TRUE(test::matricesNear(a.H, e.H, kExact, "H")) << r;
    EXPECT_TRUE(test::matricesNear(a.D, e.D, kExact, "D")) << r;
    EXPECT_TRUE(test::matricesNear(a.P, e.P, kExact, "P")) << r;
    EXPECT_TRUE(test::matricesNear(a.zbar, e.zbar, kExact, "zbar")) << r;
    EXPECT_TRUE(test::matricesNear(a.ubar, e.ubar, kExact, "ubar")) << r;
    EXPECT_TRUE(test::matricesNear(a.ybar, e.ybar, kExact, "ybar")) << r;
    EXPECT_TRUE(test::matricesNear(a.xbar, e.xbar, kExact, "xbar")) << r;
  }
  // Extrapolation continues the affine family (linear: boundary cell; PCHIP: end slope = secant).
  m.out_of_grid = OutOfGrid::extrapolate;
  bool outside = false;
  const LocalModel a = m.at(Eigen::VectorXd::Constant(1, 55.0), &outside);
  EXPECT_TRUE(outside);
  EXPECT_TRUE(test::matricesNear(a.F, sys.frozen(55.0).F, kExact, "F extrapolated"));
}

INSTANTIATE_TEST_SUITE_P(Both, AffineInterpolation,
                         ::testing::Values(Interpolation::linear, Interpolation::monotone_cubic),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(Interpolation, PchipEntrywiseNoOvershootOnMatrices) {
  // Entries monotone in ρ but with very different rates: every interpolated entry stays between
  // its values at the bracketing grid points.
  LpvModel m;
  m.grid = Grid::fromValues({0, 1, 2, 3, 4});
  const double steps[5] = {0, 0.01, 0.02, 1.0, 1.01};
  for (int j = 0; j < 5; ++j) {
    LocalModel p;
    p.F = Eigen::MatrixXd::Constant(2, 2, steps[j]);
    p.F(0, 1) = -steps[j] * 3;
    p.G = Eigen::MatrixXd::Constant(2, 1, j * j);
    p.H = Eigen::MatrixXd::Ones(1, 2);
    p.D = Eigen::MatrixXd::Zero(1, 1);
    p.zbar = Eigen::VectorXd::Zero(2);
    p.ubar = Eigen::VectorXd::Zero(1);
    p.ybar = Eigen::VectorXd::Zero(1);
    m.points.push_back(p);
  }
  m.interpolation = Interpolation::monotone_cubic;
  LpvInterpolator interp(m);
  LocalModel out;
  for (int i = 0; i <= 400; ++i) {
    const double r = 4.0 * i / 400.0;
    interp.evaluate(Eigen::VectorXd::Constant(1, r), out, OutOfGrid::error);
    const int lo = std::min(3, static_cast<int>(r));
    for (int e = 0; e < 4; ++e) {
      const double a = m.points[lo].F(e), b = m.points[lo + 1].F(e);
      EXPECT_GE(out.F(e), std::min(a, b) - 1e-15) << "entry " << e << " at ρ = " << r;
      EXPECT_LE(out.F(e), std::max(a, b) + 1e-15) << "entry " << e << " at ρ = " << r;
    }
  }
}

TEST(Interpolation, OutOfGridPolicies) {
  const auto sys = test::makeAffineSystem(3, 1, 1, 5);
  LpvModel m = test::gridModel(sys, {20, 30, 40});
  for (auto interp : {Interpolation::linear, Interpolation::monotone_cubic}) {
    m.interpolation = interp;
    m.out_of_grid = OutOfGrid::error;
    try {
      m.at(45.0);
      ADD_FAILURE() << "expected InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("45"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("[20, 40]"), std::string::npos) << e.what();
    }
    m.out_of_grid = OutOfGrid::clamp;
    bool outside = false;
    const LocalModel c = m.at(Eigen::VectorXd::Constant(1, 10.0), &outside);
    EXPECT_TRUE(outside);
    EXPECT_TRUE(test::matricesNear(c.F, m.points[0].F, 0.0, "clamped F"));
    m.at(Eigen::VectorXd::Constant(1, 25.0), &outside);
    EXPECT_FALSE(outside);
  }
}

TEST(Interpolation, BilinearOnRectilinearGridAndPchipNeeds1D) {
  // f(ρ1, ρ2) = a + b ρ1 + c ρ2 + d ρ1 ρ2 is reproduced exactly by bilinear interpolation.
  Eigen::MatrixXd pts(6, 2);
  pts << 0, 0, 0, 1, 1, 0, 1, 1, 3, 0, 3, 1;
  LpvModel m;
  m.grid = Grid(pts, {"a", "b"});
  auto f = [](double r1, double r2) { return 0.3 + 0.2 * r1 - 0.7 * r2 + 0.05 * r1 * r2; };
  for (int j = 0; j < 6; ++j) {
    LocalModel p;
    p.F = Eigen::MatrixXd::Constant(1, 1, f(pts(j, 0), pts(j, 1)));
    p.G = p.H = p.D = Eigen::MatrixXd::Ones(1, 1);
    p.zbar = p.ubar = p.ybar = Eigen::VectorXd::Zero(1);
    m.points.push_back(p);
  }
  Eigen::Vector2d r(2.2, 0.4);
  EXPECT_NEAR(m.at(r).F(0, 0), f(2.2, 0.4), kExact);
  m.interpolation = Interpolation::monotone_cubic;
  EXPECT_THROW(m.at(r), InputError);
}

}  // namespace
}  // namespace snaprom
