// Dryden turbulence against its own spectrum: sample variance σ² and band-averaged Welch PSD
// against the analytic Dryden PSD (MIL-HDBK-1797), for the vertical and longitudinal filters.
#include "signals/dryden.h"

#include <gtest/gtest.h>

#include <complex>
#include <unsupported/Eigen/FFT>

#include "core/error.h"

namespace snaprom::signals {
namespace {

// One-sided PSD (rad/s) by Welch averaging with a Hann window, segments of `nseg` samples.
Eigen::VectorXd welch(const Eigen::RowVectorXd& x, int nseg, double dt) {
  Eigen::FFT<double> fft;
  const int K = static_cast<int>(x.size()) / nseg;
  Eigen::VectorXd w(nseg);
  for (int k = 0; k < nseg; ++k) w(k) = 0.5 * (1.0 - std::cos(2.0 * M_PI * k / nseg));
  const double U = w.squaredNorm() / nseg;
  Eigen::VectorXd psd = Eigen::VectorXd::Zero(nseg / 2);
  std::vector<double> seg(static_cast<std::size_t>(nseg));
  std::vector<std::complex<double>> X;
  for (int s = 0; s < K; ++s) {
    for (int k = 0; k < nseg; ++k) seg[static_cast<std::size_t>(k)] = w(k) * x(s * nseg + k);
    fft.fwd(X, seg);
    for (int j = 0; j < nseg / 2; ++j) psd(j) += std::norm(X[static_cast<std::size_t>(j)]);
  }
  return psd * dt / (M_PI * nseg * U * K);
}

void checkSpectrum(DrydenComponent c) {
  DrydenOptions o;
  o.samples = 1 << 18;  // 262144 samples = 1573 s = 15700 τ
  o.dt = 0.006;
  o.speed = 20.0;
  o.length = 2.0;  // τ = 0.1 s: corner at 10 rad/s, Nyquist 524 rad/s
  o.sigma = 1.5;
  o.component = c;
  o.seed = 4242;
  const Eigen::RowVectorXd w = dryden(o);
  const double var = (w.array() - w.mean()).square().mean();
  // Variance of the sample variance of a correlated process ≈ 2σ⁴·(2τ_c/T); τ_c ≲ τ: rel. sd ≈ 1.1%.
  // 5% is > 4 sd.
  EXPECT_NEAR(var / (o.sigma * o.sigma), 1.0, 0.05) << "variance " << var;
  EXPECT_NEAR(w.mean(), 0.0, 0.05 * o.sigma);
  const int nseg = 1024;
  const Eigen::VectorXd psd = welch(w, nseg, o.dt);
  const double dw = 2.0 * M_PI / (nseg * o.dt);
  // Bands of 8 bins from 2 rad/s to 150 rad/s against the aliased Dryden spectrum. 256 segments × 8 bins: the
  // band mean has a relative sd of ≈ 2.5% (Hann, 50% bins correlated); 12% tolerance is ≈ 5 sd while a wrong
  // filter (e.g. the u-form for w) is off by > 30%.
  int bands = 0;
  double worst = 0.0;
  for (int j0 = 2; (j0 + 8) * dw < 150.0; j0 += 8) {
    double est = 0.0, ref = 0.0;
    for (int j = j0; j < j0 + 8; ++j) {
      est += psd(j);
      // The sampled process has the continuous autocorrelation at the sample times (exact
      // discretisation), so its spectrum is the aliased Dryden spectrum Σ_m Φ(ω + m ω_s).
      const double ws = 2.0 * M_PI / o.dt;
      for (int m = -200; m <= 200; ++m)
        ref += drydenPsd(c, o.sigma, o.length, o.speed, std::abs(j * dw + m * ws));
    }
    EXPECT_NEAR(est / ref, 1.0, 0.12) << "band at " << j0 * dw << " rad/s";
    worst = std::max(worst, std::abs(est / ref - 1.0));
    ++bands;
  }
  EXPECT_GT(bands, 10);
  std::cout << "Dryden " << (c == DrydenComponent::vertical ? "w" : "u")
            << ": variance/sigma^2 = " << var / (o.sigma * o.sigma) << ", worst band PSD ratio error "
            << worst << " over " << bands << " bands\n";
}

TEST(Dryden, VerticalVarianceAndSpectrum) {
  checkSpectrum(DrydenComponent::vertical);
}
TEST(Dryden, LongitudinalVarianceAndSpectrum) {
  checkSpectrum(DrydenComponent::longitudinal);
}

TEST(Dryden, PsdIntegratesToVariance) {
  // ∫₀^∞ Φ dω = σ² (midpoint rule on ω = tan(θ) substitution).
  for (auto c : {DrydenComponent::vertical, DrydenComponent::longitudinal}) {
    double s = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double th = (i + 0.5) * (M_PI / 2) / n;
      const double om = std::tan(th);
      s += drydenPsd(c, 2.0, 50.0, 40.0, om) / (std::cos(th) * std::cos(th)) * (M_PI / 2) / n;
    }
    EXPECT_NEAR(s, 4.0, 4.0 * 1e-4);
  }
}

TEST(Dryden, SeededAndValidated) {
  DrydenOptions o;
  o.samples = 300;
  const Eigen::RowVectorXd a = dryden(o), b = dryden(o);
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  o.seed = 2;
  EXPECT_GT((dryden(o) - a).cwiseAbs().maxCoeff(), 0.0);
  o.length = 0.0;
  EXPECT_THROW(dryden(o), OptionError);
  EXPECT_THROW(drydenComponentFromString("z"), OptionError);
}

}  // namespace
}  // namespace snaprom::signals
