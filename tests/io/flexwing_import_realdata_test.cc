// The seed authors' FlexWing files through the flexwing preset (docs/design.md §2.4; data README): 6 speeds,
// n_x = 618, n_u = 6, n_y = 6, raw 500 samples, and with the stored conventions exactly their 499
// snapshot pairs per speed: x(k) → x(k+1), Y0(:, k) = y(k+1) − y(0), U0 = u(k), U1 = u(k+1).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "io/dataset_file.h"
#include "io/importer.h"
#include "io/snapshot_conventions.h"
#include "io/streamed_operator.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(FlexwingImport, PresetGivesTheAuthorsPairs) {
  SNAPROM_REQUIRE_DATA(dir, "flexwing-naca6418");
  const auto t0 = std::chrono::steady_clock::now();
  const ImportResult r = importWithMapping(presetMapping("flexwing", dir.string()), dir.string(), "flexwing");
  const auto t1 = std::chrono::steady_clock::now();
  test::TempDir tmp;
  const std::string f = (tmp / "flexwing.h5").string();
  writeDataset(r.dataset, f);
  const auto t2 = std::chrono::steady_clock::now();
  const Dataset d = readDataset(f);
  const auto t3 = std::chrono::steady_clock::now();
  std::cout << "flexwing import " << std::chrono::duration<double>(t1 - t0).count() << " s, write "
            << std::chrono::duration<double>(t2 - t1).count() << " s, read "
            << std::chrono::duration<double>(t3 - t2).count() << " s, file " << std::filesystem::file_size(f)
            << " bytes\n";

  ASSERT_EQ(d.points.size(), 6u);
  EXPECT_EQ(d.nx(), 618);
  EXPECT_EQ(d.nu(), 6);
  EXPECT_EQ(d.ny(), 6);
  EXPECT_EQ(d.dt, 0.006);
  EXPECT_EQ(d.channels.outputs,
            (std::vector<std::string>{"cL", "cD", "cRoll", "cPitch", "cYaw", "bendingModeAmplitude"}));
  const SnapshotOptions o = snapshotOptionsFromAttributes(d);
  EXPECT_EQ(o.state_trim, TrimSource::mean);
  EXPECT_EQ(o.output_trim, TrimSource::first);
  EXPECT_EQ(o.input_trim, TrimSource::zero);
  EXPECT_EQ(o.output_lag, 1);
  for (std::size_t i = 0; i < 6; ++i) {
    const GridPoint& p = d.points[i];
    SCOPED_TRACE(p.id);
    EXPECT_EQ(p.rho(0), 30.0 + 2.0 * static_cast<double>(i));
    ASSERT_EQ(p.runs.size(), 1u);
    const Trajectory& t = p.runs[0];
    ASSERT_EQ(t.samples(), 500);
    // README: bendingModeAmplitude equals Snapshot(610, :) (1-based) → state row 609, output 5.
    EXPECT_TRUE(
        test::matricesNearAbs(t.y.row(5), t.x.row(609), 0.0, "bendingModeAmplitude vs Snapshot(610,:)"));
    // README training protocol: 12 impulses (±1 per channel), one every 30 samples; amplitudes 1
    // (morphing), π/6 rad/s (rates), 8° (α).
    int impulses = 0;
    for (Eigen::Index k = 0; k < 500; ++k)
      for (Eigen::Index c = 0; c < 6; ++c) {
        if (t.u(c, k) == 0.0) continue;
        ++impulses;
        EXPECT_EQ((k + 1) % 30, 0) << "impulse at sample " << k;
        const double amp = c < 2 ? 1.0 : (c < 5 ? M_PI / 6 : 8.0 * M_PI / 180.0);
        EXPECT_NEAR(std::abs(t.u(c, k)), amp, 1e-4) << "channel " << c;  // CSV printed with 7 digits
      }
    EXPECT_EQ(impulses, 12);

    const SnapshotSet s =
        SnapshotSet::build(p.runs, p.trim ? &*p.trim : nullptr, snapshotOptionsFromAttributes(d, p), p.id);
    ASSERT_EQ(s.pairs(), 499);
    const Eigen::VectorXd xbar = t.x.leftCols(499).rowwise().mean();
    EXPECT_TRUE(test::matricesNear(s.trim.x, xbar, 1e-14, "state trim = mean of X0"));
    EXPECT_TRUE(test::matricesNearAbs(s.X0.col(0), t.x.col(0) - xbar, 1e-15, "X0(:,0) = x(0) - xbar"));
    EXPECT_TRUE(
        test::matricesNearAbs(s.X1.col(498), t.x.col(499) - xbar, 1e-15, "X1(:,498) = x(499) - xbar"));
    EXPECT_TRUE(test::matricesNearAbs(s.Y0.col(0), t.y.col(1) - t.y.col(0), 0.0, "Y0(:,0) = y(1) - y(0)"));
    EXPECT_TRUE(
        test::matricesNearAbs(s.Y0.col(498), t.y.col(499) - t.y.col(0), 0.0, "Y0(:,498) = y(499) - y(0)"));
    EXPECT_TRUE(test::matricesNearAbs(s.U0, t.u.leftCols(499), 0.0, "U0 = u(k)"));
    EXPECT_TRUE(test::matricesNearAbs(s.U1, t.u.rightCols(499), 0.0, "U1 = u(k+1)"));
  }

  // Streamed X0 of all six speeds (authors' mean trims) equals the in-memory column stack.
  {
    const DatasetReader reader(f);
    StreamedOperatorOptions so;
    so.chunk_columns = 128;
    const auto blocks = StreamedSnapshotOperator::blocksFor(reader, {}, o, {RunRole::training}, so);
    const StreamedSnapshotOperator op(reader, blocks, so);
    ASSERT_EQ(op.rows(), 618);
    ASSERT_EQ(op.cols(), 6 * 499);
    Eigen::MatrixXd X0(618, 6 * 499);
    for (int i = 0; i < 6; ++i)
      X0.middleCols(499 * i, 499) = SnapshotSet::build(d.points[i].runs, nullptr, o, d.points[i].id).X0;
    Eigen::MatrixXd Om = Eigen::MatrixXd::Random(op.cols(), 20), Y(op.rows(), 20),
                    Z = Eigen::MatrixXd::Random(618, 20), W(op.cols(), 20);
    const auto s0 = std::chrono::steady_clock::now();
    op.apply(Om, Y);
    op.applyTranspose(Z, W);
    const auto s1 = std::chrono::steady_clock::now();
    std::cout << "flexwing streamed apply+applyTranspose (618 x 2994, k = 20): "
              << std::chrono::duration<double>(s1 - s0).count() << " s, relative errors "
              << (Y - X0 * Om).norm() / (X0 * Om).norm() << ", "
              << (W - X0.transpose() * Z).norm() / (X0.transpose() * Z).norm() << "\n";
    // 1e-12: chunked summation of 2994 terms; see tests/io/streamed_operator_test.cc.
    EXPECT_TRUE(test::matricesNear(Y, X0 * Om, 1e-12, "streamed X0 * Omega"));
    EXPECT_TRUE(test::matricesNear(W, X0.transpose() * Z, 1e-12, "streamed X0^T * Z"));
  }

  // h5py is part of scripts/bootstrap.sh: its absence is a broken setup, not a reason to pass silently.
  ASSERT_EQ(std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1"), 0)
      << "/usr/bin/python3 cannot import h5py (scripts/bootstrap.sh installs python3-h5py)";
  const std::string py =
      "import h5py,sys\nf=h5py.File(sys.argv[1],'r')\n"
      "print(sorted(set(f['points/%s/runs/train/x'%p].shape for p in f['points'])),"
      " sorted(set(f['points/%s/runs/train/y'%p].shape for p in f['points'])))\n";
  std::ofstream((tmp / "s.py").string()) << py;
  const std::string cmd =
      "/usr/bin/python3 " + (tmp / "s.py").string() + " " + f + " > " + (tmp / "o.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in((tmp / "o.txt").string());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "[(500, 618)] [(500, 6)]");
}

}  // namespace
}  // namespace snaprom
