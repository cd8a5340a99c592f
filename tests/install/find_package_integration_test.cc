// Installs this build into a temporary prefix and builds a tiny downstream project with
// find_package(snaprom) + snaprom::snaprom (issue 2: the CMake package must work for consumers). The
// install holds the public API only: no detail/ headers, one include root (<prefix>/include, headers
// as <snaprom/...>). That every installed header compiles on its own (issue 18; ~108 translation
// units with Eigen, minutes on two cores) is public_headers_slow_test.cc.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "install/install_support.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(Install, DownstreamFindPackage) {
  test::TempDir tmp;
  const std::string prefix = (tmp / "prefix").string(), build = (tmp / "build").string();
  test::installAndBuildConsumer(prefix, build, "-DSNAPROM_CONSUMER_HEADERS=OFF");
  if (HasFatalFailure()) return;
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
  std::string out;
  ASSERT_EQ(test::shell("'" + build + "/consumer'", &out), 0) << out;
  EXPECT_NE(out.find("consumer ok 25.000000 4"), std::string::npos) << out;
}

}  // namespace
}  // namespace snaprom
