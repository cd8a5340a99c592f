#include "mpc/prediction.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace snaprom {

void PredictionOptions::validate(Eigen::Index nu) const {
  if (horizon < 1) throw OptionError("horizon", std::to_string(horizon), "must be at least 1");
  std::vector<int> seen;
  for (int c : controlled) {
    if (c < 0 || c >= nu)
      throw OptionError("controlled", std::to_string(c),
                        "input channel index must lie in [0, " + std::to_string(nu - 1) +
                            "] (n_u = " + std::to_string(nu) + ")");
    if (std::find(seen.begin(), seen.end(), c) != seen.end())
      throw OptionError("controlled", std::to_string(c), "channel listed twice");
    seen.push_back(c);
  }
}

Predictor::Predictor(const LpvModel& model, PredictionOptions options)
    : model_(model), options_(std::move(options)) {
  model_.validate();
  if (model_.dt <= 0.0)
    throw InputError("MPC prediction needs a discrete-time model (dt = " + std::to_string(model_.dt) + ")");
  nz_ = model_.nz();
  nu_ = model_.nu();
  ny_ = model_.ny();
  options_.validate(nu_);
  N_ = options_.horizon;
  ch_ = internal::ControlledChannels::from(options_.controlled, nu_);
  nc_ = ch_.size();

  interp_ = std::make_unique<LpvInterpolator>(model_);
  models_.resize(static_cast<std::size_t>(N_ + 1));
  const Eigen::VectorXd rho0 = model_.grid.point(0);
  for (auto& m : models_) interp_->evaluate(rho0, m, OutOfGrid::clamp);  // sizes the slots
  slot_.assign(static_cast<std::size_t>(N_ + 1), &models_[0]);
  theta_.setZero(N_ * ny_, N_ * nc_);
  Z_.setZero(nz_, N_ * nc_);
  Znext_.setZero(nz_, N_ * nc_);
  ybar_.setZero(N_ * ny_);
  ubar_.setZero(N_ * nc_);
  ubar_prev_.setZero(nc_);
  work_.resize(nz_, nu_, ny_);
  rho1_.setZero(model_.grid.dimension());
  markov_.setZero(nz_, N_ * nc_);
  hmarkov_.setZero(ny_, N_ * nc_);
  dhold_.setZero(nu_, N_ + 1);
}

bool Predictor::freeze(double rho) {
  rho1_.setConstant(rho);
  return freeze(rho1_);
}

bool Predictor::freeze(const Eigen::Ref<const Eigen::VectorXd>& rho) {
  if (frozen_valid_ && frozen_rho_.size() == rho.size() && frozen_rho_ == rho) return frozen_outside_;
  const bool outside = interp_->evaluate(rho, models_[0], model_.out_of_grid);
  std::fill(slot_.begin(), slot_.end(), &models_[0]);
  buildThetaFrozen();
  stackTrims();
  frozen_rho_ = rho;
  frozen_outside_ = outside;
  frozen_valid_ = true;
  return outside;
}

bool Predictor::schedule(const Eigen::Ref<const Eigen::MatrixXd>& rho) {
  if (rho.cols() != N_ + 1 || rho.rows() != model_.grid.dimension())
    throw InputError("Predictor::schedule: rho is " + std::to_string(rho.rows()) + " × " +
                     std::to_string(rho.cols()) + ", expected n_rho × (N+1) = " +
                     std::to_string(model_.grid.dimension()) + " × " + std::to_string(N_ + 1));
  frozen_valid_ = false;
  bool outside = false;
  for (int i = 0; i <= N_; ++i) {
    outside |= interp_->evaluate(rho.col(i), models_[static_cast<std::size_t>(i)], model_.out_of_grid);
    slot_[static_cast<std::size_t>(i)] = &models_[static_cast<std::size_t>(i)];
  }
  buildTheta();
  stackTrims();
  return outside;
}

void Predictor::buildTheta() {
  // Linear part of the recursion in the decision V (z_{−1} = 0, u_{−1} and disturbances 0, no trims):
  //   Z_k = F_{k−1} Z_{k−1} + G_{k−1} E_{k−1} + L_{k−1} E_k,   Θ_k = H_k Z_k + D_k E_k + P_k E_{k+1},
  // E_k selecting ũ_k; E_{−1} = 0, E_N = E_{N−1} (hold) or 0 (trim).
  theta_.setZero();
  Z_.setZero();
  for (int k = 0; k < N_; ++k) {
    const LocalModel& from = model(k - 1);
    const LocalModel& to = model(k);
    const bool alg_from = from.algebraic(), alg_to = to.algebraic();
    if (k > 0) {
      Znext_.noalias() = from.F * Z_;
    } else {
      Znext_.setZero();
    }
    for (Eigen::Index c = 0; c < nc_; ++c) {
      const Eigen::Index ch = ch_.list[static_cast<std::size_t>(c)];
      if (k > 0) Znext_.col((k - 1) * nc_ + c) += from.G.col(ch);
      if (alg_from) Znext_.col(k * nc_ + c) += from.L.col(ch);
    }
    Z_.swap(Znext_);
    auto rows = theta_.middleRows(k * ny_, ny_);
    rows.noalias() = to.H * Z_;
    const int next = k + 1 < N_ ? k + 1 : (options_.tail == TailInput::hold ? k : -1);
    for (Eigen::Index c = 0; c < nc_; ++c) {
      const Eigen::Index ch = ch_.list[static_cast<std::size_t>(c)];
      rows.col(k * nc_ + c) += to.D.col(ch);
      if (alg_to && next >= 0) rows.col(next * nc_ + c) += to.P.col(ch);
    }
  }
}

void Predictor::buildThetaFrozen() {
  // One model M for every step: ∂z_k/∂ũ_j depends on k − j only. Markov blocks (n_z × n_c)
  //   K_0 = L, K_1 = F K_0 + G, K_i = F K_{i−1} (i ≥ 2)          (L = 0 without the algebraic term),
  // and Θ block (k, j) = H K_{k−j} (j ≤ k) + D [j = k] + P [j = k + 1, or j = k = N−1 with hold].
  const LocalModel& m = models_[0];
  const bool alg = m.algebraic();
  for (Eigen::Index c = 0; c < nc_; ++c) {
    const Eigen::Index ch = ch_.list[static_cast<std::size_t>(c)];
    if (alg)
      markov_.col(c) = m.L.col(ch);
    else
      markov_.col(c).setZero();
  }
  for (int i = 1; i < N_; ++i) {
    markov_.middleCols(i * nc_, nc_).noalias() = m.F * markov_.middleCols((i - 1) * nc_, nc_);
    if (i == 1)
      for (Eigen::Index c = 0; c < nc_; ++c)
        markov_.col(nc_ + c) += m.G.col(ch_.list[static_cast<std::size_t>(c)]);
  }
  hmarkov_.noalias() = m.H * markov_;
  theta_.setZero();
  for (int k = 0; k < N_; ++k) {
    auto rows = theta_.middleRows(k * ny_, ny_);
    for (int j = 0; j <= k; ++j) rows.middleCols(j * nc_, nc_) = hmarkov_.middleCols((k - j) * nc_, nc_);
    const int next = k + 1 < N_ ? k + 1 : (options_.tail == TailInput::hold ? k : -1);
    for (Eigen::Index c = 0; c < nc_; ++c) {
      const Eigen::Index ch = ch_.list[static_cast<std::size_t>(c)];
      rows.col(k * nc_ + c) += m.D.col(ch);
      if (alg && next >= 0) rows.col(next * nc_ + c) += m.P.col(ch);
    }
  }
}

void Predictor::stackTrims() {
  for (int k = 0; k < N_; ++k) {
    const LocalModel& m = model(k);
    ybar_.segment(k * ny_, ny_) = m.ybar;
    for (Eigen::Index c = 0; c < nc_; ++c) ubar_(k * nc_ + c) = m.ubar(ch_.list[static_cast<std::size_t>(c)]);
  }
  for (Eigen::Index c = 0; c < nc_; ++c)
    ubar_prev_(c) = model(-1).ubar(ch_.list[static_cast<std::size_t>(c)]);
}

void Predictor::freeResponse(const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                             const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                             const Eigen::Ref<const Eigen::MatrixXd>& d, Eigen::Ref<Eigen::VectorXd> y_free) {
  if (z_prev.size() != nz_ || u_prev.size() != nu_ || y_free.size() != N_ * ny_ ||
      (d.size() > 0 && (d.rows() != nu_ || d.cols() != N_ + 1)))
    throw InputError("Predictor::freeResponse: sizes z_prev " + std::to_string(z_prev.size()) + ", u_prev " +
                     std::to_string(u_prev.size()) + ", d " + std::to_string(d.rows()) + " × " +
                     std::to_string(d.cols()) + ", y_free " + std::to_string(y_free.size()) +
                     "; expected n_z = " + std::to_string(nz_) + ", n_u = " + std::to_string(nu_) +
                     ", n_u × (N+1) = " + std::to_string(nu_) + " × " + std::to_string(N_ + 1) +
                     " (or empty), N·n_y = " + std::to_string(N_ * ny_));
  // Absolute inputs with V = 0: controlled channels at their trim ū_k (k = N: ū_{N−1}, the same for
  // both tail rules), the others from d (or held at u_{−1}).
  auto uAbs = [&](int k, Eigen::Index ch) -> double {
    if (k < 0) return u_prev(ch);
    if (ch_.mask[static_cast<std::size_t>(ch)]) return model(std::min(k, N_ - 1)).ubar(ch);
    return d.size() > 0 ? d(ch, k) : u_prev(ch);
  };
  internal::freeResponseRecursion(
      N_, z_prev, [this](int k) -> const LocalModel& { return model(k); }, uAbs, [](int) { return true; },
      [&](int k, const Eigen::VectorXd& yk) { y_free.segment(k * ny_, ny_) = yk; }, work_);
}

void Predictor::step(const LocalModel& from, const LocalModel& to, const Eigen::Ref<const Eigen::VectorXd>& z,
                     const Eigen::Ref<const Eigen::VectorXd>& u,
                     const Eigen::Ref<const Eigen::VectorXd>& u_next, Eigen::Ref<Eigen::VectorXd> z_next) {
  z_next = from.F * z + from.G * (u - from.ubar) + from.zbar - to.zbar;
  if (from.algebraic()) z_next += from.L * (u_next - from.ubar);
}

}  // namespace snaprom
