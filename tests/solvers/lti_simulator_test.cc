// Generic LTI simulator: descriptor and explicit forms agree, Markov parameters match the closed
// form (y_0 = D + P-terms, y_1 = C(B + AR) ..., docs/plant.md §2.5), steady state, bad input.
#include "solvers/lti_simulator.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "solvers/typical_section.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

DescriptorSystem randomDescriptor(int n, int nu, int ny, unsigned seed) {
  std::srand(seed);
  DescriptorSystem s;
  s.E = Eigen::MatrixXd::Identity(n, n) + 0.3 * Eigen::MatrixXd::Random(n, n);
  s.F = 0.4 * Eigen::MatrixXd::Random(n, n);
  s.G = Eigen::MatrixXd::Random(n, nu);
  s.H = Eigen::MatrixXd::Random(n, nu);
  s.C = Eigen::MatrixXd::Random(ny, n);
  s.D = Eigen::MatrixXd::Random(ny, nu);
  s.P = Eigen::MatrixXd::Random(ny, nu);
  return s;
}

TEST(LtiSimulator, DescriptorEqualsExplicitAndSatisfiesTheRecursion) {
  const auto s = randomDescriptor(7, 2, 3, 5);
  LtiSimulator sim(s);
  const LinearModel m = sim.explicitModel();
  EXPECT_TRUE(test::matricesNear(s.E * m.A, s.F, 1e-12, "E A = F"));
  EXPECT_TRUE(test::matricesNear(s.E * m.R, s.H, 1e-12, "E R = H"));
  const Eigen::MatrixXd U = Eigen::MatrixXd::Random(2, 40);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Random(7);
  const Trajectory a = sim.simulate(U, x0), b = LtiSimulator(m).simulate(U, x0);
  EXPECT_TRUE(test::matricesNear(a.y, b.y, 1e-13, "y"));
  for (int k = 0; k + 1 < 40; ++k) {
    const Eigen::VectorXd r = s.E * a.x.col(k + 1) - s.F * a.x.col(k) - s.G * U.col(k) - s.H * U.col(k + 1);
    EXPECT_LT(r.norm(), 1e-12 * (1 + a.x.col(k + 1).norm())) << "descriptor residual at k = " << k;
    const Eigen::VectorXd ry = a.y.col(k) - s.C * a.x.col(k) - s.D * U.col(k) - s.P * U.col(k + 1);
    EXPECT_LT(ry.norm(), 1e-12 * (1 + a.y.col(k).norm()));
  }
  // Last sample: hold u_{T+1} = u_T.
  EXPECT_TRUE(test::matricesNear(a.y.col(39), s.C * a.x.col(39) + (s.D + s.P) * U.col(39), 1e-13, "y_T"));
}

TEST(LtiSimulator, MarkovParameters) {
  // Impulse u_0 = e_j from x_0 = 0: x_1 = B e_j, x_k = A^{k−1} B e_j; y_0 = D e_j, y_k = C A^{k−1} B e_j.
  const auto s = randomDescriptor(5, 2, 2, 9);
  LtiSimulator sim(s);
  const LinearModel m = sim.explicitModel();
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(2, 8);
  U(1, 0) = 1.0;
  const Trajectory t = sim.simulate(U);
  EXPECT_TRUE(test::matricesNear(t.y.col(0), m.D.col(1), 1e-13, "y0"));
  Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(5, 5);
  for (int k = 1; k < 8; ++k) {
    EXPECT_TRUE(test::matricesNear(t.y.col(k), m.C * Ak * m.B.col(1), 1e-12, "Markov " + std::to_string(k)));
    Ak = m.A * Ak;
  }
  // Impulse at k = 1 (u_1 = e_j): x_1 = R e_j, y_0 = P e_j, y_1 = C R e_j + D e_j, y_2 = C(A R + B) e_j.
  U.setZero();
  U(0, 1) = 1.0;
  const Trajectory t2 = sim.simulate(U);
  EXPECT_TRUE(test::matricesNear(t2.y.col(0), m.P.col(0), 1e-13, "y0 = P"));
  EXPECT_TRUE(test::matricesNear(t2.y.col(1), m.C * m.R.col(0) + m.D.col(0), 1e-12, "y1"));
  EXPECT_TRUE(test::matricesNear(t2.y.col(2), m.C * (m.A * m.R.col(0) + m.B.col(0)), 1e-12, "y2"));
}

TEST(LtiSimulator, ReproducesThePlantAndItsSteadyState) {
  TypicalSectionConfig cfg;
  cfg.panels = 6;
  cfg.wake_panels = 30;
  cfg.flap = FlapShape::morph;
  TypicalSection p(cfg, 1.5);
  DescriptorSystem s{
      p.descriptor().E, p.descriptor().F, p.descriptor().G, p.descriptor().H, p.outputMatrix(), {}, {}};
  LtiSimulator sim(s);
  const Eigen::MatrixXd U = Eigen::MatrixXd::Random(2, 60);
  EXPECT_TRUE(test::matricesNear(sim.simulate(U).y, p.simulate(U).y, 1e-10, "typical section outputs"));
  const Eigen::Vector2d u0(0.01, -0.02);
  EXPECT_TRUE(test::matricesNear(sim.steadyState(u0), p.steadyState(u0), 1e-9, "steady state"));
}

TEST(LtiSimulator, BadInputNamesMatrixAndDimension) {
  auto s = randomDescriptor(4, 2, 1, 1);
  s.G = Eigen::MatrixXd::Zero(3, 2);
  try {
    LtiSimulator sim(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("G is 3x2, expected 4x2"), std::string::npos) << e.what();
  }
  s = randomDescriptor(4, 2, 1, 1);
  s.E.setZero();
  EXPECT_THROW(LtiSimulator{s}, NumericalError);
  s = randomDescriptor(4, 2, 1, 1);
  LtiSimulator sim(s);
  EXPECT_THROW(sim.simulate(Eigen::MatrixXd::Zero(3, 5)), InputError);
  EXPECT_THROW(sim.simulate(Eigen::MatrixXd::Zero(2, 5), Eigen::VectorXd::Zero(3)), InputError);
  LinearModel unstable;
  unstable.A = Eigen::MatrixXd::Identity(1, 1) * 1e200;
  unstable.B = Eigen::MatrixXd::Ones(1, 1);
  unstable.C = Eigen::MatrixXd::Ones(1, 1);
  EXPECT_THROW(LtiSimulator(unstable).simulate(Eigen::MatrixXd::Ones(1, 5)), NumericalError);
}

}  // namespace
}  // namespace snaprom
