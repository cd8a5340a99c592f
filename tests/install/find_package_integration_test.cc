// Installs this build into a temporary prefix and builds a tiny downstream project with
// find_package(snaprom) + snaprom::snaprom (issue 2: the CMake package must work for consumers).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>

#include "support/test_support.h"

namespace snaprom {
namespace {

int sh(const std::string& cmd, std::string* out) {
  test::TempDir t;
  const std::string log = (t / "log").string();
  const int rc = std::system((cmd + " >'" + log + "' 2>&1").c_str());
  *out = test::readText(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(Install, DownstreamFindPackage) {
  test::TempDir tmp;
  const std::string prefix = (tmp / "prefix").string(), build = (tmp / "build").string();
  std::string out;
  ASSERT_EQ(sh("cmake --install '" SNAPROM_BINARY_DIR "' --prefix '" + prefix + "'", &out), 0) << out;
  const std::string src = (test::sourceDir() / "tests/install/consumer").string();
  ASSERT_EQ(sh("cmake -S '" + src + "' -B '" + build + "' -DCMAKE_PREFIX_PATH='" + prefix +
                   "' -DCMAKE_BUILD_TYPE=Release",
               &out),
            0)
      << out;
  ASSERT_EQ(sh("cmake --build '" + build + "' -j2", &out), 0) << out;
  ASSERT_EQ(sh("'" + build + "/consumer'", &out), 0) << out;
  EXPECT_NE(out.find("consumer ok 25.000000 4"), std::string::npos) << out;
}

}  // namespace
}  // namespace snaprom
