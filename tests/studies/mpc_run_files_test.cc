// studies/mpc_run_files.h: the files of one `snaprom mpc` run hold the loops they were given. The
// reference is the synthetic case itself (time series read back from the CSV and the HDF5 file),
// and J_CL(model) / J_CL(exact) computed here.
#include "studies/mpc_run_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "io/detail/h5.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

ClosedLoopResult loop(const MpcCase& c, double offset, double J) {
  const Eigen::Index n = c.t.size();
  ClosedLoopResult r;
  r.y = Eigen::MatrixXd::Random(3, n).array() + offset;
  r.u = Eigen::MatrixXd::Random(5, n);
  r.reference = c.scenario.reference;
  r.predicted = Eigen::MatrixXd::Random(1, n);
  r.step_ms = Eigen::RowVectorXd::LinSpaced(n, 0.0, 1.0);
  r.J_CL = J;
  r.tracking_rms = Eigen::VectorXd::Constant(1, 0.25);
  r.prediction_rms = Eigen::VectorXd::Constant(1, 0.5);
  r.median_step_ms = 0.5;
  return r;
}

TEST(MpcRunFiles, FilesHoldTheLoopsAndTheSummaryTheirRatio) {
  test::TempDir tmp;
  MpcCase c;
  c.options.case_name = "bending";
  c.lift = false;
  c.s_F = 0.02;
  c.amp = 3.0;
  const Eigen::Index n = 11;
  c.t = Eigen::RowVectorXd::LinSpaced(n, 0.0, 1.0);
  c.scenario.rho = Eigen::RowVectorXd::LinSpaced(n, 27.0, 50.0);
  c.scenario.inputs = Eigen::MatrixXd::Random(5, n);
  c.scenario.reference = Eigen::MatrixXd::Random(1, n);
  const ClosedLoopResult model = loop(c, 0.0, 2.0), exact = loop(c, 10.0, 0.5);
  MpcRunRecord rec;
  rec.model_file = (tmp / "m.h5").string();
  rec.method = "bmd";
  rec.order = 8;
  const std::string base = (tmp / "bending").string();
  writeMpcRunFiles(base, c, model, &exact, rec);
  for (const char* suffix : {".csv", ".h5", ".svg", "_input.svg", "_summary.json"})
    EXPECT_TRUE(std::filesystem::exists(base + suffix)) << suffix;

  std::istringstream csv(test::readText(base + ".csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "t,V,alpha_disturbance,Fs_norm,y,reference,y_predicted,step_ms,Fs_norm_exact,y_exact,step_ms_exact");
  for (Eigen::Index k = 0; k < n; ++k) {
    ASSERT_TRUE(std::getline(csv, line)) << "row " << k;
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 11u);
    constexpr double kPrinted = 1e-9;  // setprecision(10)
    EXPECT_NEAR(v[1], c.scenario.rho(k), kPrinted * 50);
    EXPECT_NEAR(v[3], model.u(c.fs, k) / c.s_F, kPrinted * 100);
    EXPECT_NEAR(v[4], model.y(c.tracked, k), kPrinted * 10);
    EXPECT_NEAR(v[9], exact.y(c.tracked, k), kPrinted * 20);
  }
  h5::File f = h5::File::open(base + ".h5");
  const Eigen::MatrixXd y = f.root().readMatrix("exact/y", h5::Layout::time_major);
  EXPECT_EQ((y - exact.y).norm(), 0.0);

  const nlohmann::json j = nlohmann::json::parse(test::readText(base + "_summary.json"));
  EXPECT_EQ(j["case"], "bending");
  EXPECT_EQ(j["order"], 8);
  EXPECT_DOUBLE_EQ(j["factor_vs_exact"].get<double>(), 2.0 / 0.5);
  EXPECT_EQ(j, mpcRunSummary(c, model, &exact, rec));
  EXPECT_FALSE(mpcRunSummary(c, model, nullptr, rec).contains("J_CL_exact"));
}

}  // namespace
}  // namespace snaprom
