// Issue 19, items 5 and 7 through the CLI on a small data set of the built-in plant: `info MODEL.h5`
// names the channels with their units (text and --json, as stored by the data set); `plot MODEL.h5
// -o DIR [--data]` writes the pole map, HSV decay and σ_max figures, the σ_max of the fitted model
// against the data set's exact linear models (plant export-linear); the reports render in headless
// Chromium (tests skip with a message without it) with visible figures and nothing wider than an
// 1100 px page, including the comparison report with its time histories (physical units, V(t)).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace snaprom {
namespace {

class ModelPlotCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp = new test::TempDir;
    std::ofstream(*tmp / "small.json") << R"({"speeds": [20, 35, 50], "samples": 400, "gramian_samples": 150,
                                            "s1_speeds": [35], "sweep_duration": 1.2})";
    data = (*tmp / "small.h5").string();
    auto r =
        test::runCli("-q plant generate --config '" + (*tmp / "small.json").string() + "' -o '" + data + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    linear = (*tmp / "linear.h5").string();
    r = test::runCli("-q plant export-linear '" + data + "' -o '" + linear + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    model = (*tmp / "bmd6.h5").string();
    r = test::runCli("-q fit --method bmd --order 6 '" + data + "' -o '" + model + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete tmp; }
  static test::TempDir* tmp;
  static std::string data, linear, model;
};
test::TempDir* ModelPlotCli::tmp = nullptr;
std::string ModelPlotCli::data, ModelPlotCli::linear, ModelPlotCli::model;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST_F(ModelPlotCli, InfoNamesChannelsAndUnits) {
  // Reference: the data set's own channel attributes (docs/plant.md's wing outputs and inputs).
  auto r = test::runCli("--json info '" + model + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["inputs"].size(), 6u);
  EXPECT_EQ(j["inputs"][0]["name"], "alpha");
  EXPECT_EQ(j["inputs"][0]["unit"], "rad");
  EXPECT_EQ(j["inputs"][1]["unit"], "rad/s");
  ASSERT_EQ(j["outputs"].size(), 6u);
  EXPECT_EQ(j["outputs"][5]["name"], "tip");
  EXPECT_EQ(j["outputs"][5]["unit"], "m");
  EXPECT_EQ(j["parameters"][0]["name"], "V");
  EXPECT_EQ(j["parameters"][0]["unit"], "m/s");
  EXPECT_EQ(j["output_range"].size(), 6u);
  r = test::runCli("info '" + model + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("inputs: alpha [rad] p [rad/s]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tip [m]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(V [m/s])"), std::string::npos) << r.out;
}

TEST_F(ModelPlotCli, PlotWritesThePoleMapHsvAndSigmaMaxAgainstTheData) {
  const std::filesystem::path dir = *tmp / "plots/a/";  // parents created, trailing slash fine
  auto r = test::runCli("--json plot '" + model + "' --data '" + linear + "' -o '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "every grid point has its data model: no warning";
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["figures"], (nlohmann::json{"poles.svg", "hsv.svg", "sigma_max.svg"}));
  for (const char* f : {"report.html", "report.md", "poles.svg", "hsv.svg", "sigma_max.svg", "points.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // Pole map: 3 points × 6 eigenvalues + 3 legend markers; the parameter by name and unit.
  const std::string poles = test::readText(dir / "poles.svg");
  EXPECT_EQ(count(poles, "<circle"), 3u * 6u + 3u);
  EXPECT_NE(poles.find("V = 35 m/s"), std::string::npos);
  // σ_max: a solid model curve and a dashed data curve per default point (first, middle, last).
  const std::string sig = test::readText(dir / "sigma_max.svg");
  EXPECT_NE(sig.find("V = 50 m/s data"), std::string::npos);
  EXPECT_EQ(count(sig, "stroke-dasharray"), 2u * 3u);
  const std::string html = test::readText(dir / "report.html");
  EXPECT_NE(html.find("V (m/s)"), std::string::npos);
  EXPECT_NE(html.find("tip (m)"), std::string::npos);

  // Without --data the figure says how to add the exact models; a chosen point; errors exit 2.
  r = test::runCli("plot '" + model + "' --points P001 -o '" + (*tmp / "plots/b").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(test::readText(*tmp / "plots/b/report.md").find("--data"), std::string::npos);
  EXPECT_EQ(count(test::readText(*tmp / "plots/b/sigma_max.svg"), "<path"), 1u);
  r = test::runCli("plot '" + model + "' --points P007 -o '" + (*tmp / "plots/c").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("P007"), std::string::npos) << r.err;
  r = test::runCli("plot '" + data + "' -o '" + (*tmp / "plots/d").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not a snaprom model file"), std::string::npos) << r.err;
}

// The page is 1100 px: nothing may stick out (no horizontal scrolling), every figure renders.
void expectFitsThePage(const std::filesystem::path& html, const std::filesystem::path& work,
                       std::size_t figures, const std::string& keep_as) {
  std::filesystem::create_directories(work);
  const test::PageLayout l = test::measurePage(html, work, 1100, 3000);
  ASSERT_TRUE(l.render.available);
  EXPECT_EQ(l.render.exit_code, 0) << l.render.log;
  ASSERT_TRUE(l.measured()) << l.render.dom.substr(0, 2000) << l.render.log;
  EXPECT_EQ(l.window_width, 1100);
  EXPECT_LE(l.scroll_width, l.window_width) << "the page scrolls sideways";
  EXPECT_LE(l.widest_right, l.window_width) << "a table or figure is wider than the page";
  EXPECT_EQ(l.visible_svgs, static_cast<int>(figures));
  ASSERT_TRUE(std::filesystem::exists(l.render.screenshot)) << l.render.log;
  EXPECT_GT(std::filesystem::file_size(l.render.screenshot), 20000u) << "screenshot looks blank";
  if (const char* keep = std::getenv("SNAPROM_SCREENSHOT_DIR"); keep && *keep)
    std::filesystem::copy_file(l.render.screenshot, std::filesystem::path(keep) / keep_as,
                               std::filesystem::copy_options::overwrite_existing);
}

TEST_F(ModelPlotCli, PlotReportRendersWithinThePage) {
  if (test::chromiumPath().empty())
    GTEST_SKIP() << "chromium not installed (scripts/bootstrap.sh installs it)";
  const std::filesystem::path dir = *tmp / "plots/render";
  const auto r = test::runCli("-q plot '" + model + "' --data '" + linear + "' -o '" + dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectFitsThePage(dir / "report.html", *tmp / "browser1", 3, "model_plot_render.png");
}

TEST_F(ModelPlotCli, CompareReportRendersWithinThePage) {
  if (test::chromiumPath().empty())
    GTEST_SKIP() << "chromium not installed (scripts/bootstrap.sh installs it)";
  // Three methods × three sweeps: the S2 table that was 1430 px wide. The data set with linear
  // models, so the report's σ_max plots show them too.
  const std::filesystem::path dir = *tmp / "compare";
  const auto r = test::runCli("-q compare '" + linear +
                              "' --methods admdc,iorom,bmd --orders 2,6 --detail-order 6 "
                              "--study S2,S4 -o '" +
                              dir.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The model plots of `snaprom plot` for each method at the detail order.
  for (const char* m : {"admdc", "iorom", "bmd"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / ("model_poles_" + std::string(m) + ".svg"))) << m;
    const std::filesystem::path sig = dir / ("model_sigma_max_" + std::string(m) + ".svg");
    ASSERT_TRUE(std::filesystem::exists(sig)) << m;
    EXPECT_NE(test::readText(sig).find("V = 50 m/s data"), std::string::npos) << m;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "model_hsv_bmd.svg"));
  const std::string md = test::readText(dir / "report.md");
  EXPECT_NE(md.find("eta1 in kg^0.5 m"), std::string::npos) << "time histories in physical units";
  EXPECT_NE(md.find("V (m/s) along the run (right axis)"), std::string::npos);
  std::size_t svgs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) svgs += e.path().extension() == ".svg";
  expectFitsThePage(dir / "report.html", *tmp / "browser2", svgs, "compare_report_render.png");
}

}  // namespace
}  // namespace snaprom
