#include "signals/dryden_predictor.h"

namespace snaprom::signals {

namespace {
DrydenOptions unitSigma(DrydenOptions o) {
  if (!(o.sigma > 0.0)) o.sigma = 1.0;
  return o;
}
}  // namespace

DrydenPredictor::DrydenPredictor(const DrydenOptions& options) : f_(drydenFilter(unitSigma(options))) {
  reset();
}

void DrydenPredictor::reset() {
  const Eigen::Index n = f_.Phi.rows();
  x_.setZero(n);
  xa_.setZero(n);
  gain_.setZero(n);
  fa_.setZero(n);
  fb_.setZero(n);
  Pm_ = f_.P;  // prior of x_0: the stationary covariance (so the first update is the prior's)
  Pa_ = f_.P;
  seen_ = 0;
}

void DrydenPredictor::update(double w) {
  // Time update x_k⁻ = Φ x̂_{k−1}, P⁻ = Φ P Φᵀ + Qd (x_0⁻: the stationary prior), then the noise-free
  // measurement update x̂_k = x_k⁻ + K (w_k − C x_k⁻), K = P⁻Cᵀ / (C P⁻ Cᵀ), P = P⁻ − K C P⁻.
  if (seen_ > 0) {
    xa_.noalias() = f_.Phi * x_;
    x_ = xa_;
    Pa_.noalias() = f_.Phi * Pm_ * f_.Phi.transpose();
    Pa_ += f_.Qd;
  } else {
    Pa_ = f_.P;
  }
  gain_.noalias() = Pa_ * f_.C.transpose();
  const double s = f_.C.dot(gain_);
  if (s > 0.0) {
    gain_ /= s;
    x_ += gain_ * (w - f_.C.dot(x_));
    Pm_ = Pa_;
    Pm_.noalias() -= gain_ * (f_.C * Pa_);
    Pm_ = 0.5 * (Pm_ + Pm_.transpose());
  } else {
    Pm_ = Pa_;
  }
  ++seen_;
}

void DrydenPredictor::forecast(Eigen::Ref<Eigen::RowVectorXd> out) const {
  // ŵ_{k+j} = C Φ^j x̂_k.
  fb_ = x_;
  for (Eigen::Index j = 0; j < out.size(); ++j) {
    fa_.noalias() = f_.Phi * fb_;
    fb_.swap(fa_);
    out(j) = f_.C.dot(fb_);
  }
}

}  // namespace snaprom::signals
