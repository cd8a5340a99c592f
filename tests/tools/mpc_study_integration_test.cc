// `snaprom mpc --study` (seed 003 Fig. 9) and `snaprom mpc --model BANK.h5` through the CLI on a
// small wing (coarse lattice, 3 grid speeds, short runs): the report files exist, the CSV of the
// J_CL table holds the same cells as the Markdown table, the normalisation entry is exactly 1 and
// every ratio is J_CL / J_CL(reference) recomputed from the JSON, J_CL is the mean over the turbulence
// seeds and the factor's spread is max − min of the per-seed factors, every case has a verdict, the
// seed-003 tuning runs beside the default, orders above the data's rank are skipped and listed, the
// input bounds hold, bad options exit 2.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.h"

namespace snaprom {
namespace {

const char* kWing =
    R"({"chord_panels": 2, "span_panels": 4, "wake_rows": 12, "modes": 2, "quadrature_points": 64})";

std::filesystem::path generatorConfig(const test::TempDir& tmp) {
  const auto cfg = tmp / "gen.json";
  std::ofstream(cfg) << R"({"speeds": [20, 35, 50], "samples": 400, "gramian_samples": 150,
                           "initial_state_directions": 2, "wing": )"
                     << kWing << "}";
  return cfg;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// Rows of the Markdown table that follows the caption naming `csv_name` (header first, no rule).
std::vector<std::vector<std::string>> markdownTable(const std::string& md, const std::string& csv_name) {
  std::vector<std::vector<std::string>> rows;
  const auto at = md.find("(`" + csv_name + "`)");
  if (at == std::string::npos) return rows;
  std::stringstream ss(md.substr(at));
  std::string line;
  std::getline(ss, line);  // caption
  while (std::getline(ss, line)) {
    if (line.empty() && rows.empty()) continue;
    if (line.empty() || line[0] != '|') break;
    if (line.find("---") != std::string::npos) continue;
    std::vector<std::string> cells;
    std::stringstream ls(line.substr(1));
    std::string cell;
    while (std::getline(ls, cell, '|')) {
      const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
      cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
    }
    rows.push_back(cells);
  }
  return rows;
}

TEST(MpcStudyCli, WritesTheFig9ReportNormalisedByBmd) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const auto rep = tmp / "study";
  // Order 200 exceeds n_x of this wing (127): it must be skipped and listed, not fatal.
  const auto r = test::runCli("-q --json mpc --study --generator-config '" + generatorConfig(tmp).string() +
                              "' --orders 4,6,200 --duration 1.2 -o '" + rep.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"report.md", "report.html", "jcl_ratio.csv", "jcl_vs_exact.csv", "jcl_details.csv",
                        "step_times.csv", "jcl_ratio_lift.svg", "jcl_ratio_bending.svg", "history_lift.svg",
                        "history_bending.svg", "study.json"})
    EXPECT_TRUE(std::filesystem::exists(rep / f)) << f;

  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j, nlohmann::json::parse(test::readText(rep / "study.json")));
  // BMD 40 is not available: the highest BMD order fitted is the reference (named in the report).
  for (const char* c : {"lift", "bending"}) EXPECT_EQ(j["reference"][c], "bmd 6") << c;
  EXPECT_EQ(j["preset"], "default");
  EXPECT_EQ(j["seeds"].size(), 3u);
  for (const char* c : {"lift", "bending"}) {
    EXPECT_TRUE(j["verdict"][c]["exact_lowest"].is_boolean()) << c;
    EXPECT_EQ(j["exact"][c]["J_CL_seeds"].size(), 3u);
    EXPECT_EQ(j["seed_preset"]["exact"][c]["J_CL_seeds"].size(), 1u) << "seed tuning: first seed only";
  }
  EXPECT_EQ(j["seed_preset"]["tuning"]["horizon"], 10);
  EXPECT_EQ(j["seed_preset"]["entries"].size(), j["entries"].size());
  int references = 0, entries = 0;
  for (const auto& e : j["entries"]) {
    ++entries;
    const std::string c = e["case"];
    const double J = e["J_CL"], Jref = j["reference_J"][c], Jex = j["exact"][c]["J_CL"];
    EXPECT_DOUBLE_EQ(e["ratio"].get<double>(), J / Jref);
    EXPECT_DOUBLE_EQ(e["factor_vs_exact"].get<double>(), J / Jex);
    const auto& Js = e["J_CL_seeds"];
    const auto& Jxs = j["exact"][c]["J_CL_seeds"];
    ASSERT_EQ(Js.size(), 3u);
    double mean = 0.0, lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < 3; ++i) {
      mean += Js[i].get<double>() / 3.0;
      const double f = Js[i].get<double>() / Jxs[i].get<double>();
      EXPECT_DOUBLE_EQ(e["factor_seeds"][i].get<double>(), f);
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
    EXPECT_NEAR(J, mean, 1e-12 * mean);
    EXPECT_NEAR(e["factor_spread"].get<double>(), hi - lo, 1e-12);
    EXPECT_GE(e["bound_fraction"].get<double>(), 0.0);
    EXPECT_LE(e["bound_fraction"].get<double>(), 1.0);
    EXPECT_GT(e["prediction_error"]["starts"].get<int>(), 0);
    EXPECT_GE(e["prediction_error"]["final_rms"].get<double>(), 0.0);
    EXPECT_EQ(e["max_bound_violation"].get<double>(), 0.0) << "|F_s| <= 3 violated";
    if (e["method"] == "bmd" && e["order"] == 6) {
      ++references;
      EXPECT_EQ(e["ratio"].get<double>(), 1.0);  // exactly: J / J
    }
  }
  EXPECT_EQ(references, 2);
  EXPECT_EQ(entries, 2 * 3 * 2);  // cases × methods × feasible orders
  const std::string skipped = j["skipped"].dump();
  for (const char* m : {"admdc n_z = 200", "iorom n_z = 200", "bmd n_z = 200"})
    EXPECT_NE(skipped.find(m), std::string::npos) << m << " in " << skipped;

  // The CSV of the Fig. 9 table holds exactly the Markdown table's cells.
  const std::string md = test::readText(rep / "report.md");
  const auto table = markdownTable(md, "jcl_ratio.csv");
  std::stringstream csv(test::readText(rep / "jcl_ratio.csv"));
  std::string line;
  std::size_t i = 0;
  while (std::getline(csv, line)) {
    ASSERT_LT(i, table.size()) << line;
    EXPECT_EQ(splitCsvLine(line), table[i]) << "row " << i;
    ++i;
  }
  EXPECT_EQ(i, table.size());
  ASSERT_EQ(table.size(), 3u);  // header + n_z = 4, 6
  const auto& header = table[0];
  const auto col = std::find(header.begin(), header.end(), "lift BMD") - header.begin();
  ASSERT_LT(col, static_cast<long>(header.size()));
  EXPECT_EQ(table[2][col], "1.000");
  EXPECT_NE(md.find("n_z = 200: not fitted"), std::string::npos);
  EXPECT_NE(md.find("Why this default"), std::string::npos);
  EXPECT_NE(md.find("seed-003 tuning"), std::string::npos);
}

TEST(MpcStudyCli, BankModelInTheClosedLoop) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const auto d = tmp / "d.h5";
  auto r = test::runCli("-q plant generate --config '" + generatorConfig(tmp).string() + "' -o '" +
                        d.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = tmp / "bank.h5";
  r = test::runCli("-q fit '" + d.string() + "' --method admdc --order 6 --out-of-grid clamp -o '" +
                   m.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto wing = tmp / "wing.json";
  std::ofstream(wing) << kWing;
  r = test::runCli("-q --json mpc --model '" + m.string() +
                   "' --case lift --duration 1.2 --no-exact --plant-config '" + wing.string() + "' -o '" +
                   (tmp / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "admdc");
  EXPECT_EQ(j["bank_members"], 3);
  EXPECT_EQ(j["qp_not_solved"], 0);
  EXPECT_EQ(j["max_bound_violation"].get<double>(), 0.0);
  EXPECT_GT(j["J_CL"].get<double>(), 0.0);
  for (const char* f : {"lift.csv", "lift.h5", "lift.svg", "lift_input.svg", "lift_summary.json"})
    EXPECT_TRUE(std::filesystem::exists(tmp / "out" / f)) << f;
}

TEST(MpcStudyCli, BadOptionsExitTwo) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  auto r = test::runCli("mpc --study --cases roll -o '" + (tmp / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("roll"), std::string::npos) << r.err;
  r = test::runCli("mpc --study --orders 0 -o '" + (tmp / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = test::runCli("mpc --case lift -o '" + (tmp / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--model"), std::string::npos) << r.err;
  r = test::runCli("mpc --study --seeds 1,x -o '" + (tmp / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("seeds"), std::string::npos) << r.err;
  r = test::runCli("mpc --study --input-weight 0 --rate-weight 0 -o '" + (tmp / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("singular"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace snaprom
