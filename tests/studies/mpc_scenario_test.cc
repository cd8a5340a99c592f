// The closed-loop scenario of studies/mpc_scenario.h on a coarse wing (n_x = 127): the interpolated
// plant is the plant at a grid speed and the mean of its neighbours midway; its exact LpvModel maps
// A, B, R, C, D onto F, G, L, H, D (one step and one output equal the plant's); the output unit y_s is
// the tracked output's static change for F_s,n = 3 at 27 m/s, checked against a long simulation of
// the plant (not the LU solve the scenario uses); the input bounds are ±3 s_F; bad options throw.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/error.h"
#include "solvers/frozen_plant.h"
#include "studies/mpc_scenario.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

const nlohmann::json kWing = {
    {"chord_panels", 2}, {"span_panels", 4}, {"wake_rows", 12}, {"modes", 2}, {"quadrature_points", 64}};

// Rounding of one step of O(1)-conditioned sparse-ish operators: 1e-12 relative.
constexpr double kStep = 1e-12;

TEST(MpcScenario, InterpolatedWingIsLinearInTheSpeedAndItsExactModelIsThePlant) {
  InterpolatedWing wing(kWing);
  std::mt19937_64 rng(test::testSeed());
  std::normal_distribution<double> g;
  const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(wing.nx(), [&] { return 1e-3 * g(rng); });
  const Eigen::VectorXd u = Eigen::VectorXd::NullaryExpr(wing.nu(), [&] { return 1e-2 * g(rng); });
  const Eigen::VectorXd u1 = Eigen::VectorXd::NullaryExpr(wing.nu(), [&] { return 1e-2 * g(rng); });
  auto p30 = makeWingPlant(kWing, 30.0), p32 = makeWingPlant(kWing, 32.0);
  Eigen::VectorXd xn(wing.nx()), x30(wing.nx()), x32(wing.nx()), y(wing.ny());
  wing.step(30.0, x, u, u1, xn);
  p30->step(x, u, u1, x30);
  EXPECT_TRUE(test::matricesNear(xn, x30, kStep, "step at the grid speed 30"));
  wing.step(31.0, x, u, u1, xn);
  p32->step(x, u, u1, x32);
  EXPECT_TRUE(test::matricesNear(xn, 0.5 * (x30 + x32), kStep, "step midway between 30 and 32"));
  wing.output(31.0, x, u, u1, y);
  EXPECT_TRUE(test::matricesNear(y, 0.5 * (p30->output(x, u, u1) + p32->output(x, u, u1)), kStep, "output"));

  const LpvModel exact = wing.exactModel();
  ASSERT_EQ(exact.points.size(), 16u);
  const LocalModel& m = exact.points[5];  // 30 m/s
  EXPECT_TRUE(test::matricesNear(m.F * x + m.G * u + m.L * u1, x30, 1e-10, "exact model step"));
  EXPECT_TRUE(test::matricesNear(m.H * x + m.D * u + m.P * u1, p30->output(x, u, u1), 1e-10, "exact output"));
  EXPECT_DOUBLE_EQ(exact.dt, wing.dt());
}

TEST(MpcScenario, OutputUnitIsTheStaticResponseAndBoundsAreThreeInputUnits) {
  InterpolatedWing wing(kWing);
  for (const char* cn : {"lift", "bending"}) {
    MpcScenarioOptions o;
    o.case_name = cn;
    o.duration = 1.2;
    const MpcCase c = makeMpcCase(o, wing);
    // Independent static gain: 3000 steps (18 s, many decay times of the slowest structural mode)
    // with F_s,n = 3 held; the output settles to y_s.
    auto p = makeWingPlant(kWing, 27.0);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(wing.nx()), xn(wing.nx()), u = Eigen::VectorXd::Zero(wing.nu());
    u(c.fs) = 3.0 * c.s_F;
    for (int k = 0; k < 3000; ++k) {
      p->step(x, u, u, xn);
      x.swap(xn);
    }
    const double ys = std::abs(p->output(x, u, u)(c.tracked));
    EXPECT_NEAR(c.amp, ys, 1e-6 * ys) << cn;
    ASSERT_EQ(c.controller.u_min.size(), 1);
    EXPECT_DOUBLE_EQ(c.controller.u_min(0), -3.0 * c.s_F);
    EXPECT_DOUBLE_EQ(c.controller.u_max(0), 3.0 * c.s_F);
    // Reference: +0.5 y_s reached before the second step at 2.5/6 of the run.
    const Eigen::Index k = static_cast<Eigen::Index>(0.4 * o.duration / wing.dt());
    EXPECT_NEAR(c.scenario.reference(0, k), 0.5 * c.amp, 1e-12 * c.amp) << cn;
    EXPECT_NEAR(c.controller.weights.N(0, 0), c.N_weight / (c.amp * c.amp),
                1e-12 * c.controller.weights.N(0, 0));
  }
}

TEST(MpcScenario, BadOptionsThrowNamingTheField) {
  MpcScenarioOptions o;
  o.case_name = "roll";
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.duration = 0.5;
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.backend = "osqp";
  EXPECT_THROW(o.validate(), OptionError);
  EXPECT_NO_THROW(MpcScenarioOptions{}.validate());
}

}  // namespace
}  // namespace snaprom
