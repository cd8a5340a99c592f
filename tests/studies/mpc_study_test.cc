// The MPC study's options and verdict logic (studies/mpc_study.h) on synthetic entries: a model is
// said to beat the exact-operator MPC only when the one-sided 95 % upper confidence bound of its mean
// paired factor lies below 1 − band (Student t quantiles against the published table), and the cause
// named follows the exact-operator run's constraint activity; the presets carry seed 003's published
// tuning (Sec. 4.4) and the well-posed default; bad options throw naming the field.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "studies/mpc_study.h"

namespace snaprom {
namespace {

MpcStudyEntry entry(const std::string& method, int order, std::vector<double> factors, double bound_fraction,
                    double reversals_per_s = 0.0) {
  MpcStudyEntry e;
  e.case_name = "bending";
  e.method = method;
  e.order = order;
  e.factor_seeds = factors;
  double s = 0.0;
  for (double f : factors) s += f;
  e.factor_exact = s / double(factors.size());
  e.factor_spread =
      *std::max_element(factors.begin(), factors.end()) - *std::min_element(factors.begin(), factors.end());
  e.bound_fraction = bound_fraction;
  e.reversals_per_s = reversals_per_s;
  return e;
}

TEST(MpcStudyVerdict, ExactIsLowestWhenNoModelIsBelowItBeyondTheSpread) {
  const MpcStudyEntry exact = entry("exact", 565, {1, 1, 1}, 0.01);
  // 0.99 ± 0.02: below 1 on average but not beyond the spread (and not in every seed).
  const std::vector<MpcStudyEntry> es = {entry("bmd", 14, {0.97, 1.01, 0.99}, 0.01),
                                         entry("iorom", 14, {1.5, 1.6, 1.4}, 0.0)};
  const MpcCaseVerdict v = judgeCase(es, exact);
  EXPECT_TRUE(v.exact_lowest);
  EXPECT_TRUE(v.beaten_by.empty());
  EXPECT_TRUE(v.cause.empty());
}

TEST(MpcStudyVerdict, StudentQuantilesAreThePublishedOnes) {
  // One-sided 95 % points of Student's t (any printed table): 6.314, 2.920, 2.353 (dof 1, 2, 3), 1.697
  // (30), 1.684 (40), 1.660 (100), → 1.645.
  EXPECT_NEAR(studentT95(1), 6.314, 5e-4);
  EXPECT_NEAR(studentT95(2), 2.920, 5e-4);
  EXPECT_NEAR(studentT95(3), 2.353, 5e-4);
  EXPECT_NEAR(studentT95(30), 1.697, 5e-4);
  EXPECT_NEAR(studentT95(40), 1.684, 1e-3);
  EXPECT_NEAR(studentT95(100), 1.660, 1e-3);
  EXPECT_NEAR(studentT95(100000), 1.6449, 1e-4);
  EXPECT_THROW(studentT95(0), InputError);
  // Mean 0.99, sd 0.02, n = 3 (2 degrees of freedom): 0.99 + 2.920 · 0.02 / √3.
  EXPECT_NEAR(pairedUpperBound({0.97, 1.01, 0.99}), 0.99 + 2.920 * 0.02 / std::sqrt(3.0), 1e-6);
  EXPECT_DOUBLE_EQ(pairedUpperBound({0.9}), 0.9);
}

// Issue 21's lift figures for BMD n_z = 40 (factors 0.99978, 0.99976, 0.99975 over seeds 1–3): far
// below 1 relative to their scatter, so with band 0 the paired test calls it (the strict verdict of
// the issue); with a band of 1e-3 (a measured cost change of the exact-operator MPC itself) it is
// practically equivalent and the exact operators stay the lowest.
TEST(MpcStudyVerdict, PairedTestAgainstTheEquivalenceBand) {
  MpcStudyEntry exact = entry("exact", 565, {1, 1, 1}, 0.0);
  exact.case_name = "lift";
  MpcStudyEntry b40 = entry("bmd", 40, {0.9997808, 0.9997588, 0.9997538}, 0.0);
  b40.case_name = "lift";
  MpcCaseVerdict v = judgeCase({b40}, exact, 0.0);
  EXPECT_FALSE(v.exact_lowest);
  EXPECT_NE(v.cause.find("detunes"), std::string::npos) << v.cause;
  v = judgeCase({b40}, exact, 1e-3);
  EXPECT_TRUE(v.exact_lowest) << v.beaten_by.front();
  EXPECT_DOUBLE_EQ(v.band, 1e-3);
  // Scattered around 1 (mean 0.99995, sd 4e-5): not significant even with band 0.
  MpcStudyEntry noisy = entry("bmd", 40, {0.9999955, 0.9999221, 0.9999276}, 0.0);
  noisy.case_name = "lift";
  EXPECT_TRUE(judgeCase({noisy}, exact, 0.0).exact_lowest);
}

TEST(MpcStudyVerdict, LimitCycleIsNamedAsTheCause) {
  const MpcStudyEntry exact = entry("exact", 565, {1, 1, 1}, 0.85, 31.0);
  ASSERT_TRUE(exact.limitCycle());
  const std::vector<MpcStudyEntry> es = {entry("admdc", 8, {0.14, 0.15, 0.13}, 0.3),
                                         entry("bmd", 40, {1.0, 1.0, 1.0}, 0.85)};
  const MpcCaseVerdict v = judgeCase(es, exact);
  EXPECT_FALSE(v.exact_lowest);
  ASSERT_EQ(v.beaten_by.size(), 1u);
  EXPECT_NE(v.beaten_by[0].find("n_z = 8"), std::string::npos) << v.beaten_by[0];
  EXPECT_NE(v.cause.find("limit cycle"), std::string::npos) << v.cause;
  EXPECT_NE(v.cause.find("85"), std::string::npos) << v.cause;  // the fraction on the bound
}

TEST(MpcStudyVerdict, ConstraintActivityOrDetuningAsTheCause) {
  // Many steps on the bound, but few reversals: not a limit cycle, constraint activity.
  MpcStudyEntry exact = entry("exact", 565, {1, 1}, 0.4, 0.5);
  ASSERT_FALSE(exact.limitCycle());
  const std::vector<MpcStudyEntry> es = {entry("bmd", 8, {0.6, 0.62}, 0.1)};
  MpcCaseVerdict v = judgeCase(es, exact);
  EXPECT_FALSE(v.exact_lowest);
  EXPECT_NE(v.cause.find("constraint activity"), std::string::npos) << v.cause;
  // Same activity: the model's error is named.
  exact.bound_fraction = 0.1;
  v = judgeCase(es, exact);
  EXPECT_FALSE(v.exact_lowest);
  EXPECT_NE(v.cause.find("detunes"), std::string::npos) << v.cause;
  // Entries of the other case do not count.
  std::vector<MpcStudyEntry> other = es;
  other[0].case_name = "lift";
  EXPECT_TRUE(judgeCase(other, exact).exact_lowest);
}

TEST(MpcStudyOptions, PresetsAndValidation) {
  // Seed 003 Sec. 4.4: N_c = 10, N = 1300 (lift) / 13000 (bending), M = 10, MΔ = 0.1.
  const MpcTuning s = MpcTuning::preset("seed");
  EXPECT_EQ(s.horizon, 10);
  EXPECT_EQ(s.output_weight_lift, 1300.0);
  EXPECT_EQ(s.output_weight_bending, 13000.0);
  EXPECT_EQ(s.input_weight, 10.0);
  EXPECT_EQ(s.rate_weight, 0.1);
  EXPECT_EQ(s.disturbance_gain, 0.0);
  const MpcTuning d = MpcTuning::preset("default");
  EXPECT_GT(d.horizon * 0.006, 0.3) << "the default horizon must cover several bending periods (0.1 s)";
  // Issue 21: d̂'s innovation from the applied inputs (zero for the exact operators) and the Dryden
  // conditional-mean forecast of α; the seed preset holds α as published.
  EXPECT_TRUE(d.applied_residual);
  EXPECT_EQ(d.disturbance, DisturbanceModel::dryden);
  EXPECT_EQ(s.disturbance, DisturbanceModel::hold);
  EXPECT_EQ(disturbanceModelFromString("preview"), DisturbanceModel::preview);
  EXPECT_THROW(disturbanceModelFromString("kalman"), OptionError);
  EXPECT_NO_THROW(d.validate());
  EXPECT_THROW(MpcTuning::preset("aggressive"), OptionError);
  MpcScenarioOptions so;
  so.preset = "seed";
  so.horizon = 25;
  so.input_weight = 0.0;
  EXPECT_EQ(so.tuning().horizon, 25);
  EXPECT_EQ(so.tuning().rate_weight, 0.1);
  so.rate_weight = 0.0;  // M = MΔ = 0: singular QP
  EXPECT_THROW(so.validate(), OptionError);
  MpcStudyOptions o;
  EXPECT_NO_THROW(o.validate());
  o.seeds.clear();
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.cases = {"roll"};
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace snaprom
