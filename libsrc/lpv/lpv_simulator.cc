#include "lpv/lpv_simulator.h"

#include <chrono>
#include <sstream>

#include "core/error.h"
#include "lpv/interpolation.h"

namespace snaprom {

namespace {

OutOfGrid policyOf(const LpvModel& m, const LpvSimulationOptions& o) {
  switch (o.out_of_grid) {
    case LpvSimulationOptions::Policy::model:
      return m.out_of_grid;
    case LpvSimulationOptions::Policy::error:
      return OutOfGrid::error;
    case LpvSimulationOptions::Policy::clamp:
      return OutOfGrid::clamp;
    case LpvSimulationOptions::Policy::extrapolate:
      return OutOfGrid::extrapolate;
  }
  return m.out_of_grid;
}

bool sameColumn(const Eigen::Ref<const Eigen::MatrixXd>& r, Eigen::Index a, Eigen::Index b) {
  return (r.col(a).array() == r.col(b).array()).all();
}

}  // namespace

std::string LpvSimulationResult::summary() const {
  std::ostringstream os;
  os << "LPV simulation: " << steps << " samples, n_z = " << z.rows() << ", n_y = " << y.rows();
  if (x.size() > 0) os << ", lifted n_x = " << x.rows();
  os << "; " << seconds_per_step * 1e6 << " µs per step";
  if (outside_samples > 0) os << "; " << outside_samples << " samples outside the grid";
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "]: " << w.message;
  return os.str();
}

LpvSimulationResult simulate(const LpvModel& model, const Eigen::Ref<const Eigen::MatrixXd>& rho,
                             const Eigen::Ref<const Eigen::MatrixXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& z0,
                             const LpvSimulationOptions& options) {
  options.validate();
  LpvSimulationResult res;
  const LpvInterpolator interp(model);  // validates the model
  const Eigen::Index nz = model.nz(), nu = model.nu(), ny = model.ny(), T1 = u.cols();
  if (u.rows() != nu)
    throw InputError("simulate: input has " + std::to_string(u.rows()) +
                     " channels, the model has n_u = " + std::to_string(nu));
  if (T1 < 1) throw InputError("simulate: input has no samples");
  if (rho.rows() != model.grid.dimension() || rho.cols() != T1)
    throw InputError("simulate: parameter trajectory is " + std::to_string(rho.rows()) + " × " +
                     std::to_string(rho.cols()) + ", expected n_rho × (T+1) = " +
                     std::to_string(model.grid.dimension()) + " × " + std::to_string(T1));
  if (z0.size() != nz)
    throw InputError("simulate: initial state has " + std::to_string(z0.size()) +
                     " entries, n_z = " + std::to_string(nz));
  for (Eigen::Index k = 0; k < T1; ++k)
    if (!u.col(k).allFinite() || !rho.col(k).allFinite())
      throw InputError("simulate: non-finite input or parameter at sample " + std::to_string(k));
  const OutOfGrid policy = policyOf(model, options);
  const bool alg = model.algebraic();
  const bool lift = options.lift_states;
  if (lift && !model.hasBasis())
    throw InputError(
        "simulate: lifted states requested but the model has no basis V (fitted with --no-basis?)");
  const bool has_xbar = model.points.front().xbar.size() > 0;
  if (lift && !has_xbar)
    res.warnings.push_back({"no_state_trim", "model stores no x̄: lifted states are deviations V z"});

  res.y.resize(ny, T1);
  res.z.resize(nz, T1);
  if (lift) res.x.resize(model.V.rows(), T1);
  res.steps = T1;

  const auto t0 = std::chrono::steady_clock::now();
  LocalModel cur, next;
  Eigen::VectorXd ut(nu), ut1(nu), zk = z0, zn(nz), yk(ny);
  bool outside = interp.evaluate(rho.col(0), cur, policy);
  res.outside_samples += outside;
  for (Eigen::Index k = 0; k < T1; ++k) {
    const bool last = k + 1 == T1;
    ut.noalias() = u.col(k) - cur.ubar;
    ut1.noalias() = u.col(last ? k : k + 1) - cur.ubar;
    res.z.col(k) = zk;
    // seed 003 eq. (20), output equation
    yk = cur.ybar;
    yk.noalias() += cur.H * zk;
    yk.noalias() += cur.D * ut;
    if (alg) yk.noalias() += cur.P * ut1;
    res.y.col(k) = yk;
    if (lift) {
      if (has_xbar)
        res.x.col(k) = cur.xbar;
      else
        res.x.col(k).setZero();
    }
    if (last) break;
    // state equation
    zn.noalias() = cur.F * zk;
    zn.noalias() += cur.G * ut;
    if (alg) zn.noalias() += cur.L * ut1;
    zn += cur.zbar;
    const bool same = sameColumn(rho, k, k + 1);
    if (!same) {
      outside = interp.evaluate(rho.col(k + 1), next, policy);
      std::swap(cur, next);
    }
    res.outside_samples += outside;
    zn -= cur.zbar;  // z̄(ρ_{k+1})
    zk.swap(zn);
  }
  // Lifting x̂_k = x̄(ρ_k) + V z_k as one product after the loop (one GEMM instead of T GEMVs).
  if (lift) res.x.noalias() += model.V * res.z;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.timings.emplace_back("simulate", secs);
  res.seconds_per_step = secs / static_cast<double>(T1);
  if (res.outside_samples > 0) {
    std::ostringstream os;
    os << res.outside_samples << " of " << T1 << " samples have ρ outside the grid (" << toString(policy)
       << ")";
    res.warnings.push_back({"outside_grid", os.str()});
  }
  if (!res.y.allFinite())
    res.warnings.push_back({"non_finite", "predicted outputs contain NaN/Inf (unstable model?)"});
  return res;
}

LpvSimulationResult simulateFrozen(const LpvModel& model, const Eigen::Ref<const Eigen::VectorXd>& rho,
                                   const Eigen::Ref<const Eigen::MatrixXd>& u,
                                   const Eigen::Ref<const Eigen::VectorXd>& z0,
                                   const LpvSimulationOptions& options) {
  const Eigen::MatrixXd r = rho.replicate(1, u.cols());
  return simulate(model, r, u, z0, options);
}

Eigen::VectorXd initialReducedState(const LpvModel& model, const Eigen::Ref<const Eigen::VectorXd>& rho0,
                                    const Eigen::Ref<const Eigen::VectorXd>& x0) {
  const LpvInterpolator interp(model);
  LocalModel m;
  interp.evaluate(rho0, m, model.out_of_grid, /*with_test_space=*/true);
  const Eigen::Index nx = m.W.size() > 0 ? m.W.rows() : model.V.rows();
  if (m.W.size() == 0 && !model.hasBasis())
    throw InputError("initial state: the model has neither test spaces W nor a basis V; use z_0 = 0");
  if (x0.size() != nx)
    throw InputError("initial state: x_0 has " + std::to_string(x0.size()) +
                     " entries, the model has n_x = " + std::to_string(nx));
  Eigen::VectorXd dx = x0;
  if (m.xbar.size() == nx) dx -= m.xbar;
  if (m.W.size() > 0) return m.W.transpose() * dx;  // z = Wᵀ x̃ (seed 003 Sec. 3.2)
  return model.V.colPivHouseholderQr().solve(dx);
}

}  // namespace snaprom
