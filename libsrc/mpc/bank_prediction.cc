#include "mpc/bank_prediction.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"

namespace snaprom {

BankPredictor::BankPredictor(const Grid& grid, std::vector<LocalModel> members, PredictionOptions options,
                             OutOfGrid policy)
    : m_(std::move(members)), options_(std::move(options)), policy_(policy) {
  if (grid.dimension() != 1 || grid.size() != static_cast<Eigen::Index>(m_.size()) || m_.empty())
    throw InputError("BankPredictor: needs a 1-D grid with one value per member (grid " +
                     std::to_string(grid.size()) + " × " + std::to_string(grid.dimension()) + ", " +
                     std::to_string(m_.size()) + " members)");
  ng_ = grid.size();
  for (Eigen::Index j = 0; j < ng_; ++j) axis_.push_back(grid.value(j));
  nz_ = m_[0].nz();
  nu_ = m_[0].nu();
  ny_ = m_[0].ny();
  for (std::size_t j = 0; j < m_.size(); ++j) {
    const auto& p = m_[j];
    if (p.nz() != nz_ || p.nu() != nu_ || p.ny() != ny_ || p.ubar.size() != nu_ || p.ybar.size() != ny_)
      throw InputError("BankPredictor: member " + std::to_string(j) +
                       " has sizes n_z/n_u/n_y = " + std::to_string(p.nz()) + "/" + std::to_string(p.nu()) +
                       "/" + std::to_string(p.ny()) + " (trims " + std::to_string(p.ubar.size()) + "/" +
                       std::to_string(p.ybar.size()) + "), expected " + std::to_string(nz_) + "/" +
                       std::to_string(nu_) + "/" + std::to_string(ny_));
  }
  options_.validate(nu_);
  N_ = options_.horizon;
  ch_ = internal::ControlledChannels::from(options_.controlled, nu_);
  nc_ = ch_.size();
  // Θ_j of each (LTI) member via the LPV predictor on a two-point model holding it twice.
  for (const auto& p : m_) {
    LpvModel one;
    one.dt = 1.0;
    one.grid = Grid::fromValues({0.0, 1.0});
    LocalModel q = p;
    q.zbar = Eigen::VectorXd::Zero(nz_);
    q.xbar.resize(0);
    q.W.resize(0, 0);
    one.points = {q, q};
    Predictor pr(one, options_);
    pr.freeze(0.5);
    theta_j_.push_back(pr.theta());
  }
  w_.setZero(ng_, N_ + 1);
  theta_.setZero(N_ * ny_, N_ * nc_);
  ybar_.setZero(N_ * ny_);
  ubar_.setZero(N_ * nc_);
  ubar_prev_.setZero(nc_);
  du_.setZero(nu_);
  du_next_.setZero(nu_);
  yk_.setZero(ny_);
  work_.resize(nz_, nu_, ny_);
}

bool BankPredictor::weights(double rho, int k) {
  auto col = w_.col(k);
  col.setZero();
  bool outside = rho < axis_.front() || rho > axis_.back();
  if (outside && policy_ == OutOfGrid::error) {
    std::ostringstream os;
    os << "aDMDc bank: parameter " << rho << " outside the grid [" << axis_.front() << ", " << axis_.back()
       << "]";
    throw InputError(os.str());
  }
  if (ng_ == 1) {
    col(0) = 1.0;
    return outside;
  }
  if (policy_ != OutOfGrid::extrapolate) rho = std::clamp(rho, axis_.front(), axis_.back());
  std::size_t i = static_cast<std::size_t>(std::upper_bound(axis_.begin(), axis_.end(), rho) - axis_.begin());
  i = std::clamp<std::size_t>(i, 1, axis_.size() - 1) - 1;
  const double t = (rho - axis_[i]) / (axis_[i + 1] - axis_[i]);
  col(static_cast<Eigen::Index>(i)) = 1.0 - t;
  col(static_cast<Eigen::Index>(i + 1)) = t;
  return outside;
}

bool BankPredictor::freeze(const Eigen::Ref<const Eigen::VectorXd>& rho) {
  const bool out = weights(rho(0), 0);
  for (int k = 1; k <= N_; ++k) w_.col(k) = w_.col(0);
  combine();
  return out;
}

bool BankPredictor::schedule(const Eigen::Ref<const Eigen::MatrixXd>& rho) {
  if (rho.rows() != 1 || rho.cols() != N_ + 1)
    throw InputError("BankPredictor::schedule: rho is " + std::to_string(rho.rows()) + " × " +
                     std::to_string(rho.cols()) + ", expected 1 × " + std::to_string(N_ + 1));
  bool out = false;
  for (int k = 0; k <= N_; ++k) out |= weights(rho(0, k), k);
  combine();
  return out;
}

void BankPredictor::combine() {
  theta_.setZero();
  ybar_.setZero();
  ubar_.setZero();
  ubar_prev_.setZero();
  for (Eigen::Index j = 0; j < ng_; ++j) {
    const auto& p = m_[static_cast<std::size_t>(j)];
    for (Eigen::Index c = 0; c < nc_; ++c)
      ubar_prev_(c) += w_(j, 0) * p.ubar(ch_.list[static_cast<std::size_t>(c)]);
    for (int k = 0; k < N_; ++k) {
      const double wk = w_(j, k + 1);
      if (wk == 0.0) continue;
      theta_.middleRows(k * ny_, ny_) += wk * theta_j_[static_cast<std::size_t>(j)].middleRows(k * ny_, ny_);
      ybar_.segment(k * ny_, ny_) += wk * p.ybar;
      for (Eigen::Index c = 0; c < nc_; ++c)
        ubar_(k * nc_ + c) += wk * p.ubar(ch_.list[static_cast<std::size_t>(c)]);
    }
  }
}

void BankPredictor::freeResponse(const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                                 const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                                 const Eigen::Ref<const Eigen::MatrixXd>& d,
                                 Eigen::Ref<Eigen::VectorXd> y_free) {
  if (z_prev.size() != nz_ * ng_ || u_prev.size() != nu_ || y_free.size() != N_ * ny_ ||
      (d.size() > 0 && (d.rows() != nu_ || d.cols() != N_ + 1)))
    throw InputError("BankPredictor::freeResponse: sizes z_prev " + std::to_string(z_prev.size()) +
                     " (expected n_z·n_g = " + std::to_string(nz_ * ng_) + "), u_prev " +
                     std::to_string(u_prev.size()) + ", y_free " + std::to_string(y_free.size()));
  // Absolute inputs with V = 0: controlled at the bank trim ū(ρ_k), others from d or held.
  auto uAbs = [&](int k, Eigen::Index ch) -> double {
    if (k < 0) return u_prev(ch);
    if (ch_.mask[static_cast<std::size_t>(ch)]) {
      const int kk = std::min(k, N_ - 1);
      for (Eigen::Index c = 0; c < nc_; ++c)
        if (ch_.list[static_cast<std::size_t>(c)] == ch) return ubar_(kk * nc_ + c);
    }
    return d.size() > 0 ? d(ch, k) : u_prev(ch);
  };
  y_free.setZero();
  for (Eigen::Index j = 0; j < ng_; ++j) {
    if (w_.row(j).tail(N_).cwiseAbs().maxCoeff() == 0.0) continue;  // member not used on the horizon
    const auto& p = m_[static_cast<std::size_t>(j)];
    internal::freeResponseRecursion(
        N_, z_prev.segment(j * nz_, nz_), [&p](int) -> const LocalModel& { return p; }, uAbs,
        [&](int k) { return w_(j, k + 1) != 0.0; },
        [&](int k, const Eigen::VectorXd& yk) {
          y_free.segment(k * ny_, ny_) += w_(j, k + 1) * (yk + p.ybar);
        },
        work_);
  }
  y_free -= ybar_;
}

void BankPredictor::advance(Eigen::Ref<Eigen::VectorXd> z, const Eigen::Ref<const Eigen::VectorXd>& u,
                            const Eigen::Ref<const Eigen::VectorXd>& u_next) {
  for (Eigen::Index j = 0; j < ng_; ++j) {
    const auto& p = m_[static_cast<std::size_t>(j)];
    du_ = u - p.ubar;
    du_next_ = u_next - p.ubar;
    work_.zn.noalias() = p.F * z.segment(j * nz_, nz_);
    work_.zn.noalias() += p.G * du_;
    if (p.algebraic()) work_.zn.noalias() += p.L * du_next_;
    z.segment(j * nz_, nz_) = work_.zn;
  }
}

void BankPredictor::output(double rho, const Eigen::Ref<const Eigen::VectorXd>& z,
                           const Eigen::Ref<const Eigen::VectorXd>& u,
                           const Eigen::Ref<const Eigen::VectorXd>& u_next, Eigen::Ref<Eigen::VectorXd> y) {
  weights(rho, 0);
  y.setZero();
  for (Eigen::Index j = 0; j < ng_; ++j) {
    if (w_(j, 0) == 0.0) continue;
    const auto& p = m_[static_cast<std::size_t>(j)];
    du_ = u - p.ubar;
    du_next_ = u_next - p.ubar;
    yk_.noalias() = p.H * z.segment(j * nz_, nz_);
    yk_.noalias() += p.D * du_;
    if (p.algebraic()) yk_.noalias() += p.P * du_next_;
    y += w_(j, 0) * (yk_ + p.ybar);
  }
}

}  // namespace snaprom
