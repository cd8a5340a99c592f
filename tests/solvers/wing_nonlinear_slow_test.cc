// NL-A time marching (docs/plant.md §4): an impulsive start at α0 = 10° converges to the static
// equilibrium given by WingNonlinear::steadyState (300 steps with per-step AIC, ~20 s).
#include <gtest/gtest.h>

#include "solvers/wing_nonlinear.h"

namespace snaprom {
namespace {

TEST(WingNonlinearSlow, ImpulsiveStartConvergesToEquilibrium) {
  WingConfig c;
  c.modes = 0;
  c.alpha0_deg = 10.0;
  const WingNonlinear nl(c, 30.0);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
  const Eigen::VectorXd y = nl.output(nl.steadyState(u), u);
  const Trajectory t = nl.simulate(Eigen::MatrixXd::Zero(6, 301));
  // Wagner-like approach: after 300 steps (s = Vt/b = 180) the lift is within 0.2 % (φ(180) ≈ 0.995
  // for the infinite wake; the fixed-length wake with far_last settles faster).
  EXPECT_NEAR(t.y(kLift, 300), y[kLift], 2e-3 * y[kLift]);
  EXPECT_GT(t.y(kLift, 300), t.y(kLift, 100));
}

}  // namespace
}  // namespace snaprom
