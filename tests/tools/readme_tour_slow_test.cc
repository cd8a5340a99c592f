// README's five-minute tour runs top to bottom (issue 19, item 8) in a fresh folder, as a new user on a
// clean clone would type it (./snaprom is the built program here: the test does not bootstrap). Lines
// that need ../shared/data (the flexwing import and what reads its output) skip with a message when the
// data are absent; every other line must exit 0 and write its -o output. Slow: the standard set, the
// 3 × 30-order comparison and the Fig. 9 MPC study take minutes.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "readme_tour.h"

namespace snaprom {
namespace {

TEST(ReadmeTour, RunsTopToBottom) {
  if (test::cliPath().empty()) GTEST_SKIP() << "the snaprom program is not built";
  const auto lines = test::readmeTour();
  ASSERT_GE(lines.size(), 10u) << "README.md: no tour found";
  test::TempDir dir;
  std::set<std::string> missing;  // outputs of skipped lines
  int ran = 0, skipped = 0;
  for (const auto& t : lines) {
    bool skip = t.needs_shared_data && test::dataDir().empty();
    for (const auto& f : missing) skip = skip || t.command.find(f) != std::string::npos;
    if (skip) {
      std::cout << "[ SKIPPED  ] " << t.command
                << "\n             (needs ../shared/data or $SNAPROM_DATA_DIR, not found)\n";
      if (!t.output.empty()) missing.insert(t.output);
      ++skipped;
      continue;
    }
    const std::string cmd = "cd '" + dir.path().string() + "' && " + test::tourShellCommand(t) +
                            " >tour.out 2>tour.err </dev/null";
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(status, 0) << "README tour line failed:\n  " << t.command << "\n"
                         << test::readText(dir / "tour.err") << test::readText(dir / "tour.out");
    if (status != 0) return;  // later lines need this one's output
    if (!t.output.empty()) {
      EXPECT_TRUE(std::filesystem::exists(dir.path() / t.output))
          << t.output << " not written by\n  " << t.command;
    }
    ++ran;
  }
  std::cout << "README tour: " << ran << " lines ran, " << skipped << " skipped\n";
}

}  // namespace
}  // namespace snaprom
