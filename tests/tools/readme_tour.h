#pragma once
// README.md's "five-minute tour" as data (issue 19, item 8): the command lines of its first ```sh block
// after the heading, with their trailing comments, the `-o` output each writes, and what a line needs
// that a clean clone may lack (../shared/data). The tour tests run these lines, not a copy of them.
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace snaprom::test {

struct TourLine {
  std::string command;  // "./snaprom fit --method bmd ..." (comment removed)
  std::string comment;
  std::string output;  // the -o argument, "" if none
  bool needs_shared_data = false;
};

inline std::vector<TourLine> readmeTour() {
  std::istringstream in(readText(sourceDir() / "README.md"));
  std::vector<TourLine> lines;
  bool heading = false, block = false;
  for (std::string l; std::getline(in, l);) {
    if (!heading) {
      heading = l.rfind("## A five-minute tour", 0) == 0;
      continue;
    }
    if (!block) {
      block = l.rfind("```sh", 0) == 0;
      continue;
    }
    if (l.rfind("```", 0) == 0) break;
    if (l.find_first_not_of(' ') == std::string::npos) continue;
    TourLine t;
    const std::size_t hash = l.find("  #");
    t.command = l.substr(0, hash);
    while (!t.command.empty() && t.command.back() == ' ') t.command.pop_back();
    if (hash != std::string::npos) t.comment = l.substr(l.find_first_not_of(" #", hash));
    std::smatch m;
    if (std::regex_search(t.command, m, std::regex(R"((?:^|\s)(?:-o|--output)\s+(\S+))"))) t.output = m[1];
    t.needs_shared_data = t.command.find("../shared/data") != std::string::npos;
    lines.push_back(t);
  }
  return lines;
}

// The line as a shell command: the built program for ./snaprom, the data folder for ../shared/data.
inline std::string tourShellCommand(const TourLine& t, const std::string& extra_global_flags = "") {
  std::string c = t.command;
  const std::string prog = "./snaprom";
  if (c.rfind(prog, 0) == 0) c = "'" + cliPath() + "'" + extra_global_flags + c.substr(prog.size());
  const std::string shared = "../shared/data";
  for (std::size_t k; (k = c.find(shared)) != std::string::npos;)
    c.replace(k, shared.size(), "'" + dataDir().string() + "'");
  return c;
}

}  // namespace snaprom::test
