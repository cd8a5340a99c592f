// The MPC study's options and verdict logic (studies/mpc_study.h) on synthetic entries: a model is
// said to beat the exact-operator MPC only below 1 in every seed and beyond its seed spread, and the
// cause named follows the exact-operator run's constraint activity; the presets carry seed 003's
// published tuning (Sec. 4.4) and the well-posed default; bad options throw naming the field.
#include <gtest/gtest.h>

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
