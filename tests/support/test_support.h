#pragma once
// Shared test helpers: reference-data location, named-tolerance matrix comparison that prints
// sizes, worst index and values (STYLE.md §8), temporary folders, and running the snaprom CLI.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <string>

namespace snaprom::test {

// ../shared/data (or $SNAPROM_DATA_DIR). Empty path if absent.
std::filesystem::path dataDir();
// dataDir()/sub if it exists, else empty.
std::filesystem::path dataPath(const std::string& sub);

// In a realdata test: skips with a message when the folder is absent.
#define SNAPROM_REQUIRE_DATA(var, sub)                                \
  const std::filesystem::path var = ::snaprom::test::dataPath(sub);   \
  if (var.empty())                                                    \
  GTEST_SKIP() << "reference data '" << (sub) << "' not found under " \
               << "../shared/data or $SNAPROM_DATA_DIR; skipping"

// Relative Frobenius-norm difference ‖A − B‖ / max(‖B‖, tiny) ≤ tol, or a failure that prints the
// sizes, the worst entry (index, both values) and both norms. `what` names the quantity.
::testing::AssertionResult matricesNear(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                        const Eigen::Ref<const Eigen::MatrixXd>& B, double tol,
                                        const std::string& what = "matrix");
// Max-abs-entry version: max |A − B| ≤ tol.
::testing::AssertionResult matricesNearAbs(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                           const Eigen::Ref<const Eigen::MatrixXd>& B, double tol,
                                           const std::string& what = "matrix");

// The seed used by randomized tests: $SNAPROM_TEST_SEED or the given default; printed once.
std::uint64_t testSeed(std::uint64_t fallback = 20261212);

// A fresh temporary folder removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

struct CliResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs the snaprom CLI with the given argument string (shell-quoted by the caller).
// GTEST_SKIP is the caller's business when cliPath() is empty.
CliResult runCli(const std::string& args, const std::filesystem::path& cwd = {});
std::string cliPath();
// Path of the source tree (for datasets/ configs etc.).
std::filesystem::path sourceDir();
// The whole content of a text file ("" when it cannot be read).
std::string readText(const std::filesystem::path& path);

}  // namespace snaprom::test

namespace snaprom::test {

// Renders a local HTML file in headless Chromium (Debian's /usr/bin/chromium): the DOM after load,
// Chromium's log lines (console messages are logged as "CONSOLE(...)"), and a PNG screenshot.
struct BrowserRender {
  bool available = false;  // false when chromium is not installed
  int exit_code = -1;
  std::string dom, log;
  std::filesystem::path screenshot;  // PNG inside `workdir`
};
std::string chromiumPath();  // empty when not installed
BrowserRender renderInBrowser(const std::filesystem::path& html, const std::filesystem::path& workdir,
                              int width = 1200, int height = 2000);

// Layout of a page rendered `width` pixels wide (a copy of `html` with a script that records, after
// load, document.documentElement.scrollWidth, window.innerWidth, the rightmost edge of any table or
// figure and the number of SVG figures with a non-zero rendered size), plus the render itself.
struct PageLayout {
  BrowserRender render;
  int scroll_width = -1, window_width = -1, widest_right = -1, visible_svgs = -1;
  bool measured() const { return scroll_width >= 0; }
};
PageLayout measurePage(const std::filesystem::path& html, const std::filesystem::path& workdir,
                       int width = 1100, int height = 2000);

}  // namespace snaprom::test
