// The default standard set (`snaprom plant generate -o std.h5`, no config): 16 grid points with the
// same n_x, impulse / initial-state runs, the three sweeps; prints the time it took.
#include <gtest/gtest.h>

#include "io/dataset_file.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(PlantCliSlow, DefaultStandardSet) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const auto f = tmp / "std.h5";
  const auto r = test::runCli("plant generate -o " + f.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::cout << r.out;
  EXPECT_NE(r.out.find("generated in"), std::string::npos);
  ReadOptions ro;
  ro.states = false;
  const Dataset d = readDataset(f.string(), ro);
  ASSERT_EQ(d.points.size(), 16u);
  for (std::size_t j = 0; j < 16; ++j) {
    EXPECT_DOUBLE_EQ(d.points[j].rho(0), 20.0 + 2.0 * static_cast<double>(j));
    EXPECT_EQ(d.points[j].runsWithRole(RunRole::impulse).size(), 6u);
    EXPECT_EQ(d.points[j].runsWithRole(RunRole::initial_state).size(), 6u);
    EXPECT_EQ(d.points[j].runsWithRole(RunRole::training).size(), 1u);
  }
  ASSERT_EQ(d.sweeps.size(), 3u);
  EXPECT_EQ(d.attributes.at("plant"), "wing");
  const auto ri = test::runCli("--json info --no-nan-check " + f.string());
  ASSERT_EQ(ri.exit_code, 0) << ri.err;
  EXPECT_NE(ri.out.find("\"n_x\": 565"), std::string::npos) << ri.out.substr(0, 400);
}

}  // namespace
}  // namespace snaprom
