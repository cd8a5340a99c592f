// NL-A large-angle option (docs/plant.md §4): small-amplitude linearisation against the linear plant
// and the large-angle lift and induced-drag checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "solvers/wing_nonlinear.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(WingNonlinear, SmallAmplitudeLinearisation) {
  // About the flat, unloaded trim (α0 = 0, so x_trim = 0 and y_trim = 0) the NL-A step must reduce
  // to the linear descriptor plant: (y_NL − y_trim)/ε → y_lin, relative difference < 1e-3 at
  // ε = 1e-4 (docs/plant.md §4). The residual is O(ε) from the geometric nonlinearity.
  WingConfig c;
  c.alpha0_deg = 0.0;
  const WingNonlinear nl(c, 30.0);
  const Eigen::Index n = 40;
  std::mt19937_64 gen(test::testSeed());
  std::normal_distribution<double> N01;
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(6, n);
  const double amp[6] = {kPi / 180.0, 0.2, 0.2, 0.2, 2.0 * kPi / 180.0, 2.0 * kPi / 180.0};
  for (Eigen::Index k = 1; k < n; ++k)
    for (int i = 0; i < 6; ++i) U(i, k) = amp[i] * N01(gen);
  const double eps = 1e-4;
  const Trajectory lin = nl.linear().simulate(U);
  const Trajectory non = nl.simulate(eps * U);
  for (int o : {kEta1, kLift, kPitchMoment, kRollMoment, kTipDeflection}) {
    const Eigen::VectorXd a = non.y.row(o).transpose() / eps, b = lin.y.row(o).transpose();
    const double rel = (a - b).norm() / b.norm();
    RecordProperty("rel_diff_" + WingPlant::outputNames()[o], std::to_string(rel));
    std::printf("NL-A linearisation %-4s relative difference %.3e\n", WingPlant::outputNames()[o].c_str(),
                rel);
    EXPECT_LT(rel, 1e-3) << WingPlant::outputNames()[o];
  }
  // Induced drag is second order about a zero-lift trim (the linear δC_D row is 2Γ0ᵀT δΓ = 0).
  EXPECT_LT(non.y.row(kDrag).cwiseAbs().maxCoeff() / eps, 1e-2 * lin.y.row(kLift).cwiseAbs().maxCoeff());
  EXPECT_LT((non.x / eps - lin.x).norm() / lin.x.norm(), 1e-3) << "states";
}

TEST(WingNonlinear, LargeAngleLiftAndInducedDrag) {
  // Rigid REF wing at α0 = 10°: C_L(10°)/C_L,lin(10°) ∈ [0.95, 1.0], CD > 0 with e ∈ [0.9, 1.05]
  // (docs/plant.md §4). The steady state of the prescribed-wake NL-A system is a linear solve.
  WingConfig c;
  c.modes = 0;
  c.alpha0_deg = 10.0;
  const WingNonlinear nl(c, 30.0);
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
  const Eigen::VectorXd y = nl.output(nl.steadyState(u), u);
  const double clLin = nl.linear().trim().CLalpha_rigid * 10.0 * kPi / 180.0;
  const double AR = 2.0 * c.semi_span / c.chord;
  const double e = y[kLift] * y[kLift] / (kPi * AR * y[kDrag]);
  std::printf("NL-A alpha0 = 10 deg: CL %.5f, CL/CL_lin %.5f, CD %.6f, e %.4f\n", y[kLift], y[kLift] / clLin,
              y[kDrag], e);
  EXPECT_GE(y[kLift] / clLin, 0.95);
  EXPECT_LE(y[kLift] / clLin, 1.0);
  EXPECT_GT(y[kDrag], 0.0);
  EXPECT_GE(e, 0.9);
  EXPECT_LE(e, 1.05);
}

TEST(WingNonlinear, FlexibleSteadyStateNearLinearAtSmallIncidence) {
  // At α0 = 0.5° the NL static deflection per radian approaches the linear static gain
  // (geometric corrections are O(α0²) ≈ 1e-4 relative).
  WingConfig c;
  c.alpha0_deg = 0.0;
  const WingNonlinear nl(c, 40.0);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(6);
  u[kAlpha] = 0.5 * kPi / 180.0;
  const Eigen::VectorXd y = nl.output(nl.steadyState(u), u) / u[kAlpha];
  const Eigen::MatrixXd G = nl.linear().staticGain();
  EXPECT_NEAR(y[kLift] / G(kLift, kAlpha), 1.0, 1e-3);
  EXPECT_NEAR(y[kTipDeflection] / G(kTipDeflection, kAlpha), 1.0, 1e-3);
}

}  // namespace
}  // namespace snaprom
