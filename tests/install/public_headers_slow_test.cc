// Every installed public header compiles on its own (issue 18): the consumer project
// (tests/install/consumer, SNAPROM_CONSUMER_HEADERS=ON) writes one translation unit per header under
// <prefix>/include/snaprom with only <prefix>/include on the path, so a header that relies on an
// include it does not make itself, or on a private detail/ header, fails to compile here.
#include <gtest/gtest.h>

#include <string>

#include "install/install_support.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(Install, EveryPublicHeaderCompilesOnItsOwn) {
  test::TempDir tmp;
  const std::string prefix = (tmp / "prefix").string(), build = (tmp / "build").string();
  test::installAndBuildConsumer(prefix, build, "-DSNAPROM_CONSUMER_HEADERS=ON");
  if (HasFatalFailure()) return;
  std::string out;
  ASSERT_EQ(test::shell("'" + build + "/consumer'", &out), 0) << out;
  EXPECT_NE(out.find("consumer ok 25.000000 4"), std::string::npos) << out;
}

}  // namespace
}  // namespace snaprom
