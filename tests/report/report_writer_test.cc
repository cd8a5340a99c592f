// Report folder: Markdown/HTML/CSV carry the same cell strings; SVG plots are well-formed.
#include "report/report_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "report/svg_plot.h"
#include "support/test_support.h"

namespace snaprom::report {
namespace {

TEST(SvgPlot, NiceTicksCoverRange) {
  const auto t = niceTicks(0.13, 9.7);
  ASSERT_GE(t.size(), 4u);
  EXPECT_GE(t.front(), 0.13 - 1e-12);
  EXPECT_LE(t.back(), 9.7 + 1e-12);
  for (std::size_t i = 2; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], t[1] - t[0], 1e-12);
}

TEST(SvgPlot, LogAxisSkipsNonPositiveAndDrawsEverySeries) {
  Series a{"a", {1, 2, 3}, {10, 1, 0.1}, "", true, true, false};
  Series b{"b", {1, 2, 3}, {5, -1, 0.5}, "", false, true, false};
  PlotOptions o;
  o.log_y = true;
  o.title = "t <&>";
  const std::string svg = linePlot({a, b}, o);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("t &lt;&amp;&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  // Two paths (one per series); series b is broken at the non-positive value: two M commands.
  std::size_t paths = 0;
  for (std::size_t p = svg.find("<path"); p != std::string::npos; p = svg.find("<path", p + 1)) ++paths;
  EXPECT_EQ(paths, 2u);
  EXPECT_EQ(std::count(svg.begin(), svg.end(), 'M'), 3);
}

TEST(Report, TablesAgreeAcrossMarkdownHtmlAndCsv) {
  test::TempDir tmp;
  Report r("Test report");
  r.heading("Section");
  r.paragraph("Some **bold** text.");
  r.table({"errors", "Errors in %", {"n_z", "bmd", "iorom"}, {{"1", formatNumber(12.3456), "a,b"}}});
  r.figure({"fig", "A figure", linePlot({Series{"s", {0, 1}, {0, 1}, "", false}}, PlotOptions{})});
  r.write(tmp / "rep");
  const std::string csv = test::readText(tmp / "rep/errors.csv");
  EXPECT_EQ(csv, "n_z,bmd,iorom\n1,12.35,\"a,b\"\n");
  const std::string md = test::readText(tmp / "rep/report.md");
  EXPECT_NE(md.find("| 1 | 12.35 | a,b |"), std::string::npos) << md;
  const std::string html = test::readText(tmp / "rep/report.html");
  EXPECT_NE(html.find("<td>12.35</td>"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("<b>bold</b>"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(tmp / "rep/fig.svg"));
  // No temporary files left behind.
  for (const auto& e : std::filesystem::directory_iterator(tmp / "rep"))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Report, CreatesMissingParentsAndRefusesANonFolder) {
  Report r("x");
  test::TempDir tmp;
  r.write(tmp / "a/b/rep/");  // parents created, trailing slash fine
  EXPECT_TRUE(std::filesystem::exists(tmp / "a/b/rep/report.html"));
  std::ofstream(tmp / "file.txt") << "x";
  EXPECT_THROW(r.write(tmp / "file.txt"), FileError);
  EXPECT_THROW(r.write(tmp / "file.txt/rep"), FileError);
  EXPECT_THROW(checkFolderPath(tmp / "file.txt/rep"), FileError);
  EXPECT_NO_THROW(checkFolderPath(tmp / "new/one/"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "new"));  // checked, not created
}

TEST(Report, FormatNumber) {
  EXPECT_EQ(formatNumber(12.3456, 4), "12.35");
  EXPECT_EQ(formatNumber(0.012345, 3), "0.0123");
  EXPECT_EQ(formatNumber(1234.7, 3), "1235");
  EXPECT_EQ(formatNumber(1e-7, 3), "1.00e-07");
}

}  // namespace
}  // namespace snaprom::report
