// Installs this build into a temporary prefix and builds a tiny downstream project with
// find_package(snaprom) + snaprom::snaprom (issue 2: the CMake package must work for consumers), which
// also compiles every installed public header on its own (issue 18). The install holds the public
// API only: no detail/ headers, one include root (<prefix>/include, headers as <snaprom/...>).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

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
  const std::filesystem::path inc = std::filesystem::path(prefix) / "include" / "snaprom";
  ASSERT_TRUE(std::filesystem::exists(inc / "core" / "grid.h"));
  for (const auto& e : std::filesystem::recursive_directory_iterator(inc)) {
    EXPECT_NE(e.path().filename(), "detail") << e.path();
    if (e.path().extension() == ".h") {
      std::istringstream lines(test::readText(e.path()));
      for (std::string line; std::getline(lines, line);) {
        if (line.rfind("#include", 0) != 0) continue;
        EXPECT_EQ(line.find("/detail/"), std::string::npos) << e.path() << " includes a private header";
        EXPECT_EQ(line.find("<hdf5.h>"), std::string::npos) << e.path();
        if (line.find('"') != std::string::npos) {  // project headers through the one root
          EXPECT_EQ(line.rfind("#include \"snaprom/", 0), 0u) << e.path() << ": " << line;
        }
      }
    }
  }
  EXPECT_FALSE(std::filesystem::exists(inc / "io" / "h5.h"));
  for (const auto& e : std::filesystem::recursive_directory_iterator(prefix)) {
    if (e.path().filename() != "snapromTargets.cmake") continue;
    const std::string targets = test::readText(e.path());
    EXPECT_EQ(targets.find("include/snaprom"), std::string::npos) << "a second include root in " << e.path();
  }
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
