// The self-contained HTML report renders in a real headless browser (Debian's chromium): no console
// errors, every figure present as inline SVG, a non-trivial screenshot (issue 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "report/report_writer.h"
#include "report/svg_plot.h"
#include "support/test_support.h"

namespace snaprom::report {
namespace {

TEST(HtmlReport, RendersInHeadlessChromium) {
  if (test::chromiumPath().empty())
    GTEST_SKIP() << "chromium not installed (scripts/bootstrap.sh installs it)";
  test::TempDir tmp;
  Report r("Render check");
  r.paragraph("Two figures and a table.");
  std::vector<Series> s = {{"sin", {}, {}, "", false, true, false}, {"cos", {}, {}, "", true, true, true}};
  for (int i = 0; i <= 100; ++i) {
    s[0].x.push_back(i * 0.1);
    s[0].y.push_back(std::sin(i * 0.1));
    s[1].x.push_back(i * 0.1);
    s[1].y.push_back(std::cos(i * 0.1));
  }
  PlotOptions o;
  o.title = "Time history";
  r.figure({"f1", "first", linePlot(s, o)});
  o.log_y = true;
  s[0].y = {1, 0.1, 0.01};
  s[0].x = {1, 2, 3};
  r.figure({"f2", "second", linePlot({s[0]}, o)});
  r.table({"t", "table", {"a", "b"}, {{"1", "2"}}});
  r.write(tmp / "rep");
  const auto b = test::renderInBrowser(tmp / "rep/report.html", tmp.path());
  ASSERT_TRUE(b.available);
  EXPECT_EQ(b.exit_code, 0) << b.log;
  // Both inline SVG figures survive parsing (an XML error would drop them).
  std::size_t svgs = 0;
  for (auto p = b.dom.find("<svg"); p != std::string::npos; p = b.dom.find("<svg", p + 1)) ++svgs;
  EXPECT_EQ(svgs, 2u) << b.dom.substr(0, 2000);
  EXPECT_EQ(b.log.find("CONSOLE"), std::string::npos) << b.log;
  EXPECT_EQ(b.log.find("Uncaught"), std::string::npos) << b.log;
  ASSERT_TRUE(std::filesystem::exists(b.screenshot)) << b.log;
  EXPECT_GT(std::filesystem::file_size(b.screenshot), 20000u) << "screenshot looks blank";
  // SNAPROM_SCREENSHOT_DIR=folder keeps the screenshot for a person to look at.
  if (const char* keep = std::getenv("SNAPROM_SCREENSHOT_DIR"); keep && *keep)
    std::filesystem::copy_file(b.screenshot, std::filesystem::path(keep) / "html_report_render.png",
                               std::filesystem::copy_options::overwrite_existing);
}

}  // namespace
}  // namespace snaprom::report
