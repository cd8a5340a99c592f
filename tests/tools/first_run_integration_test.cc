// Issue 19, item 1: the `./snaprom` wrapper at the repository root, on a copy of it in a fake
// checkout whose scripts/bootstrap.sh only records its calls and writes a stand-in program. The first
// call says at once what it does and bootstraps (CLI target only); later calls with no source change
// do not, print nothing of their own and add < 0.2 s to the program's start (median of interleaved
// runs against the program started directly, measured in the same test); a changed source file
// bootstraps again and says why.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "support/test_support.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;

struct ShellRun {
  int exit_code = -1;
  std::string out, err;
  double seconds = 0.0;
};

ShellRun shell(const std::string& cmd, const fs::path& dir) {
  const fs::path o = dir / "run.out", e = dir / "run.err";
  const auto t0 = std::chrono::steady_clock::now();
  const int s = std::system((cmd + " </dev/null >'" + o.string() + "' 2>'" + e.string() + "'").c_str());
  ShellRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.out = test::readText(o);
  r.err = test::readText(e);
  return r;
}

std::size_t lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

TEST(FirstRun, WrapperBootstrapsOnceThenStartsTheProgramDirectly) {
  test::TempDir tmp;
  const fs::path co = tmp / "checkout", work = tmp / "work";
  for (const char* d : {"libsrc/core", "solvers", "tools", "cmake", "scripts"})
    fs::create_directories(co / d);
  fs::create_directories(work);
  fs::copy_file(test::sourceDir() / "snaprom", co / "snaprom");
  std::ofstream(co / "CMakeLists.txt") << "project(fake)\n";
  std::ofstream(co / "libsrc/core/a.cc") << "int a;\n";
  const fs::path log = tmp / "bootstrap.log";
  std::ofstream(co / "scripts/bootstrap.sh")
      << "echo \"bootstrap $*\" >> '" << log.string() << "'\n"
      << "mkdir -p \"$SNAPROM_BUILD_DIR/tools\"\n"
      << "printf '#!/bin/sh\\necho \"program $*\"\\n' > \"$SNAPROM_BUILD_DIR/tools/snaprom\"\n"
      << "chmod +x \"$SNAPROM_BUILD_DIR/tools/snaprom\"\n";
  const std::string wrapper = "'" + (co / "snaprom").string() + "' version";

  ShellRun r = shell(wrapper, work);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "program version\n");
  EXPECT_EQ(r.err.rfind("snaprom: first run: ", 0), 0u) << r.err;
  EXPECT_EQ(test::readText(log), "bootstrap --target snaprom_cli\n");

  // Nothing changed: no bootstrap, no output of the wrapper's own, the program's start barely delayed.
  std::vector<double> via, direct;
  const std::string program = "'" + (co / "build/tools/snaprom").string() + "' version";
  for (int i = 0; i < 9; ++i) {
    r = shell(wrapper, work);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "program version\n");
    EXPECT_EQ(r.err, "");
    via.push_back(r.seconds);
    direct.push_back(shell(program, work).seconds);
  }
  EXPECT_EQ(lines(test::readText(log)), 1u) << "bootstrapped again without a change";
  std::sort(via.begin(), via.end());
  std::sort(direct.begin(), direct.end());
  std::printf("median of 9: wrapper %.3f s, program started directly %.3f s\n", via[4], direct[4]);
  EXPECT_LT(via[4] - direct[4], 0.2) << "median wrapper " << via[4] << " s vs program " << direct[4] << " s";

  // A changed source file: bootstrap again, saying why.
  fs::last_write_time(co / "libsrc/core/a.cc", fs::file_time_type::clock::now() + std::chrono::seconds(5));
  r = shell(wrapper, work);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("snaprom: sources changed since the last build", 0), 0u) << r.err;
  EXPECT_EQ(lines(test::readText(log)), 2u);
}

}  // namespace
}  // namespace snaprom
