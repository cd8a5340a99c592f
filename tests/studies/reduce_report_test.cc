// writeReduceReport (studies/reduce_report.h) on systems whose ν-gap is known in closed form.
#include "studies/reduce_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Full model: G(s) = 1/(s + 1) with a second, unobservable state at −10. "Reduced" model: 2/(s + 1).
// With g = 1/(jω + 1), a = |g|²: κ(g, 2g) = |g| / √((1 + a)(1 + 4a)) (seed 000 eq. 33, SISO), largest
// at a = 1/2 (ω = 1 rad/s) with κ = 1/3; the same at every grid point and midpoint.
struct Case {
  ReduceReportInput in;
  Case() {
    StateSpace g;
    g.A = Eigen::Vector2d(-1.0, -10.0).asDiagonal();
    g.B = Eigen::Vector2d(1.0, 1.0);
    g.C = Eigen::RowVector2d(1.0, 0.0);
    g.D = Eigen::MatrixXd::Zero(1, 1);
    in.method = "oblique";
    in.dataset = "analytic";
    in.summary = "test case\n";
    in.grid = Grid::fromValues({0.0, 1.0, 2.0}, "V");
    in.model.method = "oblique_projection";
    in.model.grid = in.grid;
    for (int k = 0; k < 3; ++k) {
      in.full.push_back(g);
      in.ids.push_back("P00" + std::to_string(k));
      LocalModel m;
      m.F = Eigen::MatrixXd::Constant(1, 1, -1.0);
      m.G = Eigen::MatrixXd::Constant(1, 1, 1.0);
      m.H = Eigen::MatrixXd::Constant(1, 1, 2.0);
      m.D = Eigen::MatrixXd::Zero(1, 1);
      m.zbar = m.ubar = m.ybar = Eigen::VectorXd::Zero(1);
      in.model.points.push_back(m);
    }
  }
};

double kappa(double w) {
  const double a = 1.0 / (1.0 + w * w);
  return std::sqrt(a) / std::sqrt((1.0 + a) * (1.0 + 4.0 * a));
}

std::string readFile(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(ReduceReport, NuGapMatchesClosedFormAndFilesAreWritten) {
  const Case c;
  ReduceReportOptions o;
  o.wmin = 0.01;
  o.wmax = 100.0;
  o.frequencies = 201;  // ω = 1 rad/s is the middle frequency
  const test::TempDir dir;
  const ReduceReportResult r = writeReduceReport(c.in, o, dir.path() / "rep");
  constexpr double kTol = 1e-12;  // round-off of a 2-state Hessenberg solve and a 1 × 1 κ
  EXPECT_NEAR(r.max_nu_gap_grid, 1.0 / 3.0, kTol);
  ASSERT_TRUE(r.max_nu_gap_mid.has_value());
  EXPECT_NEAR(*r.max_nu_gap_mid, 1.0 / 3.0, kTol);
  ASSERT_TRUE(r.max_entry_jump.has_value());
  EXPECT_EQ(*r.max_entry_jump, 0.0);
  EXPECT_EQ(r.unstable_reduced_points, 0);
  EXPECT_FALSE(r.rate_stability_status.has_value());
  EXPECT_EQ(r.report, dir.path() / "rep" / "report.html");
  for (const char* f : {"report.html", "report.md", "poles.csv", "nu_gap.csv", "bode_sigma_max.csv"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "rep" / f)) << f;
  // Every row of nu_gap.csv: ω, then κ at the 3 grid points and the 2 midpoints.
  std::istringstream csv(readFile(dir.path() / "rep" / "nu_gap.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "omega,grid_P000,grid_P001,grid_P002,mid_P000_P001,mid_P001_P002");
  int rows = 0;
  while (std::getline(csv, line)) {
    std::istringstream ls(line);
    std::string cell;
    std::getline(ls, cell, ',');
    const double w = std::stod(cell);
    while (std::getline(ls, cell, ',')) EXPECT_NEAR(std::stod(cell), kappa(w), 1e-5 * kappa(w)) << line;
    ++rows;  // the CSV prints 6 significant digits: hence the relative 1e-5
  }
  EXPECT_EQ(rows, 201);
  // Both full poles (−1 and the unobservable −10) and the reduced pole appear in poles.csv.
  const std::string poles = readFile(dir.path() / "rep" / "poles.csv");
  EXPECT_NE(poles.find("P000,0,full,-10,0"), std::string::npos) << poles;
  EXPECT_NE(poles.find("P002,2,reduced,-1,0"), std::string::npos) << poles;
  const nlohmann::json j = r.toJson();
  EXPECT_NEAR(j.at("max_nu_gap_grid").get<double>(), 1.0 / 3.0, kTol);
  EXPECT_TRUE(j.contains("max_nu_gap_mid"));
  EXPECT_FALSE(j.contains("rate_stability_status"));
}

TEST(ReduceReport, RejectsBadOptionsAndInputs) {
  const test::TempDir dir;
  Case c;
  ReduceReportOptions o;
  o.wmin = 0.0;
  EXPECT_THROW(writeReduceReport(c.in, o, dir.path() / "a"), OptionError);
  o = {};
  o.wmax = o.wmin;
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.frequencies = 0;
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.bode_points = {"P009"};
  EXPECT_THROW(writeReduceReport(c.in, o, dir.path() / "b"), OptionError);
  c.in.ids.pop_back();
  EXPECT_THROW(writeReduceReport(c.in, {}, dir.path() / "c"), InputError);
}

}  // namespace
}  // namespace snaprom
