// The Dryden forecast (signals/dryden_predictor.h) against an independent reference: for a Gaussian
// process started in its stationary state, E[w_{M−1+j} | w_0 … w_{M−1}] = r_jᵀ R⁻¹ w (normal
// equations), with R built from the handbook's closed-form autocorrelations (MIL-HDBK-1797)
//   longitudinal R(ξ) = σ² e^{−ξ/L},   vertical R(ξ) = σ² (1 − ξ/(2L)) e^{−ξ/L},   ξ = V τ,
// not from the shaping filter the predictor uses. Also: the filter's autocorrelation is that
// closed form, the forecast decays to the mean 0, and on a long record the conditional-mean forecast
// has a smaller mean-square error than holding the last value.
#include "signals/dryden_predictor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.h"

namespace snaprom::signals {
namespace {

double autocorrelation(DrydenComponent c, double sigma, double L, double V, double tau) {
  const double s = V * std::abs(tau) / L;
  return c == DrydenComponent::longitudinal ? sigma * sigma * std::exp(-s)
                                            : sigma * sigma * (1.0 - 0.5 * s) * std::exp(-s);
}

DrydenOptions options(DrydenComponent c) {
  DrydenOptions o;
  o.component = c;
  o.dt = 0.02;  // coarse enough that the normal equations of 40 samples are well conditioned
  o.speed = 50.0;
  o.length = 10.0;
  o.sigma = 0.7;
  o.samples = 40;
  o.seed = test::testSeed(7);
  return o;
}

TEST(DrydenPredictor, FilterAutocorrelationIsTheHandbookClosedForm) {
  for (auto c : {DrydenComponent::vertical, DrydenComponent::longitudinal}) {
    const DrydenOptions o = options(c);
    const DrydenFilter f = drydenFilter(o);
    Eigen::MatrixXd Pk = f.P;  // E[x_{k} x_0ᵀ] = Φ^k P
    for (int k = 0; k < 30; ++k) {
      const double r = f.C.dot(Pk * f.C.transpose());
      EXPECT_NEAR(r, autocorrelation(c, o.sigma, o.length, o.speed, k * o.dt), 1e-10 * o.sigma * o.sigma)
          << k;
      Pk = f.Phi * Pk;
    }
  }
}

TEST(DrydenPredictor, ForecastEqualsTheNormalEquationsOfTheAutocorrelation) {
  for (auto c : {DrydenComponent::vertical, DrydenComponent::longitudinal}) {
    const DrydenOptions o = options(c);
    const Eigen::RowVectorXd w = dryden(o);
    const int M = o.samples, J = 25;
    Eigen::MatrixXd R(M, M), r(M, J);
    for (int a = 0; a < M; ++a) {
      for (int b = 0; b < M; ++b) R(a, b) = autocorrelation(c, o.sigma, o.length, o.speed, (a - b) * o.dt);
      for (int j = 1; j <= J; ++j)
        r(a, j - 1) = autocorrelation(c, o.sigma, o.length, o.speed, (M - 1 + j - a) * o.dt);
    }
    const Eigen::VectorXd ref = r.transpose() * R.ldlt().solve(w.transpose());
    DrydenPredictor p(o);
    for (int k = 0; k < M; ++k) p.update(w(k));
    Eigen::RowVectorXd f(J);
    p.forecast(f);
    // Rounding of the O(M) normal-equation solve with cond(R) ≲ 1e6: 1e-8 σ.
    EXPECT_TRUE(test::matricesNearAbs(f.transpose(), ref, 1e-8 * o.sigma, "forecast vs normal equations"));
    // After the correlation time the forecast decays to the mean.
    Eigen::RowVectorXd far(400);
    p.forecast(far);
    EXPECT_LT(std::abs(far(399)), 1e-6 * o.sigma);
    // Reset: back to the prior mean.
    p.reset();
    p.forecast(f);
    EXPECT_EQ(f.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(DrydenPredictor, BeatsHoldingTheLastValueOnALongRecord) {
  DrydenOptions o = options(DrydenComponent::vertical);
  o.dt = 0.006;
  o.samples = 50000;
  const Eigen::RowVectorXd w = dryden(o);
  DrydenPredictor p(o);
  const int j = 50;  // 0.3 s ahead, 1.5 τ
  Eigen::RowVectorXd f(j);
  double e_kf = 0.0, e_hold = 0.0;
  for (int k = 0; k + j < o.samples; ++k) {
    p.update(w(k));
    p.forecast(f);
    e_kf += std::pow(w(k + j) - f(j - 1), 2);
    e_hold += std::pow(w(k + j) - w(k), 2);
  }
  // Theory: 2(R(0) − R(0.3 s)) for hold vs R(0) − (the explained part) for the conditional mean; the
  // hold error is larger by a factor > 1.3 here, far beyond the sampling error of 50000 samples.
  EXPECT_LT(e_kf, e_hold / 1.3) << e_kf << " vs " << e_hold;
}

}  // namespace
}  // namespace snaprom::signals
