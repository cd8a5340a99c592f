// `snaprom plant generate / export-linear` end to end on the typical-section recipe
// (datasets/standard/typical_section.json): exit codes, printed time, reproducible files, errors.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "io/dataset_file.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

std::string recipe() {
  return (test::sourceDir() / "datasets/standard/typical_section.json").string();
}

void writeJson(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

TEST(PlantCli, GenerateTwiceGivesTheSameArraysAndExportLinearAddsModels) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const auto a = tmp / "a.h5", b = tmp / "b.h5";
  auto r = test::runCli("--config " + recipe() + " plant generate -o " + a.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("generated in"), std::string::npos) << r.out;
  r = test::runCli("--config " + recipe() + " plant generate -o " + b.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Dataset da = readDataset(a.string()), db = readDataset(b.string());
  ASSERT_EQ(da.points.size(), 16u);
  for (std::size_t j = 0; j < da.points.size(); ++j)
    for (std::size_t k = 0; k < da.points[j].runs.size(); ++k) {
      const auto &x = da.points[j].runs[k].x, &y = db.points[j].runs[k].x;
      ASSERT_EQ(x.size(), y.size());
      EXPECT_EQ(std::memcmp(x.data(), y.data(), sizeof(double) * x.size()), 0) << da.points[j].runs[k].name;
    }
  auto ra = da.attributes, rb = db.attributes;
  ra.erase("generated_at");
  rb.erase("generated_at");
  EXPECT_EQ(ra, rb);
  r = test::runCli("plant export-linear " + a.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Dataset dl = readDataset(a.string());
  for (const auto& g : dl.points) {
    ASSERT_TRUE(g.model.has_value()) << g.id;
    EXPECT_EQ(g.model->A.rows(), dl.nx());
  }
}

TEST(PlantCli, BadConfigurationsExitTwoWithTheCause) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const std::string ts =
      R"("plant": "typical_section", "typical_section": {"semi_chord": 0.15, "panels": 8, "wake_panels": 60, "omega_theta": 200.0, "density": 1.225, "dt": 0.006, "cfl_one": false})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{" + ts + R"(, "speeds": [-20, 30]})", "speeds[0]"},
      {R"({"wing": {"chord_panels": 0}})", "chord_panels"},
      {"{" + ts + R"(, "amplitudes": {"elevator": 0.1}})", "unknown input name"},
      {R"({"dt": 0})", "dt"},
      {R"({"wing": {"dt": -0.006}})", "dt"},
      {"{" + ts + R"(, "speeds": [20, 80]})", "unstable"},  // A2D flutter ≈ 66 m/s here
  };
  int i = 0;
  for (const auto& [json, needle] : cases) {
    const auto cfg = tmp / ("bad" + std::to_string(i++) + ".json");
    writeJson(cfg, json);
    const auto r = test::runCli("--config " + cfg.string() + " plant generate -o " + (tmp / "x.h5").string());
    EXPECT_EQ(r.exit_code, 2) << json << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << json << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "x.h5"));
  }
  const auto r = test::runCli("plant export-linear " + (tmp / "missing.h5").string());
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace snaprom
