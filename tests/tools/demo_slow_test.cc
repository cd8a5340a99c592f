// `snaprom demo` (the README's main job) end to end: the standard plant set, aDMDc / IOROM / BMD
// over n_z = 1..30, S2 + S4; the table, the report and the time are printed (issue 5).
#include <gtest/gtest.h>

#include <iostream>

#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(Demo, MainJobCompletesAndWritesTheReport) {
  test::TempDir tmp;
  const auto dir = tmp / "demo";
  const auto r = test::runCli("demo --no-dataset --dir '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("S2: relative error of eta1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("report:"), std::string::npos) << r.out;
  for (const char* f :
       {"report/report.html", "report/report.md", "report/S2_errors.csv", "report/S4_errors.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  const std::string md = test::readText(dir / "report/report.md");
  // The seed 003 findings are stated with numbers.
  EXPECT_NE(md.find("BMD at low order"), std::string::npos);
  EXPECT_NE(md.find("Cost of the aDMDc bank"), std::string::npos);
  std::cout << r.out;
}

}  // namespace
}  // namespace snaprom
