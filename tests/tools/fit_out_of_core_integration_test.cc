// `snaprom fit --memory-limit` (issues 8 and 13; issue 8 check "a fit on a dataset larger than the memory
// limit completes under that limit, peak RSS reported"): a dataset whose states take 3× the limit is fitted
// out of core (IOROM and BMD), the process's getrusage peak RSS reported in --json stays below the limit, and
// the models reproduce the exact system's Markov parameters (the data are an order-8 algebraic LTI system
// lifted into n_x = 6000, so n_z = 8 is exact).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

#include "core/error.h"
#include "io/dataset_file.h"
#include "linalg/gaussian_sketch.h"
#include "lpv/model_file.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr Eigen::Index kNx = 6000, kN = 8, kNu = 2, kNy = 2, kSamples = 1101;
constexpr int kPoints = 4;
constexpr std::size_t kLimit = std::size_t(64) << 20;  // 64 MiB; states: 4 · 6000 · 1101 · 8 B = 211 MB

struct System {
  Eigen::MatrixXd A, B, R, C, D, P;
};

class FitOutOfCore : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::cliPath().empty()) return;
    tmp = std::make_unique<test::TempDir>();
    std::uint64_t seed = test::testSeed(88);
    auto randn = [&](Eigen::Index r, Eigen::Index c) { return gaussianMatrix(r, c, seed++); };
    const Eigen::MatrixXd T = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(kNx, kN)).householderQ() *
                              Eigen::MatrixXd::Identity(kNx, kN);
    Dataset d;
    d.dt = 0.01;
    d.parameter_names = {"V"};
    for (int j = 0; j < kPoints; ++j) {
      System s;
      // Diagonally dominant stable A (spectral radius < 0.9 by Gershgorin: 0.5 + 8 · 0.04).
      s.A = 0.5 * Eigen::MatrixXd::Identity(kN, kN) + 0.04 * randn(kN, kN).cwiseMax(-1.0).cwiseMin(1.0);
      s.B = randn(kN, kNu);
      s.R = 0.3 * randn(kN, kNu);
      s.C = randn(kNy, kN);
      s.D = randn(kNy, kNu);
      s.P = 0.3 * randn(kNy, kNu);
      GridPoint p;
      p.id = "P" + std::to_string(j);
      p.rho = Eigen::VectorXd::Constant(1, 20.0 + 10.0 * j);
      p.trim = Trim{Eigen::VectorXd::Zero(kNx), Eigen::VectorXd::Zero(kNu), Eigen::VectorXd::Zero(kNy)};
      const Eigen::MatrixXd u = randn(kNu, kSamples + 1);
      Trajectory t;
      t.name = "train";
      t.x.resize(kNx, kSamples);
      t.u = u.leftCols(kSamples);
      t.y.resize(kNy, kSamples);
      Eigen::VectorXd xi = Eigen::VectorXd::Zero(kN);
      for (Eigen::Index k = 0; k < kSamples; ++k) {
        t.x.col(k) = T * xi;
        t.y.col(k) = s.C * xi + s.D * u.col(k) + s.P * u.col(k + 1);
        xi = s.A * xi + s.B * u.col(k) + s.R * u.col(k + 1);
      }
      p.runs.push_back(std::move(t));
      // Impulse runs x_0 = T R e_i, x_1 = T (A R + B) e_i, … and adjoint runs p_0 = T Cᵀ e_i,
      // p_{k+1} = T Aᵀ Tᵀ p_k (docs/design.md §4.1–4.2), 120 samples (ρ(A) < 0.82: decayed to < 1e-10).
      constexpr Eigen::Index kGramianSamples = 120;
      for (int i = 0; i < kNu; ++i) {
        Trajectory imp;
        imp.name = "impulse_" + std::to_string(i);
        imp.role = RunRole::impulse;
        imp.channel = i;
        imp.amplitude = 1.0;
        imp.x.resize(kNx, kGramianSamples);
        imp.u = Eigen::MatrixXd::Zero(kNu, kGramianSamples);
        imp.u(i, 0) = 1.0;
        imp.y = Eigen::MatrixXd::Zero(kNy, kGramianSamples);
        Eigen::VectorXd z = s.R.col(i);
        for (Eigen::Index k = 0; k < kGramianSamples; ++k) {
          imp.x.col(k) = T * z;
          z = s.A * z + (k == 0 ? Eigen::VectorXd(s.B.col(i)) : Eigen::VectorXd::Zero(kN));
        }
        p.runs.push_back(std::move(imp));
      }
      for (int i = 0; i < kNy; ++i) {
        Trajectory adj;
        adj.name = "adjoint_" + std::to_string(i);
        adj.role = RunRole::adjoint;
        adj.channel = i;
        adj.amplitude = 1.0;
        adj.x.resize(kNx, kGramianSamples);
        adj.u = Eigen::MatrixXd::Zero(kNu, kGramianSamples);
        adj.y = Eigen::MatrixXd::Zero(kNy, kGramianSamples);
        Eigen::VectorXd z = s.C.row(i).transpose();
        for (Eigen::Index k = 0; k < kGramianSamples; ++k) {
          adj.x.col(k) = T * z;
          z = s.A.transpose() * z;
        }
        p.runs.push_back(std::move(adj));
      }
      d.points.push_back(std::move(p));
      systems.push_back(s);
    }
    data = (*tmp / "big.h5").string();
    writeDataset(d, data);
  }
  static void TearDownTestSuite() { tmp.reset(); }
  void SetUp() override {
    if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  }
  // Markov parameters H F^k [G L] and [D P] of every point against the exact system.
  void expectExact(const std::string& model_file) {
    const LpvModel m = readModelFile(model_file);
    ASSERT_EQ(m.points.size(), systems.size());
    for (std::size_t j = 0; j < systems.size(); ++j) {
      const LocalModel& p = m.points[j];
      const System& s = systems[j];
      Eigen::MatrixXd GL(p.nz(), 2 * kNu), BR(kN, 2 * kNu), DP(kNy, 2 * kNu), DPm(kNy, 2 * kNu);
      GL << p.G, p.L;
      BR << s.B, s.R;
      DP << s.D, s.P;
      DPm << p.D, p.P;
      // Exact data, regressions with condition ≲ 1e3: round-off ≲ 1e-11.
      EXPECT_TRUE(test::matricesNear(DPm, DP, 1e-8, "[D P]"));
      Eigen::MatrixXd Fk = Eigen::MatrixXd::Identity(p.nz(), p.nz()), Ak = Eigen::MatrixXd::Identity(kN, kN);
      for (int k = 0; k < 6; ++k) {
        EXPECT_TRUE(
            test::matricesNear(p.H * Fk * GL, s.C * Ak * BR, 1e-8, "Markov parameter " + std::to_string(k)));
        Fk = Fk * p.F;
        Ak = Ak * s.A;
      }
    }
  }
  // Runs the fit with --json and checks the memory report.
  void fitUnderLimit(const std::string& method, const std::string& extra) {
    const std::string out = (*tmp / (method + ".h5")).string();
    const auto r = test::runCli("--json fit --method " + method + " --order 8 --memory-limit 64M " + extra +
                                " '" + data + "' -o '" + out + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& mem = j.at("memory");
    const std::size_t peak = mem.at("peak_rss_bytes"), states = mem.at("dataset_state_bytes");
    std::printf(
        "%s: dataset states %.1f MB, limit %.1f MB, peak RSS %.1f MB (baseline %.1f MB), chunk %d columns\n",
        method.c_str(), states / 1e6, kLimit / 1e6, peak / 1e6,
        mem.at("baseline_rss_bytes").get<double>() / 1e6, mem.at("chunk_columns").get<int>());
    EXPECT_EQ(mem.at("path"), "out_of_core");
    if (method == "bmd")
      std::printf("    Gramians: %s\n", mem.at("gramian_source").get<std::string>().c_str());
    EXPECT_GE(states, 3 * kLimit);
    EXPECT_LT(peak, kLimit);
    EXPECT_GT(peak, 0u);
    expectExact(out);
  }
  static std::unique_ptr<test::TempDir> tmp;  // the 211 MB dataset is written once for the suite
  static std::string data;
  static std::vector<System> systems;
};
std::unique_ptr<test::TempDir> FitOutOfCore::tmp;
std::string FitOutOfCore::data;
std::vector<System> FitOutOfCore::systems;

TEST_F(FitOutOfCore, IoromUnderMemoryLimit) {
  fitUnderLimit("iorom", "");
}

TEST_F(FitOutOfCore, BmdUnderMemoryLimit) {
  fitUnderLimit("bmd", "--gramian identified --gramian-order 8");
}

// Issue 13: the run Gramians (the default source here, as in memory) under the same limit.
TEST_F(FitOutOfCore, BmdRunGramiansUnderMemoryLimit) {
  fitUnderLimit("bmd", "");
}

TEST_F(FitOutOfCore, RefusesWhatItCannotStream) {
  const std::string out = (*tmp / "m.h5").string();
  auto r = test::runCli("fit --method dmdc --order 4 --memory-limit 64M '" + data + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("out-of-core"), std::string::npos) << r.err;
  r = test::runCli("fit --method iorom --order 4 --memory-limit 12parsecs '" + data + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("memory-limit"), std::string::npos) << r.err;
  r = test::runCli("fit --method iorom --order 4 --memory-limit 1M '" + data + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("raise --memory-limit"), std::string::npos) << r.err;
  r = test::runCli("fit --method bmd --order 4 --out-of-core --gramian model '" + data + "' -o '" + out +
                   "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no stored operators"), std::string::npos) << r.err;
  r = test::runCli("fit --method iorom --order 4 --memory-limit 64M --svd-route exact '" + data + "' -o '" +
                   out + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exact POD route"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace snaprom
