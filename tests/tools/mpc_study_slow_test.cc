// `snaprom mpc --study` on the standard plant set generated in-process (REF wing, n_x = 565, 16
// speeds), BMD at n_z = 14 and 40, both cases, with the exact-operator MPC. As the reduced model
// converges to the plant's operators, the MPC it drives converges to the exact-operator MPC: at
// n_z = 40 (HSVs decayed by orders of magnitude, one-step prediction error a few 1e-3 of the output
// unit) J_CL must agree with the exact-operator J_CL to 2 % in both cases (measured 0.02 % lift,
// 0.2 % bending), and the normalisation entry (BMD 40) is exactly 1. Minutes on a loaded machine.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(MpcStudySlow, BmdConvergesToTheExactOperatorMpc) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const auto r = test::runCli("-q --json mpc --study --methods bmd --orders 14,40 -o '" +
                              (tmp / "study").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  int n40 = 0;
  for (const auto& e : j["entries"]) {
    EXPECT_EQ(e["max_bound_violation"].get<double>(), 0.0);
    if (e["order"] != 40) continue;
    ++n40;
    EXPECT_EQ(e["ratio"].get<double>(), 1.0);
    EXPECT_NEAR(e["factor_vs_exact"].get<double>(), 1.0, 0.02) << e["case"];
  }
  EXPECT_EQ(n40, 2);
}

}  // namespace
}  // namespace snaprom
