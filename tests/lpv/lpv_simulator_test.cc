// Simulation along a parameter trajectory (seed 003 eq. (20)): at a frozen grid point it equals a
// direct LTI recursion; for a high-order system whose matrices and trims are exactly affine in ρ,
// the gridded model with linear (or PCHIP) interpolation reproduces the true absolute-coordinate
// trajectory x_{k+1} = x̄(ρ_k) + A(ρ_k)(x_k − x̄(ρ_k)) + B(ρ_k)(u_k − ū(ρ_k)) + R(ρ_k)(u_{k+1} − ū(ρ_k)).
#include "lpv/lpv_simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/error.h"
#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// The recursions agree up to rounding accumulated over ~200 steps of a contractive (‖A‖ ≤ 0.95)
// system with O(1) data: 1e-12 relative is ~10⁴ ulp.
constexpr double kTraj = 1e-12;

using test::inputs;

TEST(LpvSimulator, FrozenGridPointEqualsDirectLti) {
  const auto sys = test::makeAffineSystem(6, 2, 3, test::testSeed());
  const LpvModel m = test::gridModel(sys, {20, 30, 40, 50});
  const LocalModel& p = m.points[1];
  const int T1 = 150;
  const Eigen::MatrixXd u = inputs(2, T1, 3);
  Eigen::VectorXd z0 = Eigen::VectorXd::LinSpaced(6, -1, 1);
  const auto r = simulateFrozen(m, Eigen::VectorXd::Constant(1, 30.0), u, z0);
  Eigen::VectorXd z = z0;
  Eigen::MatrixXd y(3, T1);
  for (int k = 0; k < T1; ++k) {
    const Eigen::VectorXd ut = u.col(k) - p.ubar, ut1 = u.col(std::min(k + 1, T1 - 1)) - p.ubar;
    y.col(k) = p.ybar + p.H * z + p.D * ut + p.P * ut1;
    z = p.F * z + p.G * ut + p.L * ut1;
  }
  EXPECT_TRUE(test::matricesNear(r.y, y, kTraj, "frozen LPV vs LTI outputs"));
  EXPECT_EQ(r.outside_samples, 0);
  EXPECT_TRUE(r.warnings.empty());
}

class AffineLpv : public ::testing::TestWithParam<Interpolation> {};

TEST_P(AffineLpv, ReproducesTrueAffineTrajectoryWithTrims) {
  const int nx = 7, nu = 2, ny = 3, T1 = 240;
  const auto sys = test::makeAffineSystem(nx, nu, ny, test::testSeed() + 1);
  LpvModel m = test::gridModel(sys, {10, 17, 25, 38, 50});
  m.interpolation = GetParam();
  // Speed ramp 12 → 48 with a pause on a grid point and a dip, crossing every cell.
  Eigen::MatrixXd rho(1, T1);
  for (int k = 0; k < T1; ++k)
    rho(0, k) =
        k < 60 ? 12 + 13.0 * k / 60 : (k < 80 ? 25 : 25 + 23.0 * std::sin(M_PI / 2 * (k - 80) / 159.0));
  const Eigen::MatrixXd u = inputs(nu, T1, 9);
  // Truth in absolute coordinates from a state off the trim.
  Eigen::MatrixXd x(nx, T1), y(ny, T1);
  x.col(0) = sys.frozen(rho(0, 0)).xbar + Eigen::VectorXd::Constant(nx, 0.4);
  for (int k = 0; k < T1; ++k) {
    const double r = rho(0, k);
    const Eigen::MatrixXd A = sys.A0 + r * sys.A1, B = sys.B0 + r * sys.B1, R = sys.R0 + r * sys.R1;
    const Eigen::MatrixXd C = sys.C0 + r * sys.C1, D = sys.D0 + r * sys.D1, P = sys.P0 + r * sys.P1;
    const Eigen::VectorXd xb = sys.xb0 + r * sys.xb1, ub = sys.ub0 + r * sys.ub1, yb = sys.yb0 + r * sys.yb1;
    const Eigen::VectorXd u1 = u.col(std::min(k + 1, T1 - 1));
    y.col(k) = yb + C * (x.col(k) - xb) + D * (u.col(k) - ub) + P * (u1 - ub);
    if (k + 1 < T1) x.col(k + 1) = xb + A * (x.col(k) - xb) + B * (u.col(k) - ub) + R * (u1 - ub);
  }
  const Eigen::VectorXd z0 = initialReducedState(m, rho.col(0), x.col(0));
  LpvSimulationOptions opt;
  opt.lift_states = true;
  const auto r = simulate(m, rho, u, z0, opt);
  EXPECT_TRUE(test::matricesNear(r.y, y, kTraj, "outputs"));
  EXPECT_TRUE(test::matricesNear(r.x, x, kTraj, "lifted states x̄(ρ) + V z"));
  EXPECT_TRUE(r.warnings.empty()) << r.summary();
  // The trims matter: ignoring the z̄ difference term gives a visibly different trajectory.
  LpvModel flat = m;
  for (auto& p : flat.points) p.zbar = flat.points[0].zbar;
  const auto rf = simulate(flat, rho, u, z0, opt);
  EXPECT_FALSE(test::matricesNear(rf.y, y, 1e-3, "outputs without the z̄(ρ_k) − z̄(ρ_{k+1}) term"));
}

INSTANTIATE_TEST_SUITE_P(Both, AffineLpv,
                         ::testing::Values(Interpolation::linear, Interpolation::monotone_cubic),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(LpvSimulator, WithoutAlgebraicTermsAndInitialStateFromBasis) {
  const auto sys = test::makeAffineSystem(5, 1, 2, 77, /*algebraic=*/false);
  LpvModel m = test::gridModel(sys, {0, 25, 50}, /*algebraic=*/false);
  for (auto& p : m.points) p.W.resize(0, 0);  // IOROM-like: orthonormal basis only
  const Eigen::VectorXd x0 = sys.frozen(10.0).xbar + Eigen::VectorXd::Ones(5);
  const Eigen::VectorXd z0 = initialReducedState(m, Eigen::VectorXd::Constant(1, 10.0), x0);
  EXPECT_TRUE(test::matricesNear(m.V * z0 + sys.frozen(10.0).xbar, x0, 1e-13, "V z0 + x̄ = x0"));
  EXPECT_FALSE(m.algebraic());
  const auto r = simulateFrozen(m, Eigen::VectorXd::Constant(1, 10.0), inputs(1, 20, 1), z0);
  EXPECT_EQ(r.y.cols(), 20);
}

TEST(LpvSimulator, OutOfGridPolicies) {
  const auto sys = test::makeAffineSystem(4, 1, 1, 5);
  LpvModel m = test::gridModel(sys, {20, 30, 40});
  Eigen::MatrixXd rho = Eigen::RowVectorXd::LinSpaced(30, 25, 45);
  const Eigen::MatrixXd u = inputs(1, 30, 2);
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(4);
  try {
    simulate(m, rho, u, z0);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the grid"), std::string::npos) << e.what();
  }
  LpvSimulationOptions opt;
  opt.out_of_grid = LpvSimulationOptions::Policy::clamp;
  const auto r = simulate(m, rho, u, z0, opt);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].code, "outside_grid");
  EXPECT_GT(r.outside_samples, 0);
  // Clamped beyond 40 = frozen at the last point: extrapolation differs.
  opt.out_of_grid = LpvSimulationOptions::Policy::extrapolate;
  const auto re = simulate(m, rho, u, z0, opt);
  EXPECT_FALSE(test::matricesNear(re.y, r.y, 1e-9, "extrapolated vs clamped"));
  // Bad sizes name the dimension.
  EXPECT_THROW(simulate(m, rho, inputs(2, 30, 2), z0), InputError);
  EXPECT_THROW(simulate(m, rho, u, Eigen::VectorXd::Zero(3)), InputError);
}

}  // namespace
}  // namespace snaprom
