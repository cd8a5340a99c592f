#pragma once
// Conditional-mean forecast of Dryden turbulence from its past samples: the Kalman predictor of the
// shaping filter of signals/dryden.h (the same exact discretisation, drydenFilter()) with noise-free
// measurements of the filter output, started from the stationary covariance. For the Gaussian
// process this is E[w_{k+j} | w_0 … w_k], the forecast that makes a certainty-equivalent controller
// optimal (it equals the normal-equation predictor of the Dryden autocorrelation; tests). The mean
// does not depend on σ, so σ = 0 options forecast with σ = 1. O(n²) per sample, n ≤ 2.
#include <Eigen/Dense>

#include "signals/dryden.h"

namespace snaprom::signals {

class DrydenPredictor {
 public:
  // options.samples and options.seed are not used.
  explicit DrydenPredictor(const DrydenOptions& options);
  // Forget every sample (back to the stationary prior: forecast 0).
  void reset();
  // The next sample w_k (k = 0, 1, … in order).
  void update(double w);
  // ŵ_{k+j} for j = 1 … out.size(), k the last sample given (before any: the mean, 0).
  void forecast(Eigen::Ref<Eigen::RowVectorXd> out) const;
  int samplesSeen() const { return seen_; }

 private:
  DrydenFilter f_;
  Eigen::VectorXd x_, xa_, gain_;    // x_: E[x_k | w_0 … w_k] after update (prior before the first)
  Eigen::MatrixXd Pm_, Pa_;          // covariance after the last update / its one-step prediction
  mutable Eigen::VectorXd fa_, fb_;  // forecast workspace
  int seen_ = 0;
};

}  // namespace snaprom::signals
