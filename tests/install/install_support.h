#pragma once
// Shared by the install tests: installs this build into a temporary prefix and builds the downstream
// project tests/install/consumer against it (find_package(snaprom) + snaprom::snaprom).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "support/test_support.h"

namespace snaprom::test {

// Runs `cmd` in a shell; its stdout and stderr go to *out. Returns the exit code (-1: no exit).
inline int shell(const std::string& cmd, std::string* out) {
  TempDir t;
  const std::string log = (t / "log").string();
  const int rc = std::system((cmd + " >'" + log + "' 2>&1").c_str());
  *out = readText(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Installs into `prefix`, then configures and builds the consumer in `build` with the extra CMake
// arguments `cmake_args`. A failing step fails the calling test with that step's output.
inline void installAndBuildConsumer(const std::string& prefix, const std::string& build,
                                    const std::string& cmake_args) {
  std::string out;
  ASSERT_EQ(shell("cmake --install '" SNAPROM_BINARY_DIR "' --prefix '" + prefix + "'", &out), 0) << out;
  const std::string src = (sourceDir() / "tests/install/consumer").string();
  ASSERT_EQ(shell("cmake -S '" + src + "' -B '" + build + "' -DCMAKE_PREFIX_PATH='" + prefix +
                      "' -DCMAKE_BUILD_TYPE=Release " + cmake_args,
                  &out),
            0)
      << out;
  ASSERT_EQ(shell("cmake --build '" + build + "' -j2", &out), 0) << out;
}

}  // namespace snaprom::test
