// Additions to the SVG plots for the reduce report (issue 7): log10 x axis (Bode, ν-gap over frequency),
// scatter series (markers without lines, marker in the legend) and equal axis scaling (pole maps).
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include "report/svg_plot.h"

namespace snaprom::report {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::vector<std::pair<double, double>> circles(const std::string& svg) {
  std::vector<std::pair<double, double>> c;
  const std::regex re("<circle cx=\"([-0-9.]+)\" cy=\"([-0-9.]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    c.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
  return c;
}

TEST(SvgPlot, LogXAxisHasDecadeTicks) {
  Series s;
  s.label = "g";
  s.x = {0.01, 0.1, 1, 10, 100};
  s.y = {1, 2, 3, 4, 5};
  PlotOptions o;
  o.log_x = true;
  o.legend = false;
  const std::string svg = linePlot({s}, o);
  for (const char* t : {">0.01<", ">0.1<", ">1<", ">10<", ">100<"})
    EXPECT_NE(svg.find(t), std::string::npos) << t;
  // Equal ratios are equal pixel distances: the path's x coordinates are equally spaced.
  const std::regex re("[ML]([0-9.]+),");
  std::vector<double> x;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re); it != std::sregex_iterator(); ++it)
    x.push_back(std::stod((*it)[1]));
  ASSERT_EQ(x.size(), 5u);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(x[i + 1] - x[i], x[1] - x[0], 0.02);
  // Non-positive x cannot be drawn on a log axis: skipped, not NaN in the document.
  s.x[0] = 0.0;
  EXPECT_EQ(linePlot({s}, o).find("nan"), std::string::npos);
}

TEST(SvgPlot, ScatterSeriesAndEqualAspect) {
  Series pts{"poles", {1, -1, 0, 0}, {0, 0, 1, -1}, "", true, false};
  pts.marker_radius = 4;
  PlotOptions o;
  o.width = 700;
  o.height = 400;
  o.equal_aspect = true;
  const std::string svg = linePlot({pts}, o);
  EXPECT_EQ(count(svg, "<path"), 0u);         // no line for a scatter series
  EXPECT_EQ(count(svg, "<circle"), 4u + 1u);  // four markers and the legend marker
  EXPECT_NE(svg.find("r=\"4.00\""), std::string::npos);
  const auto c = circles(svg);
  const double dx = c[0].first - c[1].first, dy = c[3].second - c[2].second;  // 2 units each
  EXPECT_GT(dx, 50.0);
  EXPECT_NEAR(dx, dy, 0.05);  // same pixels per unit on both axes
}

}  // namespace
}  // namespace snaprom::report
