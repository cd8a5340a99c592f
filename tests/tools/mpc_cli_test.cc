// `snaprom mpc` input errors: exit code 2 with a one-line cause naming the file / option.
#include <gtest/gtest.h>

#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(MpcCli, MissingModelFileIsExit2) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir dir;
  const auto r = test::runCli("mpc --model " + (dir / "missing.h5").string() + " --case lift -o " +
                              (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("missing.h5"), std::string::npos) << r.err;
}

TEST(MpcCli, BadCaseIsRejected) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir dir;
  const auto r = test::runCli("mpc --model m.h5 --case roll -o " + (dir / "out").string());
  EXPECT_NE(r.exit_code, 0);
}

}  // namespace
}  // namespace snaprom
