// The grid-density study S3 (seed 003 Fig. 5) on the plant's standard set, through the CLI: the
// stated finding must carry the numbers of the curves the same run reports (--json), recomputed
// here from those curves, and its verdict must follow from them. Slow: the standard set (16 speeds)
// and three refits; a few minutes on 2 cores.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "report/report_writer.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(ComparePlant, GridDensityFindingIsComputedFromTheCurves) {
  test::TempDir tmp;
  const auto d = tmp / "std.h5";
  auto r = test::runCli("-q plant generate --config '" +
                        (test::sourceDir() / "datasets/standard/seed003_wing.json").string() + "' -o '" +
                        d.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("-q --json compare '" + d.string() + "' --study S3 --orders 10:2:30 --detail-order 14 " +
                   "--grid-sizes 4,16 -o '" + (tmp / "rep").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // worst coarse/fine ratio of eta1 (output 0) per method, from the reported curves
  std::map<std::string, std::map<int, double>> coarse, fine;
  for (const auto& c : j["curves"]) {
    if (c["study"] != "S3") continue;
    const std::string cn = c["case"];
    auto& dst = cn.find("n_g=4") != std::string::npos ? coarse : fine;
    for (std::size_t k = 0; k < c["orders"].size(); ++k)
      dst[c["method"]][c["orders"][k].get<int>()] = c["errors_percent"][k][0].get<double>();
  }
  ASSERT_EQ(coarse.size(), 3u);
  std::map<std::string, double> worst;
  for (const auto& [m, e] : coarse)
    for (const auto& [o, v] : e) worst[m] = std::max(worst[m], v / fine[m].at(o));
  std::string finding;
  for (const auto& f : j["findings"])
    if (f.get<std::string>().find("Grid density") != std::string::npos) finding = f;
  ASSERT_FALSE(finding.empty()) << r.out;
  for (const auto& [m, label] :
       std::map<std::string, std::string>{{"admdc", "aDMDc"}, {"iorom", "IOROM"}, {"bmd", "BMD"}})
    EXPECT_NE(finding.find(label + " " + report::formatNumber(worst[m], 3) + "×"), std::string::npos)
        << label << " worst ratio " << worst[m] << "\n"
        << finding;
  const bool paper = worst["bmd"] > worst["admdc"] || worst["iorom"] > worst["admdc"];
  if (!paper) {
    EXPECT_NE(finding.find("unlike seed 003 Fig. 5"), std::string::npos) << finding;
  }
  std::cout << finding << "\n";
}

}  // namespace
}  // namespace snaprom
