#include "mpc/mpc_cost.h"

#include <string>

#include "core/error.h"

namespace snaprom {

MpcWeights MpcWeights::scalar(std::vector<int> outputs, double n, double m, double m_delta, Eigen::Index nt,
                              Eigen::Index nc) {
  MpcWeights w;
  w.outputs = std::move(outputs);
  w.N = n * Eigen::MatrixXd::Identity(nt, nt);
  w.M = m * Eigen::MatrixXd::Identity(nc, nc);
  w.M_delta = m_delta * Eigen::MatrixXd::Identity(nc, nc);
  return w;
}

void MpcWeights::validate(Eigen::Index ny, Eigen::Index nc) const {
  for (int o : outputs)
    if (o < 0 || o >= ny)
      throw OptionError("outputs", std::to_string(o),
                        "output index must lie in [0, " + std::to_string(ny - 1) + "]");
  const Eigen::Index nt = outputs.empty() ? ny : static_cast<Eigen::Index>(outputs.size());
  auto check = [](const char* name, const Eigen::MatrixXd& m, Eigen::Index n) {
    if (m.rows() != n || m.cols() != n)
      throw OptionError(name, std::to_string(m.rows()) + " × " + std::to_string(m.cols()),
                        "expected " + std::to_string(n) + " × " + std::to_string(n));
    if (!m.allFinite()) throw OptionError(name, "non-finite", "entries must be finite");
    if ((m - m.transpose()).norm() > 1e-12 * (1.0 + m.norm()))
      throw OptionError(name, "non-symmetric", "must be symmetric");
  };
  check("N", N, nt);
  check("M", M, nc);
  check("M_delta", M_delta, nc);
}

MpcCost::MpcCost(const PredictionModel& predictor, MpcWeights weights)
    : pr_(predictor), w_(std::move(weights)) {
  ny_ = pr_.ny();
  nc_ = pr_.nc();
  N_ = pr_.horizon();
  w_.validate(ny_, nc_);
  outputs_ = w_.outputs;
  if (outputs_.empty())
    for (int o = 0; o < ny_; ++o) outputs_.push_back(o);
  nt_ = static_cast<Eigen::Index>(outputs_.size());
  n_ = N_ * nc_;
  H_.setZero(n_, n_);
  theta_t_.setZero(N_ * nt_, n_);
  ntheta_.setZero(N_ * nt_, n_);
  f_.setZero(n_);
  e_.setZero(N_ * nt_);
  ne_.setZero(N_ * nt_);
  hv_.setZero(n_);
}

void MpcCost::updateHessian() {
  const Eigen::MatrixXd& T = pr_.theta();
  for (int k = 0; k < N_; ++k)
    for (Eigen::Index o = 0; o < nt_; ++o)
      theta_t_.row(k * nt_ + o) = T.row(k * ny_ + outputs_[static_cast<std::size_t>(o)]);
  for (int k = 0; k < N_; ++k)
    ntheta_.middleRows(k * nt_, nt_).noalias() = w_.N * theta_t_.middleRows(k * nt_, nt_);
  H_.noalias() = theta_t_.transpose() * ntheta_;
  // + M̄ + SᵀM̄ΔS: diagonal blocks M + 2MΔ (last: M + MΔ), off-diagonal −MΔ.
  for (int k = 0; k < N_; ++k) {
    H_.block(k * nc_, k * nc_, nc_, nc_) += w_.M + (k + 1 < N_ ? 2.0 : 1.0) * w_.M_delta;
    if (k + 1 < N_) {
      H_.block(k * nc_, (k + 1) * nc_, nc_, nc_) -= w_.M_delta;
      H_.block((k + 1) * nc_, k * nc_, nc_, nc_) -= w_.M_delta;
    }
  }
  H_ *= 2.0;
}

void MpcCost::updateLinear(const Eigen::Ref<const Eigen::VectorXd>& y_free,
                           const Eigen::Ref<const Eigen::VectorXd>& r,
                           const Eigen::Ref<const Eigen::VectorXd>& u_prev_dev) {
  if (y_free.size() != N_ * ny_ || r.size() != N_ * nt_ || u_prev_dev.size() != nc_)
    throw InputError("MpcCost::updateLinear: sizes y_free " + std::to_string(y_free.size()) + ", r " +
                     std::to_string(r.size()) + ", u_prev " + std::to_string(u_prev_dev.size()) +
                     "; expected " + std::to_string(N_ * ny_) + ", " + std::to_string(N_ * nt_) + ", " +
                     std::to_string(nc_));
  for (int k = 0; k < N_; ++k)
    for (Eigen::Index o = 0; o < nt_; ++o)
      e_(k * nt_ + o) = y_free(k * ny_ + outputs_[static_cast<std::size_t>(o)]) - r(k * nt_ + o);
  for (int k = 0; k < N_; ++k) ne_.segment(k * nt_, nt_).noalias() = w_.N * e_.segment(k * nt_, nt_);
  f_.noalias() = theta_t_.transpose() * ne_;
  f_.head(nc_).noalias() -= w_.M_delta * u_prev_dev;
  f_ *= 2.0;
  hv_.head(nc_).noalias() = w_.M_delta * u_prev_dev;
  c_ = e_.dot(ne_) + u_prev_dev.dot(hv_.head(nc_));
}

double MpcCost::evaluate(const Eigen::Ref<const Eigen::VectorXd>& V) const {
  hv_.noalias() = H_ * V;
  return 0.5 * V.dot(hv_) + f_.dot(V) + c_;
}

}  // namespace snaprom
