// One definition per class name in namespace snaprom (issue 20, found by the ASan build): two
// headers defining `struct PointDiagnostics` (lpv/lpv_diagnostics.h and solvers/dataset_generator.h)
// broke the one-definition rule, and the linker kept one std::vector<PointDiagnostics> destructor
// for both, so the lpv diagnostics' Eigen members were never freed (LeakSanitizer in every
// `snaprom fit`). The compiler cannot see this across translation units, so the headers are scanned:
// every class/struct/enum defined at namespace scope (column 0, as the code is formatted) in a header
// of the library, the solvers or the CLI must have a name no other header defines.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;

TEST(UniqueTypeNames, NamespaceScopeClassesAreDefinedOnce) {
  const fs::path root = test::sourceDir();
  const std::regex def(R"(^(?:struct|class|enum class|enum)\s+(\w+)(?:\s+final)?\s*(?::[^;{]*)?\{)");
  std::map<std::string, std::vector<std::string>> where;
  std::size_t headers = 0;
  for (const char* dir : {"libsrc", "solvers", "tools"}) {
    ASSERT_TRUE(fs::is_directory(root / dir)) << root / dir;
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      if (e.path().extension() != ".h") continue;
      ++headers;
      std::ifstream in(e.path());
      std::string line;
      std::smatch m;
      while (std::getline(in, line))
        if (std::regex_search(line, m, def)) where[m[1]].push_back(fs::relative(e.path(), root).string());
    }
  }
  EXPECT_GT(headers, 50u);               // the scan found the headers
  EXPECT_TRUE(where.count("LpvModel"));  // and the definitions in them
  for (const auto& [name, files] : where) {
    std::string list;
    for (const auto& f : files) list += " " + f;
    EXPECT_EQ(files.size(), 1u) << name << " is defined in" << list;
  }
}

}  // namespace
}  // namespace snaprom
