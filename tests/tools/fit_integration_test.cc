// `snaprom fit`: writes valid model files (one per order with --orders), with the dataset's dt and
// the options that produced them; an exact-order IOROM fit reproduces a frozen local model's
// Markov parameters; bad input exits with code 2 and a one-line cause.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "core/error.h"
#include "lpv/model_file.h"
#include "lpv_cli_fixture.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
    data = (tmp / "d.h5").string();
    test::writeCliDataset(data);
  }
  test::TempDir tmp;
  std::string data;
};

TEST_F(FitCli, IoromExactOrderReproducesMarkovParameters) {
  const std::string m = (tmp / "m.h5").string();
  const auto r = test::runCli("fit --method iorom --order 5 --no-algebraic '" + data + "' -o '" + m + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("n_z"), std::string::npos) << r.out;
  const LpvModel model = readModelFile(m);
  EXPECT_EQ(model.method, "iorom");
  EXPECT_EQ(model.dt, 0.01);
  EXPECT_EQ(model.nz(), 5);
  EXPECT_FALSE(model.algebraic());
  EXPECT_TRUE(model.hasBasis());
  EXPECT_NE(model.options_json.find("\"method\":\"iorom\""), std::string::npos) << model.options_json;
  // Markov parameters H F^k G and D are basis-invariant: compare with the true system at ρ = 35.
  const auto s = test::cliSystem();
  const LocalModel& p = model.points[1];
  const Eigen::MatrixXd A = s.A0 + 35 * s.A1, B = s.B0 + 35 * s.B1, C = s.C0 + 35 * s.C1,
                        D = s.D0 + 35 * s.D1;
  EXPECT_TRUE(test::matricesNear(p.D, D, 1e-9, "D"));  // regression on 199 exact samples: round-off
  Eigen::MatrixXd Fk = Eigen::MatrixXd::Identity(5, 5), Ak = Eigen::MatrixXd::Identity(5, 5);
  for (int k = 0; k < 6; ++k) {
    EXPECT_TRUE(
        test::matricesNear(p.H * Fk * p.G, C * Ak * B, 1e-9, "Markov parameter " + std::to_string(k)));
    Fk = Fk * p.F;
    Ak = Ak * A;
  }
  EXPECT_GT(p.diagnostics.count("spectral_radius"), 0u);
}

TEST_F(FitCli, OrderSweepWritesOneFilePerOrder) {
  const std::string m = (tmp / "sweep.h5").string();
  const auto r = test::runCli("--json fit --method iorom --orders 2:4 '" + data + "' -o '" + m + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int k = 2; k <= 4; ++k) {
    const auto f = tmp / ("sweep_nz" + std::to_string(k) + ".h5");
    ASSERT_TRUE(std::filesystem::exists(f)) << f;
    EXPECT_EQ(readModelFile(f.string()).nz(), k);
  }
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["models"].size(), 3u);
  EXPECT_EQ(j["models"][1]["order"], 3);
}

TEST_F(FitCli, AdmdcWritesABank) {
  const std::string m = (tmp / "a.h5").string();
  const auto r = test::runCli("fit --method admdc --order 4 '" + data + "' -o '" + m + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ModelFileContent c = readModelFileContent(m);
  EXPECT_EQ(c.lpv.method, "admdc");
  ASSERT_EQ(c.bank.size(), 3u);
  EXPECT_EQ(c.bank[0].arrays.at("Uhat").rows(), 5);
  EXPECT_EQ(c.bank[0].arrays.at("Uhat").cols(), 4);
  EXPECT_THROW(readModelFile(m), FileError);  // not an LPV model
}

TEST_F(FitCli, AdmdcTruncationRuleFromTheCommandLine) {
  // Ω = [X0; U0; U1] has 5 + 2 + 2 rows here: the default r̃ = n_z + 10 keeps all of them, a fixed
  // r̃ = 2 cannot keep both input channels, which the fit must say (rom/dmdc.h input_share_kept).
  const std::string m = (tmp / "a.h5").string();
  auto r = test::runCli("fit --method admdc --order 2 '" + data + "' -o '" + m + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("keeps only"), std::string::npos) << r.err;
  r = test::runCli("fit --method admdc --order 2 --truncation-rule fixed --truncation 2 '" + data + "' -o '" +
                   m + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("Ω truncation r̃ = 2 keeps only"), std::string::npos) << r.err;
  r = test::runCli("fit --method admdc --order 2 --truncation-rule fixed '" + data + "' -o '" + m + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("truncation = 0"), std::string::npos) << r.err;
}

TEST_F(FitCli, BadInputExitsTwo) {
  auto r = test::runCli("fit --method iorom '" + data + "' -o '" + (tmp / "x.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("order"), std::string::npos) << r.err;
  r = test::runCli("fit --method iorom --order 3 '" + data + "' -o '" + data + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = test::runCli("fit --method iorom --orders 5:2 '" + data + "' -o '" + (tmp / "x.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("orders"), std::string::npos) << r.err;
  r = test::runCli("fit --method iorom --order 50 '" + data + "' -o '" + (tmp / "x.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "x.h5"));
  r = test::runCli("fit --method pod --order 3 '" + data + "' -o '" + (tmp / "x.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace snaprom
