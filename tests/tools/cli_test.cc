// The CLI skeleton: --help, --version, bad flags give exit code 2 with a one-line cause.
#include <gtest/gtest.h>

#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(Cli, HelpAndVersion) {
  auto r = test::runCli("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("snaprom"), std::string::npos);
  r = test::runCli("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("snaprom 0."), std::string::npos) << r.out;
}

TEST(Cli, UnknownOptionIsExitTwo) {
  auto r = test::runCli("version --no-such-flag");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(r.err.empty());
}

TEST(Cli, MissingConfigFileIsExitTwoNamingTheFile) {
  auto r = test::runCli("--config /nonexistent/cfg.json version");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/cfg.json"), std::string::npos) << r.err;
}

TEST(Cli, JsonVersion) {
  auto r = test::runCli("--json version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("\"hdf5\""), std::string::npos) << r.out;
}

}  // namespace
}  // namespace snaprom
