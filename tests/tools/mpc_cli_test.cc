// `snaprom mpc` input errors: exit code 2 with a one-line cause naming the file / option.
#include <gtest/gtest.h>

#include <filesystem>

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
  // m.h5 does not exist, which alone gives exit 2: the message decides — the case must be refused by
  // name before any file is opened.
  const auto r =
      test::runCli("mpc --model " + (dir / "m.h5").string() + " --case roll -o " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("roll"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("case"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("m.h5"), std::string::npos)
      << "the model was opened before the case was checked: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

}  // namespace
}  // namespace snaprom
