// README's five-minute tour parses (issue 19, item 8), fast: every line names a subcommand and options
// the program accepts (run with --print-config, which parses and exits), every input file of a line is
// the -o output of an earlier line (or the third-party data, named as optional), and no line uses a
// file nothing makes (the former big.h5). readme_tour_slow_test.cc runs the lines.
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "readme_tour.h"

namespace snaprom {
namespace {

TEST(ReadmeTour, EveryLineParsesAndEveryInputIsMadeEarlier) {
  if (test::cliPath().empty()) GTEST_SKIP() << "the snaprom program is not built";
  const auto lines = test::readmeTour();
  ASSERT_GE(lines.size(), 10u) << "README.md: no tour found";
  std::set<std::string> made;
  test::TempDir dir;
  for (const auto& t : lines) {
    ASSERT_EQ(t.command.rfind("./snaprom", 0), 0u) << t.command;
    // Files the line reads: *.h5 / *.mat arguments that are not its output.
    std::smatch m;
    std::string rest = t.command;
    while (std::regex_search(rest, m, std::regex(R"((\S+\.(?:h5|mat)))"))) {
      const std::string f = m[1];
      rest = m.suffix();
      if (f == t.output) continue;
      EXPECT_TRUE(made.count(f)) << "README tour: '" << f << "' in\n  " << t.command
                                 << "\nis not made by an earlier line";
    }
    if (!t.output.empty()) made.insert(t.output);
    if (t.needs_shared_data) {
      EXPECT_NE(t.comment.find("../shared/data"), std::string::npos)
          << "a line that needs the third-party data must say so: " << t.command;
    }
    if (t.command == "./snaprom --help") continue;
    // The subcommand and its options parse (no computation; required options may come from a config).
    const std::string cmd = "cd '" + dir.path().string() + "' && " +
                            test::tourShellCommand(t, " --print-config") + " >out.txt 2>err.txt </dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << "README tour line does not parse:\n  " << t.command << "\n"
                                           << test::readText(dir / "err.txt");
  }
}

}  // namespace
}  // namespace snaprom
