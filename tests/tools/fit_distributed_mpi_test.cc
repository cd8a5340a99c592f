// Issue 15: `mpirun -np N snaprom fit` (distributed by state rows, rom/distributed_fit.h) predicts the
// same outputs as the single-process in-memory fit, to ≤ 1e-10 relative along a parameter sweep, for
// N = 1, 2, 3, 4 (uneven splits included; for N ≥ 2 no rank holds all rows of any run), IOROM and
// BMD (runs Gramians), on two data sets: the typical section (A2D, n_x = 76, 5 speeds, impulse +
// adjoint runs; the built-in plant) and an order-8 algebraic LTI system lifted into n_x = 31 with
// exact impulse and adjoint runs. Bad input under MPI ends every rank with exit 2 and one error line:
// more ranks than states, and a NaN in the state rows only the last rank reads. The reference is the
// serial fit; the tolerance is the (both fits are backward stable: TSQR vs one QR).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <fstream>

#include "io/dataset_file.h"
#include "linalg/gaussian_sketch.h"
#include "tools/ooc_plant_fixture.h"

namespace snaprom {
namespace {

constexpr double kTol = 1e-10;  // issue 15

// `mpirun -np N snaprom ARGS` (oversubscribed; as root when root), killed after 120 s (a hang fails).
test::CliResult runMpi(int ranks, const std::string& args, const std::filesystem::path& dir) {
  test::CliResult r;
  const auto out = dir / "mpi_out", err = dir / "mpi_err";
  std::string cmd = "timeout 120 '" + std::string(SNAPROM_MPIEXEC) + "' --oversubscribe" +
                    (geteuid() == 0 ? " --allow-run-as-root" : "") + " -np " + std::to_string(ranks) + " '" +
                    test::cliPath() + "' " + args + " </dev/null >'" + out.string() + "' 2>'" + err.string() +
                    "'";
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::readText(out);
  r.err = test::readText(err);
  return r;
}

// Lines "snaprom: error: …" (rank 0 alone reports an agreed error; mpirun adds its own notice).
int errorLines(const std::string& err) {
  int n = 0;
  for (std::size_t p = err.find("snaprom: error:"); p != std::string::npos;
       p = err.find("snaprom: error:", p + 1))
    ++n;
  return n;
}

// Order-8 LTI system x_{k+1} = A x_k + B u_k + R u_{k+1}, y = C x + D u_k + P u_{k+1} lifted by an
// orthonormal T (n_x × 8) at 3 speeds, with training runs, impulse and adjoint runs and a ramp sweep.
std::string liftedDataset(const std::filesystem::path& path, Eigen::Index nx, bool nan_in_last_row) {
  constexpr Eigen::Index kN = 8, kNu = 2, kNy = 2, kSamples = 400, kGramian = 120;
  std::uint64_t seed = test::testSeed(15);
  auto randn = [&](Eigen::Index r, Eigen::Index c) { return gaussianMatrix(r, c, seed++); };
  const Eigen::Index n = std::min(kN, nx);
  const Eigen::MatrixXd T =
      Eigen::HouseholderQR<Eigen::MatrixXd>(randn(nx, n)).householderQ() * Eigen::MatrixXd::Identity(nx, n);
  Dataset d;
  d.dt = 0.01;
  d.parameter_names = {"V"};
  std::vector<Eigen::MatrixXd> As, Bs, Cs;
  for (int j = 0; j < 3; ++j) {
    const Eigen::MatrixXd A =
        0.5 * Eigen::MatrixXd::Identity(n, n) + 0.04 * randn(n, n).cwiseMax(-1.0).cwiseMin(1.0);
    const Eigen::MatrixXd B = randn(n, kNu), R = 0.3 * randn(n, kNu), C = randn(kNy, n), D = randn(kNy, kNu),
                          P = 0.3 * randn(kNy, kNu);
    GridPoint p;
    p.id = "P" + std::to_string(j);
    p.rho = Eigen::VectorXd::Constant(1, 20.0 + 10.0 * j);
    p.trim = Trim{Eigen::VectorXd::Zero(nx), Eigen::VectorXd::Zero(kNu), Eigen::VectorXd::Zero(kNy)};
    const Eigen::MatrixXd u = randn(kNu, kSamples + 1);
    Trajectory t;
    t.name = "train";
    t.x.resize(nx, kSamples);
    t.u = u.leftCols(kSamples);
    t.y.resize(kNy, kSamples);
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(n);
    for (Eigen::Index k = 0; k < kSamples; ++k) {
      t.x.col(k) = T * xi;
      t.y.col(k) = C * xi + D * u.col(k) + P * u.col(k + 1);
      xi = A * xi + B * u.col(k) + R * u.col(k + 1);
    }
    p.runs.push_back(std::move(t));
    for (int i = 0; i < kNu; ++i) {  // x_0 = T R e_i, x_1 = T (A R + B) e_i, … (docs/design.md §4.1)
      Trajectory imp;
      imp.name = "impulse_" + std::to_string(i);
      imp.role = RunRole::impulse;
      imp.channel = i;
      imp.amplitude = 1.0;
      imp.x.resize(nx, kGramian);
      imp.u = Eigen::MatrixXd::Zero(kNu, kGramian);
      imp.u(i, 0) = 1.0;
      imp.y = Eigen::MatrixXd::Zero(kNy, kGramian);
      Eigen::VectorXd z = R.col(i);
      for (Eigen::Index k = 0; k < kGramian; ++k) {
        imp.x.col(k) = T * z;
        z = A * z + (k == 0 ? Eigen::VectorXd(B.col(i)) : Eigen::VectorXd::Zero(n));
      }
      p.runs.push_back(std::move(imp));
    }
    for (int i = 0; i < kNy; ++i) {  // p_0 = T Cᵀ e_i, p_{k+1} = T Aᵀ Tᵀ p_k (docs/design.md §4.2)
      Trajectory adj;
      adj.name = "adjoint_" + std::to_string(i);
      adj.role = RunRole::adjoint;
      adj.channel = i;
      adj.amplitude = 1.0;
      adj.x.resize(nx, kGramian);
      adj.u = Eigen::MatrixXd::Zero(kNu, kGramian);
      adj.y = Eigen::MatrixXd::Zero(kNy, kGramian);
      Eigen::VectorXd z = C.row(i).transpose();
      for (Eigen::Index k = 0; k < kGramian; ++k) {
        adj.x.col(k) = T * z;
        z = A.transpose() * z;
      }
      p.runs.push_back(std::move(adj));
    }
    d.points.push_back(std::move(p));
  }
  if (nan_in_last_row) d.points[1].runs[0].x(nx - 1, 7) = std::numeric_limits<double>::quiet_NaN();
  Trajectory sweep;
  sweep.name = "ramp_sine";
  sweep.role = RunRole::validation;
  const Eigen::Index ns = 300;
  sweep.rho.resize(1, ns);
  for (Eigen::Index k = 0; k < ns; ++k) sweep.rho(0, k) = 20.0 + 20.0 * static_cast<double>(k) / (ns - 1);
  sweep.u = randn(kNu, ns);
  sweep.y = Eigen::MatrixXd::Zero(kNy, ns);
  d.sweeps.push_back(std::move(sweep));
  WriteOptions wo;
  wo.check_data = !nan_in_last_row;
  writeDataset(d, path.string(), wo);
  return path.string();
}

class FitDistributed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::cliPath().empty()) return;
    tmp = std::make_unique<test::TempDir>();
    nlohmann::json j =
        nlohmann::json::parse(test::readText(test::sourceDir() / "datasets/standard/typical_section.json"));
    j["speeds"] = {20.0, 30.0, 40.0, 50.0, 60.0};
    j["adjoint_runs"] = true;
    j["s1_speeds"] = nlohmann::json::array();
    j["sweep_signals"] = {"sine"};
    j["initial_state_directions"] = 32;
    const auto cfg = *tmp / "ts.json";
    std::ofstream(cfg) << j.dump();
    section = (*tmp / "ts.h5").string();
    auto r = test::runCli("-q plant generate --config '" + cfg.string() + "' -o '" + section + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    lifted = liftedDataset(*tmp / "lifted.h5", 31, false);
  }
  static void TearDownTestSuite() { tmp.reset(); }
  void SetUp() override {
    if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  }

  // Serial fit, then the distributed one on every rank count; worst relative prediction difference.
  static void compare(const std::string& data, const std::string& method, const std::vector<int>& orders,
                      const std::vector<int>& ranks, const std::string& label) {
    std::string list;
    for (int nz : orders) list += (list.empty() ? "" : ",") + std::to_string(nz);
    const std::string g = method == "bmd" ? " --gramian runs" : "";
    const std::string ref = (*tmp / (label + "_ref")).string();
    auto r = test::runCli("-q fit --method " + method + g + " --orders " + list + " '" + data + "' -o '" +
                          ref + ".h5'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int n : ranks) {
      const std::string out = (*tmp / (label + "_np" + std::to_string(n))).string();
      const auto m = runMpi(n,
                            "--json -q fit --method " + method + g + " --orders " + list + " '" + data +
                                "' -o '" + out + ".h5'",
                            tmp->path());
      ASSERT_EQ(m.exit_code, 0) << label << " -np " << n << "\n" << m.err;
      const auto js = nlohmann::json::parse(m.out);  // rank 0 alone prints
      EXPECT_EQ(js["memory"]["path"], "distributed");
      EXPECT_EQ(js["memory"]["ranks"], n);
      for (int nz : orders) {
        // M.h5 → M_nzNN.h5 with as many digits as the largest order (tools/cmd_fit.cc).
        const int width = static_cast<int>(std::to_string(orders.back()).size());
        auto file = [&](const std::string& stem) {
          char buf[16];
          std::snprintf(buf, sizeof buf, "_nz%0*d.h5", width, nz);
          return stem + buf;
        };
        const double d = test::predictionDifference(data, "ramp_sine", file(out), file(ref));
        std::printf("%-24s -np %d  n_z = %2d  relative prediction difference %.3e\n", label.c_str(), n, nz,
                    d);
        EXPECT_LE(d, kTol) << label << " -np " << n << " n_z = " << nz;
      }
    }
  }
  static inline std::unique_ptr<test::TempDir> tmp;
  static inline std::string section, lifted;
};

TEST_F(FitDistributed, IoromTypicalSection) {
  compare(section, "iorom", {10, 20}, {1, 2, 3, 4}, "iorom_ts");
}
TEST_F(FitDistributed, BmdTypicalSection) {
  compare(section, "bmd", {6, 14}, {1, 2, 3, 4}, "bmd_ts");
}
TEST_F(FitDistributed, IoromLifted) {
  compare(lifted, "iorom", {5, 8}, {2, 3}, "iorom_lifted");
}
TEST_F(FitDistributed, BmdLifted) {
  compare(lifted, "bmd", {4, 8}, {2, 3}, "bmd_lifted");
}

// Not distributed: aDMDc under mpirun is fitted by rank 0 alone (one writer, one report) and equals
// the serial fit; --out-of-core is refused on every rank alike.
TEST_F(FitDistributed, AdmdcRunsOnRankZeroAndOutOfCoreIsRefused) {
  const std::string ref = (*tmp / "admdc_ref.h5").string(), out = (*tmp / "admdc_np2.h5").string();
  auto r = test::runCli("--json -q fit --method admdc --order 6 '" + lifted + "' -o '" + ref + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m =
      runMpi(2, "--json -q fit --method admdc --order 6 '" + lifted + "' -o '" + out + "'", tmp->path());
  ASSERT_EQ(m.exit_code, 0) << m.err;
  // One JSON document (rank 0's) with the serial fit's figures: the same arithmetic on one process.
  const auto js = nlohmann::json::parse(m.out), jr = nlohmann::json::parse(r.out);
  EXPECT_EQ(js["memory"]["path"], "in_memory");
  EXPECT_EQ(js["models"][0]["max_regression_residual"], jr["models"][0]["max_regression_residual"]);
  EXPECT_EQ(js["models"][0]["max_spectral_radius"], jr["models"][0]["max_spectral_radius"]);
  EXPECT_TRUE(std::filesystem::exists(out));
  const auto o =
      runMpi(2, "fit --method iorom --order 4 --out-of-core '" + lifted + "' -o '" + out + "'", tmp->path());
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find("under mpirun the fit is distributed"), std::string::npos) << o.err;
  EXPECT_EQ(errorLines(o.err), 1) << o.err;
}

TEST_F(FitDistributed, MoreRanksThanStatesFailsOnEveryRank) {
  const std::string tiny = liftedDataset(*tmp / "tiny.h5", 3, false);
  const auto r = runMpi(
      4, "fit --method iorom --order 2 '" + tiny + "' -o '" + (*tmp / "t.h5").string() + "'", tmp->path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("4 ranks for n_x = 3 states"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("MPI_ABORT"), std::string::npos) << r.err;  // agreed, not aborted
  EXPECT_EQ(errorLines(r.err), 1) << r.err;
}

TEST_F(FitDistributed, OneRanksReadFailureEndsEveryRank) {
  // The NaN lies in the last state row: only the last rank reads it.
  const std::string bad = liftedDataset(*tmp / "nan.h5", 31, true);
  for (const char* method : {"iorom", "bmd"}) {
    const auto r = runMpi(3,
                          std::string("fit --method ") + method + " --order 4 '" + bad + "' -o '" +
                              (*tmp / "n.h5").string() + "'",
                          tmp->path());
    EXPECT_EQ(r.exit_code, 2) << method << "\n" << r.err;
    EXPECT_NE(r.err.find("rank 2 of 3"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("NaN at sample 7, column 30"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("MPI_ABORT"), std::string::npos) << r.err;
    EXPECT_EQ(errorLines(r.err), 1) << r.err;
  }
}

}  // namespace
}  // namespace snaprom
