// Issue 2 check: `snaprom import --preset flexwing DIR -o flexwing.h5`, then `snaprom info --json`
// reports the 6 speeds (V = 30 … 40) and the sizes n_x = 618, n_u = 6, n_y = 6, 500 raw samples per run.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(FlexwingCli, ImportThenInfo) {
  SNAPROM_REQUIRE_DATA(dir, "flexwing-naca6418");
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  auto r = test::runCli("-q import --preset flexwing '" + dir.string() + "' -o flexwing.h5", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("--json info flexwing.h5 --singular-values 3", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n_points"], 6);
  EXPECT_EQ(j["n_x"], 618);
  EXPECT_EQ(j["n_u"], 6);
  EXPECT_EQ(j["n_y"], 6);
  EXPECT_EQ(j["dt"], 0.006);
  EXPECT_EQ(j["parameter_names"], std::vector<std::string>{"V"});
  EXPECT_EQ(j["snapshot"]["output_lag"], 1);
  EXPECT_EQ(j["snapshot"]["state_trim"], "mean");
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(j["points"][i]["id"], "V" + std::to_string(30 + 2 * i));
    EXPECT_EQ(j["points"][i]["rho"][0], 30.0 + 2 * i);
    EXPECT_EQ(j["points"][i]["runs"][0]["samples"], 500);
    EXPECT_EQ(j["singular_values"]["V" + std::to_string(30 + 2 * i)]["pairs"], 499);
  }
  // A second import onto the existing output replaces it atomically.
  r = test::runCli("-q import --preset flexwing '" + dir.string() + "' -o flexwing.h5", tmp.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace snaprom
