// `snaprom mpc --study` on the standard plant set generated in-process (REF wing, n_x = 565, 16
// speeds), BMD at n_z = 8, 14 and 40, both cases, three turbulence seeds, with the exact-operator MPC
// (also at 1.5 N_c for the equivalence band) and the seed-003 tuning beside the default. Checks:
//  * the seed preset reproduces the published-tuning figures of issue 21 (exact-operator J_CL 45 288
//    lift, 4.16e6 bending; BMD 8 lift 0.62 × exact) and its bending limit cycle is detected;
//  * with the default preset there is no limit cycle (input on the bound in < 5 % of the steps), the
//    verdict is "exact lowest" in both cases (strict paired one-sided 95 % test, band 0; the measured
//    band is reported), and BMD's factor to the exact operators approaches 1 as n_z grows:
//    |f − 1| at 40 within 1 % and no larger than at 8.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(MpcStudySlow, DefaultRanksBmdTowardsTheExactOperatorsAndSeedPresetReproduces) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const auto r = test::runCli("-q --json mpc --study --methods bmd --orders 8,14,40 -o '" +
                              (tmp / "study").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& sp = j["seed_preset"];
  // Issue 21's table (seed tuning, seed 1): 5 and 3 significant digits as published.
  EXPECT_NEAR(sp["exact"]["lift"]["J_CL"].get<double>(), 45288.0, 0.5);
  EXPECT_NEAR(sp["exact"]["bending"]["J_CL"].get<double>(), 4.16e6, 0.005e6);
  EXPECT_TRUE(sp["exact"]["bending"]["limit_cycle"].get<bool>());
  for (const auto& e : sp["entries"])
    if (e["case"] == "lift" && e["order"] == 8) {
      EXPECT_NEAR(e["factor_vs_exact"].get<double>(), 0.62, 0.005);
    }
  for (const char* c : {"lift", "bending"}) {
    EXPECT_LT(j["exact"][c]["bound_fraction"].get<double>(), 0.05) << c;
    EXPECT_FALSE(j["exact"][c]["limit_cycle"].get<bool>()) << c;
    double f8 = 0.0, f40 = 0.0;
    for (const auto& e : j["entries"]) {
      EXPECT_EQ(e["max_bound_violation"].get<double>(), 0.0);
      if (e["case"] != c) continue;
      if (e["order"] == 8) f8 = e["factor_vs_exact"];
      if (e["order"] == 40) f40 = e["factor_vs_exact"];
    }
    EXPECT_NEAR(f40, 1.0, 0.01) << c;
    EXPECT_LE(std::abs(f40 - 1.0), std::abs(f8 - 1.0)) << c;
  }
  for (const char* c : {"lift", "bending"}) {
    EXPECT_TRUE(j["verdict"][c]["exact_lowest"].get<bool>()) << j["verdict"].dump();
    // Strict paired test (band 0); the exact-operator MPC's own cost change at 1.5 N_c is measured and
    // reported (2.8e-4 lift, 0.12 bending: the bending loop is not converged in the horizon).
    EXPECT_EQ(j["verdict"][c]["equivalence_band"].get<double>(), 0.0) << c;
    EXPECT_GT(j["exact_long_horizon"][c]["band"].get<double>(), 0.0) << c;
  }
}

}  // namespace
}  // namespace snaprom
