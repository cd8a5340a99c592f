// Standard state-space form of a frozen local model (lpv/standard_form.h) against the LPV simulator
// of seed 003 eq. (20) at a constant parameter: the exact `advanced_input` realisation reproduces the
// simulated outputs to round-off; the `standard` one differs by exactly P ũ_{k+1}; both have the
// Markov parameters h_{−1} = P, h_0 = D + H L, h_k = H F^{k−1}(G + F L) of the simulator's impulse
// response (basis-invariant check).
#include "lpv/standard_form.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "lpv/lpv_simulator.h"
#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Two recursions of the same contractive (‖A‖ ≤ 0.95) system over ≤ 200 steps with O(1) data
// accumulate ~10⁴ ulp at most: 1e-12 relative.
constexpr double kRoundOff = 1e-12;

using test::inputs;

// Direct LTI recursion x_{k+1} = A x + B v, y = C x + D v.
Eigen::MatrixXd runLti(const StandardFormResult& s, const Eigen::MatrixXd& v, Eigen::VectorXd x) {
  Eigen::MatrixXd y(s.C.rows(), v.cols());
  for (Eigen::Index k = 0; k < v.cols(); ++k) {
    y.col(k) = s.C * x + s.D * v.col(k);
    x = s.A * x + s.B * v.col(k);
  }
  return y;
}

struct Case {
  Eigen::MatrixXd u, ut, ut_next;  // inputs, deviations ũ_k and ũ_{k+1} (last input held)
};

Case deviations(const Eigen::MatrixXd& u, const Eigen::VectorXd& ubar) {
  Case c{u, u.colwise() - ubar, {}};
  c.ut_next.resize(c.ut.rows(), c.ut.cols());
  c.ut_next.leftCols(c.ut.cols() - 1) = c.ut.rightCols(c.ut.cols() - 1);
  c.ut_next.col(c.ut.cols() - 1) = c.ut.col(c.ut.cols() - 1);
  return c;
}

class StandardFormAt : public ::testing::TestWithParam<double> {};

TEST_P(StandardFormAt, RealisationsReproduceTheFrozenSimulator) {
  const int nx = 6, nu = 2, ny = 3, T1 = 180;
  const auto sys = test::makeAffineSystem(nx, nu, ny, test::testSeed() + 7);
  const LpvModel m = test::gridModel(sys, {20, 30, 40, 50});
  const double rho = GetParam();  // a grid point, or between two (interpolated model)
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(1, rho);
  const Eigen::MatrixXd u = inputs(nu, T1, 11);
  const Eigen::VectorXd z0 = Eigen::VectorXd::LinSpaced(nx, -0.5, 0.8);
  const LpvSimulationResult sim = simulateFrozen(m, r, u, z0);

  StandardFormOptions exact;
  exact.variant = StandardFormVariant::advanced_input;
  const StandardFormResult a = standardForm(m, r, exact);
  ASSERT_TRUE(a.exact);
  EXPECT_TRUE(a.warnings.empty());
  EXPECT_EQ(a.A.rows(), nx + nu);
  const Case c = deviations(u, a.ubar);
  const Eigen::MatrixXd ya = runLti(a, c.ut_next, a.initialState(z0, c.ut.col(0))).colwise() + a.ybar;
  EXPECT_TRUE(test::matricesNear(ya, sim.y, kRoundOff, "advanced_input realisation vs LPV simulator"));

  const StandardFormResult s = standardForm(m, r);
  EXPECT_FALSE(s.exact);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(s.warnings[0].code, "p_dropped");
  EXPECT_NEAR(s.p_norm, Eigen::JacobiSVD<Eigen::MatrixXd>(s.P).singularValues()(0), 1e-14 * s.p_norm);
  // standard drops P ũ_{k+1} and nothing else
  const Eigen::MatrixXd ys = runLti(s, c.ut, s.initialState(z0, c.ut.col(0))).colwise() + s.ybar;
  const Eigen::MatrixXd ys_plus_p = ys + s.P * c.ut_next;
  EXPECT_TRUE(test::matricesNear(ys_plus_p, sim.y, kRoundOff, "standard realisation + P u~_{k+1}"));
  // and the dropped term is not negligible here (the check above is not vacuous)
  EXPECT_GT((ys - sim.y).norm(), 1e-3 * sim.y.norm());
}

INSTANTIATE_TEST_SUITE_P(GridAndBetween, StandardFormAt, ::testing::Values(30.0, 34.5));

TEST(StandardForm, MarkovParametersOfTheSimulatorImpulseResponse) {
  const int nx = 5, nu = 2, ny = 2, K = 12;
  const auto sys = test::makeAffineSystem(nx, nu, ny, test::testSeed() + 8);
  const LpvModel m = test::gridModel(sys, {20, 35, 50});
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(1, 27.0);
  const StandardFormResult s = standardForm(m, r);
  const LocalModel lm = m.at(27.0);
  for (int i = 0; i < nu; ++i) {
    // ũ = e_i at sample 1 from rest (z_0 = 0, ũ_0 = 0): y_0 − ȳ = P e_i = h_{−1}, y_{k+1} − ȳ = h_k e_i
    Eigen::MatrixXd u = lm.ubar.replicate(1, K + 2);
    u(i, 1) += 1.0;
    const LpvSimulationResult sim = simulateFrozen(m, r, u, Eigen::VectorXd::Zero(nx));
    const Eigen::MatrixXd h = sim.y.colwise() - lm.ybar;
    EXPECT_TRUE(test::matricesNear(h.col(0), s.P.col(i), kRoundOff, "h_{-1} = P"));
    EXPECT_TRUE(test::matricesNear(h.col(1), s.D.col(i), kRoundOff, "h_0 = D + H L"));
    Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(nx, nx);
    for (int k = 1; k < K; ++k) {
      EXPECT_TRUE(test::matricesNear(h.col(k + 1), s.C * Ak * s.B.col(i), kRoundOff,
                                     "h_k = C A^{k-1} B, k = " + std::to_string(k)));
      Ak = s.A * Ak;
    }
  }
  // The definitions of the header, checked once on the matrices themselves.
  EXPECT_TRUE(test::matricesNear(s.B, lm.G + lm.F * lm.L, kRoundOff, "B' = G + F L"));
  EXPECT_TRUE(test::matricesNear(s.D, lm.D + lm.H * lm.L, kRoundOff, "D' = D + H L"));
}

TEST(StandardForm, WithoutAlgebraicTermsBothVariantsAreExact) {
  const auto sys = test::makeAffineSystem(4, 1, 2, test::testSeed() + 9, /*algebraic=*/false);
  const LpvModel m = test::gridModel(sys, {20, 50}, /*algebraic=*/false);
  const StandardFormResult s = standardForm(m, Eigen::VectorXd::Constant(1, 40.0));
  EXPECT_TRUE(s.exact);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.P.size(), 0);
  const LocalModel lm = m.at(40.0);
  EXPECT_EQ(s.A, lm.F);
  EXPECT_EQ(s.B, lm.G);
  EXPECT_EQ(s.D, lm.D);
  const Eigen::MatrixXd u = inputs(1, 60, 5);
  const Eigen::VectorXd z0 = Eigen::VectorXd::Constant(4, 0.3);
  const LpvSimulationResult sim = simulateFrozen(m, Eigen::VectorXd::Constant(1, 40.0), u, z0);
  const Case c = deviations(u, s.ubar);
  const Eigen::MatrixXd y = runLti(s, c.ut, s.initialState(z0, c.ut.col(0))).colwise() + s.ybar;
  EXPECT_TRUE(test::matricesNear(y, sim.y, kRoundOff, "standard realisation without P"));
}

TEST(StandardForm, BankIsRefusedBetweenGridPointsAndUsedAtThem) {
  const auto sys = test::makeAffineSystem(4, 1, 2, test::testSeed() + 10);
  LpvModel m = test::gridModel(sys, {20, 30, 50});
  m.method = "admdc";
  EXPECT_NO_THROW(standardForm(m, Eigen::VectorXd::Constant(1, 30.0)));
  try {
    standardForm(m, Eigen::VectorXd::Constant(1, 25.0));
    FAIL() << "interpolated a bank";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a grid point of this admdc bank"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(standardForm(m, Eigen::VectorXd::Constant(2, 30.0)), InputError);
  m.method = "bmd";
  EXPECT_THROW(standardForm(m, Eigen::VectorXd::Constant(1, 60.0)), InputError);  // policy error
  StandardFormOptions clamp;
  clamp.out_of_grid = StandardFormOptions::Policy::clamp;
  const StandardFormResult c = standardForm(m, Eigen::VectorXd::Constant(1, 60.0), clamp);
  EXPECT_TRUE(c.outside);
  EXPECT_EQ(c.A, m.points.back().F);
}

}  // namespace
}  // namespace snaprom
