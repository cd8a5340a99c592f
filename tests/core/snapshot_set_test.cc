// SnapshotSet: seed 003 eq. (3) built pair by pair over runs, trims and output lag (docs/design.md §2.1).
#include "core/snapshot_set.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Trajectory ramp(const std::string& name, int T, double offset) {
  Trajectory t;
  t.name = name;
  t.x.resize(2, T);
  t.u.resize(1, T);
  t.y.resize(1, T);
  for (int k = 0; k < T; ++k) {
    t.x(0, k) = offset + k;
    t.x(1, k) = offset - k;
    t.u(0, k) = 10 * k;
    t.y(0, k) = 100 * k + offset;
  }
  return t;
}

TEST(SnapshotSet, PairsNeverCrossRunBoundaries) {
  std::vector<Trajectory> runs = {ramp("a", 4, 0.0), ramp("b", 3, 50.0)};
  SnapshotOptions opt;
  opt.state_trim = opt.input_trim = opt.output_trim = TrimSource::zero;
  const auto s = SnapshotSet::build(runs, nullptr, opt);
  ASSERT_EQ(s.pairs(), 3 + 2);
  EXPECT_EQ(s.run_offsets, (std::vector<Eigen::Index>{0, 3, 5}));
  // Column 3 is the first pair of run b: x_0 = 50 → x_1 = 51, not a → b.
  EXPECT_DOUBLE_EQ(s.X0(0, 3), 50.0);
  EXPECT_DOUBLE_EQ(s.X1(0, 3), 51.0);
  EXPECT_DOUBLE_EQ(s.X1(0, 2), 3.0);
  // X1 of every column is the successor of X0 in the same run.
  EXPECT_TRUE((s.X1.row(0) - s.X0.row(0)).isApprox(Eigen::RowVectorXd::Ones(5)));
  EXPECT_DOUBLE_EQ(s.U1(0, 0), 10.0);
}

TEST(SnapshotSet, OutputLagOnePairsNextOutput) {
  std::vector<Trajectory> runs = {ramp("a", 5, 0.0)};
  SnapshotOptions opt;
  opt.state_trim = TrimSource::mean;
  opt.input_trim = TrimSource::zero;
  opt.output_trim = TrimSource::first;
  opt.output_lag = 1;
  const auto s = SnapshotSet::build(runs, nullptr, opt);
  ASSERT_EQ(s.pairs(), 4);
  // Y0(:,k) = y(k+1) − y(0)  (the seed authors' convention).
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(s.Y0(0, k), 100.0 * (k + 1));
  // State trim = column mean of X0 (x_0..x_3 = 0..3 → 1.5), subtracted from X0 and X1.
  EXPECT_DOUBLE_EQ(s.trim.x(0), 1.5);
  EXPECT_DOUBLE_EQ(s.X0.row(0).sum(), 0.0);
  EXPECT_DOUBLE_EQ(s.X1(0, 3), 4.0 - 1.5);
}

TEST(SnapshotSet, FileTrimRequiredAndChecked) {
  std::vector<Trajectory> runs = {ramp("a", 5, 0.0)};
  SnapshotOptions opt;  // all `file`
  EXPECT_THROW(SnapshotSet::build(runs, nullptr, opt, "points/P000"), InputError);
  Trim t{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)};
  try {
    SnapshotSet::build(runs, &t, opt, "points/P000");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trim/x has 3 entries, expected 2"), std::string::npos) << e.what();
  }
}

TEST(SnapshotSet, RejectsShortAndInconsistentRuns) {
  SnapshotOptions opt;
  opt.state_trim = opt.input_trim = opt.output_trim = TrimSource::zero;
  std::vector<Trajectory> one = {ramp("a", 1, 0.0)};
  EXPECT_THROW(SnapshotSet::build(one, nullptr, opt), InputError);
  std::vector<Trajectory> two = {ramp("a", 4, 0.0), ramp("b", 4, 0.0)};
  two[1].u.resize(2, 4);
  two[1].u.setZero();
  EXPECT_THROW(SnapshotSet::build(two, nullptr, opt), InputError);
  opt.output_lag = 2;
  EXPECT_THROW(opt.validate(), OptionError);
}

}  // namespace
}  // namespace snaprom
