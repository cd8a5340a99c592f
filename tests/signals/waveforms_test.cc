// Sine, linear chirp, random-hold and 1 − cos gust signals: analytic values and option checks.
#include <gtest/gtest.h>

#include "core/error.h"
#include "signals/chirp.h"
#include "signals/gust.h"
#include "signals/random_hold.h"
#include "signals/sine.h"

namespace snaprom::signals {
namespace {

TEST(Sine, SeedFrequenciesInReducedFrequency) {
  // seed 003 Sec. 4.2: α at f_r/(5π) Hz with f_r = V/c̄.
  const double fr = reducedFrequency(30.0, 0.29);
  EXPECT_NEAR(fr, 103.448275862, 1e-8);
  SineOptions o;
  o.samples = 400;
  o.frequencies = {fr / (5 * M_PI), 0.0, fr / (10 * M_PI)};
  o.amplitudes = {2.0, 1.0, 0.5};
  const Eigen::MatrixXd u = sine(o);
  for (int k = 0; k < 400; ++k) {
    EXPECT_NEAR(u(0, k), 2.0 * std::sin(2 * M_PI * fr / (5 * M_PI) * k * 0.006), 1e-12);
    EXPECT_EQ(u(1, k), 0.0);
  }
  // The sine at 6.585 Hz has zero crossings spaced 1/(2f) = 0.0759 s.
  int crossings = 0;
  for (int k = 1; k < 400; ++k) crossings += (u(0, k - 1) < 0) != (u(0, k) < 0);
  EXPECT_NEAR(crossings, 2.0 * fr / (5 * M_PI) * 399 * 0.006, 1.0);
  o.amplitudes.pop_back();
  EXPECT_THROW(sine(o), OptionError);
  EXPECT_THROW(reducedFrequency(30, 0), OptionError);
}

TEST(Chirp, InstantaneousFrequencyRisesLinearly) {
  ChirpOptions o;
  o.samples = 20001;
  o.dt = 1e-4;  // T = 2 s
  o.f0 = 1.0;
  o.f1 = 9.0;
  o.amplitudes = {1.0};
  const Eigen::RowVectorXd u = chirp(o).row(0);
  // Zero crossings of sin(2π φ(t)) occur at φ(t) = m/2 with φ(t) = f0 t + (f1 − f0) t²/(2T): total
  // phase φ(T) = (f0 + f1) T / 2 = 10 cycles → 20 half cycles.
  int crossings = 0;
  for (int k = 1; k < u.size(); ++k) crossings += (u(k - 1) < 0) != (u(k) < 0);
  EXPECT_NEAR(crossings, 20, 1);
  // Local frequency near t = T/2 from the spacing of two consecutive crossings: f(T/2) = 5 Hz.
  std::vector<double> tc;
  for (int k = 1; k < u.size(); ++k)
    if ((u(k - 1) < 0) != (u(k) < 0)) tc.push_back(k * o.dt);
  double best = 1e9;
  for (std::size_t i = 1; i < tc.size(); ++i)
    if (std::abs(0.5 * (tc[i] + tc[i - 1]) - 1.0) < std::abs(best - 1.0)) {
      best = 0.5 * (tc[i] + tc[i - 1]);
      EXPECT_NEAR(1.0 / (2 * (tc[i] - tc[i - 1])), 1.0 + 8.0 * best / 2.0, 0.05);
    }
  o.dt = 0;
  EXPECT_THROW(chirp(o), OptionError);
}

TEST(RandomHold, HoldLengthsWithinBoundsAndValuesWithinAmplitude) {
  RandomHoldOptions o;
  o.samples = 5000;
  o.amplitudes = {0.1, 2.0};
  o.seed = 99;
  const Eigen::MatrixXd u = randomHold(o);
  for (int c = 0; c < 2; ++c) {
    EXPECT_LE(u.row(c).cwiseAbs().maxCoeff(), o.amplitudes[static_cast<std::size_t>(c)]);
    int run = 1, minrun = 1 << 30, maxrun = 0, nruns = 0;
    for (int k = 1; k < o.samples; ++k) {
      if (u(c, k) == u(c, k - 1)) {
        ++run;
      } else {
        if (nruns > 0) {  // the first hold is complete; only the last one may be truncated
          minrun = std::min(minrun, run);
          maxrun = std::max(maxrun, run);
        }
        ++nruns;
        run = 1;
      }
    }
    EXPECT_GE(minrun, 5);
    EXPECT_LE(maxrun, 50);
    EXPECT_NEAR(o.samples / static_cast<double>(nruns), 27.5, 4.0);  // mean hold (5+50)/2
  }
  EXPECT_EQ((randomHold(o) - u).cwiseAbs().maxCoeff(), 0.0);
  o.seed = 100;
  EXPECT_GT((randomHold(o) - u).cwiseAbs().maxCoeff(), 0.0);
  o.start_at_zero = true;
  EXPECT_EQ(randomHold(o).col(0).cwiseAbs().maxCoeff(), 0.0);
  o.max_hold = 4;
  EXPECT_THROW(randomHold(o), OptionError);
}

TEST(Gust, OneMinusCosineShape) {
  OneMinusCosineGustOptions o;
  o.samples = 200;
  o.dt = 0.01;
  o.amplitude = 3.0;
  o.start = 0.5;
  o.duration = gustDuration(10.0, 50.0);  // 2H/V = 0.4 s
  EXPECT_DOUBLE_EQ(o.duration, 0.4);
  const Eigen::RowVectorXd w = oneMinusCosineGust(o);
  EXPECT_EQ(w(49), 0.0);
  EXPECT_NEAR(w(70), 3.0, 1e-12);  // peak at t0 + T/2
  EXPECT_NEAR(w(60), 1.5, 1e-12);  // quarter point
  EXPECT_NEAR(w(90), 0.0, 1e-12);
  EXPECT_EQ(w(95), 0.0);
  EXPECT_NEAR(w.sum() * o.dt, 3.0 * 0.4 / 2, 1e-12);  // ∫ = w0 T/2
  EXPECT_THROW(gustDuration(-1, 10), OptionError);
}

}  // namespace
}  // namespace snaprom::signals
