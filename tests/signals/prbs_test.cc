// PRBS from maximal-length LFSRs: period 2^n − 1 (the smallest period), balance 2^{n−1} ones vs
// 2^{n−1} − 1 zeros, and the two-valued autocorrelation of an m-sequence (1 at lag 0, −1/N else).
#include "signals/prbs.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace snaprom::signals {
namespace {

int smallestPeriod(const std::vector<int>& b, int maxp) {
  for (int p = 1; p <= maxp; ++p) {
    bool ok = true;
    for (std::size_t i = 0; i + static_cast<std::size_t>(p) < b.size() && ok; ++i)
      ok = b[i] == b[i + static_cast<std::size_t>(p)];
    if (ok) return p;
  }
  return -1;
}

TEST(Prbs, Order9PeriodIs511AndBalanced) {
  const int N = 511;
  for (std::uint32_t s : {1u, 37u, 511u}) {
    const auto bits = prbsBits(9, s, 3 * N);
    EXPECT_EQ(smallestPeriod(bits, 2 * N), N) << "state " << s;
    int ones = 0;
    for (int i = 0; i < N; ++i) ones += bits[static_cast<std::size_t>(i)];
    EXPECT_EQ(ones, 256);
    EXPECT_EQ(N - ones, 255);
  }
}

TEST(Prbs, Order9AutocorrelationIsTwoValued) {
  PrbsOptions o;
  o.samples = 511;
  o.amplitudes = {1.0};
  const Eigen::RowVectorXd u = prbs(o).row(0);
  for (int lag = 0; lag < 511; ++lag) {
    double r = 0.0;
    for (int k = 0; k < 511; ++k) r += u(k) * u((k + lag) % 511);
    EXPECT_NEAR(r / 511.0, lag == 0 ? 1.0 : -1.0 / 511.0, 1e-12) << "lag " << lag;
  }
}

TEST(Prbs, AllTabulatedOrdersAreMaximalLength) {
  for (int n = 2; n <= 16; ++n) {
    const int N = (1 << n) - 1;
    const auto bits = prbsBits(n, 1u, 2 * N + 1);
    EXPECT_EQ(smallestPeriod(bits, N), N) << "order " << n;
  }
}

TEST(Prbs, AmplitudeClockAndSeed) {
  PrbsOptions o;
  o.samples = 100;
  o.clock = 4;
  o.amplitudes = {0.5, 2.0};
  const Eigen::MatrixXd u = prbs(o);
  EXPECT_TRUE((u.row(0).array().abs() == 0.5).all());
  EXPECT_TRUE(((u.row(1) / 4.0 - u.row(0)).array().abs() < 1e-15).all());  // same sequence
  for (int k = 0; k < 100; ++k) EXPECT_EQ(u(0, k), u(0, 4 * (k / 4)));
  PrbsOptions o2 = o;
  o2.seed = 2;
  EXPECT_GT((prbs(o2) - u).cwiseAbs().maxCoeff(), 0.0);
  o2.same_for_all_channels = false;
  const Eigen::MatrixXd v = prbs(o2);
  EXPECT_GT((v.row(0) / 0.5 - v.row(1) / 2.0).cwiseAbs().maxCoeff(), 0.0);
  o.order = 1;
  EXPECT_THROW(prbs(o), OptionError);
}

}  // namespace
}  // namespace snaprom::signals
