#include "mpc/mpc_controller.h"

#include <chrono>
#include <limits>

#include "core/error.h"

namespace snaprom {

const char* toString(QpBackend b) {
  return b == QpBackend::ceres ? "ceres" : "own";
}

QpBackend qpBackendFromString(const std::string& s) {
  if (s == "own") return QpBackend::own;
  if (s == "ceres") return QpBackend::ceres;
  throw OptionError("backend", s, "expected own or ceres");
}

void MpcControllerOptions::validate(Eigen::Index nc) const {
  auto check = [nc](const char* name, const Eigen::VectorXd& v) {
    if (v.size() != 0 && v.size() != nc)
      throw OptionError(name, std::to_string(v.size()) + " entries",
                        "expected n_c = " + std::to_string(nc) + " (or none)");
  };
  check("u_min", u_min);
  check("u_max", u_max);
  if (u_min.size() == nc && u_max.size() == nc)
    for (Eigen::Index i = 0; i < nc; ++i)
      if (!(u_min(i) <= u_max(i)))
        throw OptionError("u_min", std::to_string(u_min(i)),
                          "must not exceed u_max = " + std::to_string(u_max(i)));
  qp.validate();
  ceres.validate();
}

MpcController::MpcController(const LpvModel& model, MpcControllerOptions options)
    : options_(std::move(options)),
      pred_(std::make_unique<Predictor>(model, options_.prediction)),
      cost_(*pred_, options_.weights) {
  init();
}

MpcController::MpcController(std::unique_ptr<PredictionModel> prediction, MpcControllerOptions options)
    : options_(std::move(options)), pred_(std::move(prediction)), cost_(*pred_, options_.weights) {
  init();
}

void MpcController::init() {
  options_.validate(pred_->nc());
  const Eigen::Index n = cost_.size();
  if (options_.backend == QpBackend::own)
    own_ = std::make_unique<BoxQpSolver>(n, options_.qp);
  else
    ceres_ = std::make_unique<CeresBoxQpSolver>(n, options_.ceres);
  y_free_.setZero(pred_->horizon() * pred_->ny());
  y_pred_.setZero(pred_->horizon() * pred_->ny());
  r_dev_.setZero(pred_->horizon() * cost_.trackedSize());
  u_prev_dev_.setZero(pred_->nc());
  lb_.setZero(n);
  ub_.setZero(n);
  plan_.setZero(n);
  warm_.setZero(n);
}

const MpcStepInfo& MpcController::step(const Eigen::Ref<const Eigen::MatrixXd>& rho,
                                       const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                                       const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                                       const Eigen::Ref<const Eigen::MatrixXd>& d,
                                       const Eigen::Ref<const Eigen::VectorXd>& reference,
                                       Eigen::Ref<Eigen::VectorXd> u_out) {
  const auto t0 = std::chrono::steady_clock::now();
  const int N = pred_->horizon();
  const Eigen::Index nc = pred_->nc(), nt = cost_.trackedSize(), ny = pred_->ny();
  if (reference.size() != N * nt || u_out.size() != nc)
    throw InputError("MpcController::step: reference has " + std::to_string(reference.size()) +
                     " entries (expected N·n_t = " + std::to_string(N * nt) + "), u_out " +
                     std::to_string(u_out.size()) + " (expected n_c = " + std::to_string(nc) + ")");
  info_ = MpcStepInfo{};
  info_.outside_grid = rho.cols() == 1 ? pred_->freeze(rho.col(0)) : pred_->schedule(rho);
  cost_.updateHessian();
  pred_->freeResponse(z_prev, u_prev, d, y_free_);
  const auto& outs = cost_.trackedOutputs();
  for (int k = 0; k < N; ++k)
    for (Eigen::Index o = 0; o < nt; ++o)
      r_dev_(k * nt + o) = reference(k * nt + o) - pred_->ybar()(k * ny + outs[static_cast<std::size_t>(o)]);
  for (Eigen::Index c = 0; c < nc; ++c)
    u_prev_dev_(c) = u_prev(pred_->controlled()[static_cast<std::size_t>(c)]) - pred_->ubarPrev()(c);
  cost_.updateLinear(y_free_, r_dev_, u_prev_dev_);
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < N; ++k)
    for (Eigen::Index c = 0; c < nc; ++c) {
      const Eigen::Index i = k * nc + c;
      lb_(i) = options_.u_min.size() ? options_.u_min(c) - pred_->ubar()(i) : -inf;
      ub_(i) = options_.u_max.size() ? options_.u_max(c) - pred_->ubar()(i) : inf;
    }
  // Shifted previous plan: ũ_k ← ũ_{k+1}, last repeated.
  if (options_.shift_warm_start && !first_) {
    warm_.head((N - 1) * nc) = plan_.tail((N - 1) * nc);
    warm_.tail(nc) = plan_.tail(nc);
  } else {
    warm_.setZero();
  }
  first_ = false;
  if (own_) {
    own_->setHessian(cost_.hessian());
    own_->setLinear(cost_.linear());
    own_->setBounds(lb_, ub_);
    own_->warmStart(warm_);
    const auto& s = own_->solve();
    info_.qp_iterations = s.iterations;
    info_.qp_solved = s.status == BoxQpStatus::solved;
    plan_ = own_->solution();
  } else {
    ceres_->setHessian(cost_.hessian());
    ceres_->setLinear(cost_.linear());
    ceres_->setBounds(lb_, ub_);
    ceres_->warmStart(warm_);
    const auto& s = ceres_->solve();
    info_.qp_iterations = s.iterations;
    info_.qp_solved = s.converged;
    plan_ = ceres_->solution();
  }
  info_.predicted_cost = cost_.evaluate(plan_);
  y_pred_.noalias() = pred_->theta() * plan_;
  y_pred_ += y_free_ + pred_->ybar();
  for (Eigen::Index c = 0; c < nc; ++c) u_out(c) = plan_(c) + pred_->ubar()(c);
  info_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return info_;
}

}  // namespace snaprom
