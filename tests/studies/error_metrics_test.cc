// The relative-error metric (studies/error_metrics.h, issue 19): the paper's ratio where the run excites
// an output, a finite number against the floor f R_i √M where it does not (an output that is 0 by
// symmetry gave 1e16 %), and R_i as the largest per-point peak-to-peak range of the training runs.
// References are closed forms of sampled sinusoids, not the implementation.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "studies/error_metrics.h"

namespace snaprom {
namespace {

// M samples of a·sin(2π k / P) over whole periods: ‖·‖₂ = |a| √(M/2) exactly.
Eigen::RowVectorXd sine(double a, Eigen::Index M, Eigen::Index P = 50) {
  Eigen::RowVectorXd s(M);
  for (Eigen::Index k = 0; k < M; ++k) s(k) = a * std::sin(2 * M_PI * double(k) / double(P));
  return s;
}

constexpr Eigen::Index kM = 1000;  // 20 whole periods
// Sums of 1000 sampled sines: round-off ~1e-13 relative.
constexpr double kTol = 1e-10;

TEST(ErrorMetric, ExcitedOutputKeepsThePapersRatio) {
  // Output 0: y = 2 sin, ŷ = 1.9 sin about a trim of 5 → ‖y − ŷ‖/‖y − ȳ‖ = 0.1/2 = 5 %.
  Eigen::MatrixXd y(1, kM), yhat(1, kM), ybar = Eigen::MatrixXd::Constant(1, 1, 5.0);
  y.row(0) = sine(2.0, kM).array() + 5.0;
  yhat.row(0) = sine(1.9, kM).array() + 5.0;
  ErrorNormalisation n;
  n.output_range = Eigen::VectorXd::Constant(1, 4.0);  // training range 4: floor rms 0.04 ≪ √2
  const RelativeError e = relativeError(y, yhat, ybar, n);
  EXPECT_NEAR(e.percent(0), 5.0, 5.0 * kTol);
  EXPECT_FALSE(e.floored[0]);
  EXPECT_NEAR(relativeErrorPercent(y, yhat, ybar)(0), 5.0, 5.0 * kTol);
}

TEST(ErrorMetric, OutputZeroBySymmetryIsMeasuredAgainstTheFloor) {
  // Output 1 is 0 to round-off on this run (1e-18 sin), the model predicts 0.003 sin. The paper's
  // ratio is ~3e15 %; against the floor: rms(e)/(f R) = (0.003/√2)/(0.01 · 0.6) · 100 %.
  Eigen::MatrixXd y(2, kM), yhat(2, kM);
  y.row(0) = sine(1.0, kM);
  yhat.row(0) = sine(1.0, kM);
  y.row(1) = sine(1e-18, kM);
  yhat.row(1) = sine(0.003, kM);
  const Eigen::MatrixXd ybar = Eigen::MatrixXd::Zero(2, 1);
  ErrorNormalisation n;
  n.output_range = (Eigen::VectorXd(2) << 2.0, 0.6).finished();
  const RelativeError e = relativeError(y, yhat, ybar, n);
  const double expected = 100.0 * (0.003 / std::sqrt(2.0)) / (0.01 * 0.6);
  EXPECT_NEAR(e.percent(1), expected, expected * 1e-9);
  EXPECT_TRUE(e.floored[1]);
  EXPECT_FALSE(e.floored[0]);
  EXPECT_NEAR(e.percent(0), 0.0, kTol);
  // Without a training range the ratio is the paper's: astronomically large, as issue 19 found.
  EXPECT_GT(relativeErrorPercent(y, yhat, ybar)(1), 1e14);
  // A response exactly 0 without a range is NaN (no scale at all), with a range finite.
  y.row(1).setZero();
  EXPECT_TRUE(std::isnan(relativeErrorPercent(y, yhat, ybar)(1)));
  EXPECT_NEAR(relativeError(y, yhat, ybar, n).percent(1), expected, expected * 1e-9);
}

TEST(ErrorMetric, FloorSwitchesExactlyAtTheStatedRms) {
  // rms of a·sin is a/√2: the floor takes over below a = √2 f R.
  const double R = 10.0, f = 0.01, a0 = std::sqrt(2.0) * f * R;
  ErrorNormalisation n;
  n.output_range = Eigen::VectorXd::Constant(1, R);
  const Eigen::MatrixXd ybar = Eigen::MatrixXd::Zero(1, 1);
  for (double factor : {0.5, 2.0}) {
    Eigen::MatrixXd y(1, kM), yhat(1, kM);
    y.row(0) = sine(factor * a0, kM);
    yhat.row(0) = sine(0.9 * factor * a0, kM);
    const RelativeError e = relativeError(y, yhat, ybar, n);
    EXPECT_EQ(e.floored[0], factor < 1) << factor;
    const double expected = factor < 1 ? 100.0 * 0.1 * factor : 10.0;  // 0.1 a/√2 over f R/√2 … or 10 %
    EXPECT_NEAR(e.percent(0), expected, expected * 1e-9) << factor;
  }
}

TEST(ErrorMetric, RuleIsStatedAndSizesAreChecked) {
  ErrorNormalisation n;
  EXPECT_NE(n.rule().find("no floor"), std::string::npos);
  n.output_range = Eigen::VectorXd::Ones(3);
  EXPECT_NE(n.rule().find("f = 1 %"), std::string::npos) << n.rule();
  const Eigen::MatrixXd y = Eigen::MatrixXd::Ones(2, 4);
  EXPECT_THROW(relativeError(y, y, Eigen::MatrixXd::Zero(2, 1), n), InputError);
}

TEST(ErrorMetric, TrainingRangeIsTheLargestPeakToPeakOfOnePoint) {
  // Two points; the trims differ by 100 (a point's level must not count as range).
  Dataset d;
  for (int j = 0; j < 2; ++j) {
    GridPoint p;
    p.id = "P00" + std::to_string(j);
    p.rho = Eigen::VectorXd::Constant(1, 20.0 + 10 * j);
    Trajectory t;
    t.role = RunRole::training;
    t.u = Eigen::MatrixXd::Zero(1, 4);
    t.y.resize(2, 4);
    t.y.row(0) << 0, 1, -1, 0.5;  // p2p 2
    t.y.row(1) << 3, 3, 3, 3;     // p2p 0 here
    t.y.array() += 100.0 * j;
    if (j == 1) t.y.row(1) << 100, 103, 101, 100;  // p2p 3 at the second point
    p.runs.push_back(t);
    Trajectory v = t;  // validation runs do not count
    v.role = RunRole::validation;
    v.y *= 50.0;
    p.runs.push_back(v);
    d.points.push_back(p);
  }
  const Eigen::VectorXd R = trainingOutputRange(d);
  ASSERT_EQ(R.size(), 2);
  EXPECT_DOUBLE_EQ(R(0), 2.0);
  EXPECT_DOUBLE_EQ(R(1), 3.0);
}

}  // namespace
}  // namespace snaprom
