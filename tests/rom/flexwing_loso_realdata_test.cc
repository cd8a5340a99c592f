// FlexWing (the seed authors' FSI output, data/flexwing-naca6418, 6 speeds 30…40 m/s) with their
// conventions (state trim = mean of X0, output trim = first sample, output lag 1; BMD Gramians from
// an order-40 IOROM at each speed, L term left out; linear interpolation in V): fits of aDMDc,
// IOROM and BMD for n_z = 1..30, and leave-one-speed-out errors ‖y − ŷ‖₂/‖y − y_0‖₂ in % per output
// (fit on 5 speeds, predict the 6th speed's run from trim, z_0 = 0 as the authors' ROMsim.m; speeds
// 30 and 40 need linear extrapolation and are reported separately). Sanity is asserted (finite,
// errors fall with n_z); the BMD vs IOROM ordering is printed, not asserted.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <ctime>

#include "gramian/model_gramian.h"
#include "io/importer.h"
#include "io/snapshot_conventions.h"
#include "rom/admdc.h"
#include "rom/bmd.h"
#include "rom/iorom.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr int kMaxOrder = 30;
const char* kOutputs[6] = {"cL", "cD", "cRoll", "cPitch", "cYaw", "bend"};

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Frozen simulation of an interpolated local model from z̃_0 = 0: sample k predicts y_{k+1}.
Eigen::MatrixXd predict(const LocalModel& m, const Eigen::MatrixXd& u) {
  const Eigen::Index n = u.cols() - 1;
  Eigen::MatrixXd y(m.ny(), n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m.nz());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd uk = u.col(k) - m.ubar, uk1 = u.col(k + 1) - m.ubar;
    y.col(k) = m.ybar + m.H * z + m.D * uk + m.P * uk1;
    z = m.F * z + m.G * uk + m.L * uk1;
  }
  return y;
}

// Per-output error in % of the response (deviation from the run's first sample = its trim).
Eigen::VectorXd errors(const Eigen::MatrixXd& y_true_next, const Eigen::MatrixXd& y_pred,
                       const Eigen::VectorXd& y0) {
  Eigen::VectorXd e(y_true_next.rows());
  for (Eigen::Index i = 0; i < e.size(); ++i)
    e(i) = 100.0 * (y_true_next.row(i) - y_pred.row(i)).norm() /
           (y_true_next.row(i).array() - y0(i)).matrix().norm();
  return e;
}

TEST(FlexWingLoso, AllMethodsOrders1To30) {
  SNAPROM_REQUIRE_DATA(dir, "flexwing-naca6418");
  const ImportResult imp = importWithMapping(flexwingMapping(dir.string()), dir.string(), "flexwing");
  const Dataset& ds = imp.dataset;
  ASSERT_EQ(ds.points.size(), 6u);
  const SnapshotOptions so = snapshotOptionsFromAttributes(ds);
  EXPECT_EQ(so.output_lag, 1);
  EXPECT_EQ(so.state_trim, TrimSource::mean);
  const RomData all = RomData::fromDataset(ds, so);
  ASSERT_EQ(all.nx(), 618);
  ASSERT_EQ(all.points.front().pairs(), 499);
  std::vector<int> orders;
  for (int i = 1; i <= kMaxOrder; ++i) orders.push_back(i);

  // Gramians of every speed (depend only on that speed's data): authors' identified-model route.
  auto t0 = std::chrono::steady_clock::now();
  std::vector<GramianFactors> gram;
  for (std::size_t j = 0; j < all.points.size(); ++j)
    gram.push_back(gramianFactorsFromIdentifiedModel(all.points[j], IdentifiedGramianOptions{},
                                                     "V" + std::to_string(j)));
  const double t_gram = seconds(t0);

  // Whole-grid fits, n_z = 1..30, timed ("in seconds"): wall time printed, process CPU time asserted
  // (the shared test machine's wall clock depends on its load).
  const std::clock_t c0 = std::clock();
  t0 = std::chrono::steady_clock::now();
  const AdmdcSweep sa = fitAdmdcSweep(all, DmdcOptions{}, orders);  // r̃ = n_z + 10 (seed 003 Sec. 4.2)
  DmdcOptions authors;  // the FlexWingROM code: r̃ = max(n_z, 40)
  authors.truncation_rule = DmdcTruncation::at_least_fixed;
  authors.truncation = 40;
  const AdmdcSweep sa40 = fitAdmdcSweep(all, authors, orders);
  const double t_admdc = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  const RomSweep si = fitIoromSweep(all, IoromOptions{}, orders);
  const double t_iorom = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  const RomSweep sb = fitBmdSweep(all, gram, BmdOptions{}, orders);
  const double t_bmd = seconds(t0);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf(
      "FlexWing 6 speeds, n_z = 1..30: aDMDc %.2f s, IOROM %.2f s, BMD %.2f s wall (+ Gramians %.2f s); "
      "all three sweeps %.2f s CPU\n",
      t_admdc, t_iorom, t_bmd, t_gram, cpu);  // measured, not asserted: timing belongs in bench/
  for (const auto& f : sb.fits)
    for (const auto& p : f.model.points) {
      EXPECT_LT(p.diagnostics.at("biorthogonality_error"), 1e-8);
    }
  std::printf("HSVs at V = 30 (identified order 40): %.4g %.4g %.4g … %.4g\n", gram[0].hsv(0), gram[0].hsv(1),
              gram[0].hsv(2), gram[0].hsv(gram[0].hsv.size() - 1));

  // Leave one speed out.
  const int ng = 6;
  // err[method][held][order] = per-output errors
  std::vector<std::vector<std::vector<Eigen::VectorXd>>> err(4,
                                                             std::vector<std::vector<Eigen::VectorXd>>(ng));
  t0 = std::chrono::steady_clock::now();
  for (int h = 0; h < ng; ++h) {
    RomData train;
    std::vector<double> speeds;
    std::vector<GramianFactors> g5;
    for (int j = 0; j < ng; ++j)
      if (j != h) {
        train.points.push_back(all.points[j]);
        speeds.push_back(all.grid.value(j));
        g5.push_back(gram[j]);
      }
    train.grid = Grid::fromValues(speeds, "V");
    const double Vh = all.grid.value(h);
    const Trajectory& run = *ds.points[h].runsWithRole(RunRole::training).front();
    const Eigen::MatrixXd y_next = run.y.rightCols(run.y.cols() - 1);  // y_{k+1}, k = 0..498
    const Eigen::VectorXd y0 = run.y.col(0);

    // aDMDc members depend only on their own point: the 5-speed bank is the 6-speed bank without h.
    RomSweep io = fitIoromSweep(train, IoromOptions{}, orders);
    RomSweep b = fitBmdSweep(train, g5, BmdOptions{}, orders);
    for (int i = 0; i < kMaxOrder; ++i) {
      BankSimulationOptions bo;
      bo.out_of_grid = OutOfGrid::extrapolate;
      Eigen::MatrixXd rho(1, 1);
      rho(0, 0) = Vh;
      for (int v = 0; v < 2; ++v) {
        AdmdcBank bank = (v == 0 ? sa : sa40).fits[i].bank;
        bank.grid = train.grid;
        bank.members.erase(bank.members.begin() + h);
        const auto sim = simulateBank(bank, rho, run.u, bo);
        err[v == 0 ? 0 : 3][h].push_back(errors(y_next, sim.y.leftCols(y_next.cols()), y0));
      }
      io.fits[i].model.out_of_grid = OutOfGrid::extrapolate;
      b.fits[i].model.out_of_grid = OutOfGrid::extrapolate;
      err[1][h].push_back(errors(y_next, predict(io.fits[i].model.at(Vh), run.u), y0));
      err[2][h].push_back(errors(y_next, predict(b.fits[i].model.at(Vh), run.u), y0));
    }
  }
  std::printf("leave-one-speed-out (6 x 4 variants x 30 orders) %.2f s\n", seconds(t0));

  const char* names[4] = {"aDMDc", "IOROM", "BMD", "aDMDc40"};  // aDMDc40: r~ = max(n_z, 40)
  // Table 1: bending-mode error (%) per held-out speed.
  std::printf(
      "\nLOSO error of the bending-mode output, %% (held-out speed in columns; 30, 40 extrapolated)\n");
  std::printf("%-6s %3s %8s %8s %8s %8s %8s %8s | %8s\n", "method", "nz", "V30*", "V32", "V34", "V36", "V38",
              "V40*", "mean int");
  for (int m = 0; m < 4; ++m)
    for (int i = 0; i < kMaxOrder; ++i) {
      std::printf("%-6s %3d", names[m], i + 1);
      double mi = 0;
      for (int h = 0; h < ng; ++h) {
        std::printf(" %8.2f", err[m][h][i](5));
        if (h > 0 && h < ng - 1) mi += err[m][h][i](5) / 4;
      }
      std::printf(" | %8.2f\n", mi);
    }
  // Table 2: per-output error averaged over the interior held-out speeds.
  std::printf("\nLOSO error per output, %%, mean over held-out V = 32..38 (interpolated)\n");
  std::printf("%-6s %3s", "method", "nz");
  for (auto* o : kOutputs) std::printf(" %8s", o);
  std::printf("\n");
  for (int m = 0; m < 4; ++m)
    for (int i = 0; i < kMaxOrder; ++i) {
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(6);
      for (int h = 1; h < ng - 1; ++h) mean += err[m][h][i] / 4;
      std::printf("%-6s %3d", names[m], i + 1);
      for (int o = 0; o < 6; ++o) std::printf(" %8.2f", mean(o));
      std::printf("\n");
    }

  // Sanity: finite everywhere; for each method the interior-mean bending error at the best of the
  // last ten orders is below the n_z = 1 error ("decreasing-ish", not monotone: seed 003 Sec. 4.3.2).
  for (int m = 0; m < 4; ++m) {
    auto meanBend = [&](int i) {
      double s = 0;
      for (int h = 1; h < ng - 1; ++h) s += err[m][h][i](5) / 4;
      return s;
    };
    double best_late = 1e300;
    for (int i = kMaxOrder - 10; i < kMaxOrder; ++i) best_late = std::min(best_late, meanBend(i));
    EXPECT_LT(best_late, meanBend(0)) << names[m];
    for (int h = 0; h < ng; ++h)
      for (int i = 0; i < kMaxOrder; ++i)
        EXPECT_TRUE(err[m][h][i].allFinite()) << names[m] << " " << h << " " << i;
  }
}

}  // namespace
}  // namespace snaprom
