// `snaprom compare` and `snaprom demo` through the CLI on the built-in plant: exit codes, the
// printed table, the report folder, and bad options (exit 2).
#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.h"

namespace snaprom {
namespace {

// A small plant data set: 3 speeds, short runs, one S1 speed, all sweeps.
std::filesystem::path smallDataset(const test::TempDir& tmp) {
  const auto cfg = tmp / "small.json";
  std::ofstream(cfg) << R"({"speeds": [20, 35, 50], "samples": 400, "gramian_samples": 150,
                           "s1_speeds": [35], "sweep_duration": 1.2})";
  const auto out = tmp / "small.h5";
  const auto r = test::runCli("-q plant generate --config '" + cfg.string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

TEST(CompareCli, RunsStudiesAndWritesTheReport) {
  test::TempDir tmp;
  const auto d = smallDataset(tmp);
  const auto rep = tmp / "rep";
  auto r = test::runCli("-q compare '" + d.string() +
                        "' --orders 1:8 --detail-order 6 --study S1,S2,S3,S4 --grid-sizes 2,3 -o '" +
                        rep.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("S2: relative error of eta1"), std::string::npos) << r.out;
  for (const char* m : {"admdc", "iorom", "bmd"}) EXPECT_NE(r.out.find(m), std::string::npos) << m;
  for (const char* f :
       {"report.html", "report.md", "S1_errors.csv", "S2_errors.csv", "S3_errors.csv", "S4_errors.csv"})
    EXPECT_TRUE(std::filesystem::exists(rep / f)) << f;
  EXPECT_NE(test::readText(rep / "report.md").find("BMD at low order"), std::string::npos);
  // --json gives the same curves for scripts.
  r = test::runCli("-q --json compare '" + d.string() + "' --methods bmd --orders 2,4 --study S2 -o '" +
                   (tmp / "rep2").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"curves\""), std::string::npos);
  EXPECT_NE(r.out.find("\"errors_percent\""), std::string::npos);
}

TEST(CompareCli, BadOptionsExitTwo) {
  test::TempDir tmp;
  auto r = test::runCli("compare /nonexistent.h5 -o '" + (tmp / "rep").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent.h5"), std::string::npos) << r.err;
  const auto d = smallDataset(tmp);
  r = test::runCli("compare '" + d.string() + "' --methods foo -o '" + (tmp / "rep").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("foo"), std::string::npos) << r.err;
  r = test::runCli("compare '" + d.string() + "' --orders 5:1 -o '" + (tmp / "rep").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  r = test::runCli("compare '" + d.string() + "' -o '" + (d / "rep").string() + "'");  // under a file
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a folder"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "rep"));
}

}  // namespace
}  // namespace snaprom
