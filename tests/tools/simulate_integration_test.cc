// `snaprom simulate`: an exact-order IOROM model predicts a validation run and a speed sweep
// (affine system, linear interpolation exact) to round-off; the prediction file holds ŷ and lifted
// states time-major; bad run paths and mismatched files exit with code 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/detail/h5.h"
#include "lpv_cli_fixture.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

class SimulateCli : public test::FittedCliModel {
 protected:
  void SetUp() override { fit("--method iorom --order 5 --no-algebraic"); }
};

// Exact model and exact interpolation: errors are round-off of the regression (~1e-10 relative).
constexpr double kExactPercent = 1e-6;

TEST_F(SimulateCli, ValidationRunAndSweepToRoundOff) {
  for (const std::string run : {"points/P001/runs/val_sine", "sweeps/ramp_sine"}) {
    const std::string out = (tmp / "p.h5").string();
    const auto r = test::runCli("--json simulate '" + model + "' --input '" + data + "' --run " + run +
                                " -o '" + out + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["error_percent"].size(), 2u) << r.out;
    for (const auto& e : j["error_percent"])
      EXPECT_LT(e.get<double>(), kExactPercent) << run << "\n" << r.out;
    EXPECT_EQ(j["outputs"][0], "lift");
    // Prediction file: y [T+1, n_y] and lifted x [T+1, n_x]; x matches the recorded states.
    const h5::File f = h5::File::open(out);
    EXPECT_EQ(f.root().stringAttribute("format"), "snaprom-prediction");
    const Eigen::MatrixXd x = f.root().dataset("x").read(h5::Layout::time_major);
    const auto shape = f.root().dataset("y").shape();
    EXPECT_EQ(shape[1], 2u);
    EXPECT_EQ(x.rows(), 5);
    EXPECT_EQ(static_cast<hsize_t>(x.cols()), shape[0]);
    // The lifted states V z + x̄ are the recorded states of the run (exact model, states in span V):
    // compared entry by entry with the dataset's own x, read back from the file.
    const Eigen::MatrixXd xr = h5::File::open(data).root().dataset(run + "/x").read(h5::Layout::time_major);
    ASSERT_EQ(xr.rows(), x.rows());
    ASSERT_EQ(xr.cols(), x.cols());
    // 1e-8 relative: the regression's round-off (~1e-10, see kExactPercent) amplified along the run.
    EXPECT_TRUE(test::matricesNear(x, xr, 1e-8, run + " lifted states vs recorded"));
    std::filesystem::remove(out);
  }
}

TEST_F(SimulateCli, TextSummaryAndErrors) {
  auto r = test::runCli("simulate '" + model + "' --input '" + data + "' --run sweeps/ramp_sine");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("error %"), std::string::npos) << r.out;
  r = test::runCli("simulate '" + model + "' --input '" + data + "' --run points/P001/runs/nope");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("points/P001/runs/nope"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("val_sine"), std::string::npos) << r.err;  // lists what exists
  r = test::runCli("simulate '" + data + "' --input '" + data + "' --run sweeps/ramp_sine");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("dataset file, not a model"), std::string::npos) << r.err;
  r = test::runCli("simulate '" + model + "' --input '" + data + "' --run sweeps/ramp_sine -o '" + data +
                   "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST_F(SimulateCli, AdmdcBankSimulates) {
  const std::string bank = (tmp / "a.h5").string();
  auto r = test::runCli("fit --method admdc --order 5 '" + data + "' -o '" + bank + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("--json simulate '" + bank + "' --input '" + data + "' --run points/P002/runs/val_sine");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "admdc");
  // At a grid point the bank is the single local aDMDc model of full order: exact up to round-off.
  for (const auto& e : j["error_percent"]) EXPECT_LT(e.get<double>(), kExactPercent) << r.out;
}

}  // namespace
}  // namespace snaprom
