#include "mpc/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace snaprom {

std::string ClosedLoopResult::summary() const {
  std::ostringstream os;
  os << "closed loop: " << (y.cols() - 1) << " steps, J_CL = " << J_CL << " (tracking " << J_tracking
     << ", effort " << J_effort << ", rate " << J_rate << "), tracking RMS";
  for (Eigen::Index i = 0; i < tracking_rms.size(); ++i) os << " " << tracking_rms(i);
  os << ", one-step prediction RMS";
  for (Eigen::Index i = 0; i < prediction_rms.size(); ++i) os << " " << prediction_rms(i);
  os << ", MPC step median " << median_step_ms << " ms (max " << max_step_ms << " ms)";
  if (qp_not_solved) os << ", " << qp_not_solved << " QP(s) not solved";
  if (outside_grid) os << ", " << outside_grid << " step(s) outside the model grid";
  return os.str();
}

void ClosedLoopOptions::validate() const {
  if (!(disturbance_gain >= 0.0 && disturbance_gain <= 1.0))
    throw OptionError("ClosedLoopOptions::disturbance_gain", std::to_string(disturbance_gain),
                      "must lie in [0, 1]");
}

ClosedLoopResult runClosedLoop(ClosedLoopPlant& plant, MpcController& mpc, const StateEstimator& estimate,
                               const ClosedLoopScenario& sc, const MpcControllerOptions& copt,
                               const ClosedLoopOptions& options) {
  const PredictionModel& pr = mpc.predictor();
  const Eigen::Index T = sc.rho.size() - 1, nu = plant.nu(), ny = plant.ny(), nc = pr.nc();
  const Eigen::Index nt = mpc.trackedSize();
  const int N = mpc.horizon();
  const auto& tracked = mpc.cost().trackedOutputs();
  if (T < 1 || sc.inputs.rows() != nu || sc.inputs.cols() != T + 1 || sc.reference.rows() != nt ||
      sc.reference.cols() != T + 1 || pr.nu() != nu)
    throw InputError("runClosedLoop: scenario sizes rho " + std::to_string(sc.rho.size()) + ", inputs " +
                     std::to_string(sc.inputs.rows()) + " × " + std::to_string(sc.inputs.cols()) +
                     ", reference " + std::to_string(sc.reference.rows()) + " × " +
                     std::to_string(sc.reference.cols()) +
                     "; expected T+1 ≥ 2 samples, n_u = " + std::to_string(nu) + " (model " +
                     std::to_string(pr.nu()) + "), n_t = " + std::to_string(nt));
  for (int o : tracked)
    if (o >= ny)
      throw InputError("runClosedLoop: tracked output " + std::to_string(o) +
                       " ≥ plant n_y = " + std::to_string(ny));
  options.validate();
  const Eigen::VectorXd u_trim = sc.u_trim.size() ? sc.u_trim : Eigen::VectorXd::Zero(nc);

  ClosedLoopResult res;
  res.y.setZero(ny, T + 1);
  res.u = sc.inputs;
  res.reference = sc.reference;
  res.step_ms.setZero(T + 1);
  res.predicted.setZero(nt, T + 1);
  res.disturbance.setZero(nt, T + 1);
  if (options.record_states) res.states.setZero(pr.stateSize(), T + 1);
  for (Eigen::Index c = 0; c < nc; ++c) res.u(pr.controlled()[static_cast<std::size_t>(c)], 0) = u_trim(c);

  Eigen::VectorXd x = sc.x0.size() ? sc.x0 : Eigen::VectorXd::Zero(plant.nx()), xn(plant.nx());
  Eigen::VectorXd z(pr.stateSize()), r(N * nt), u0(nc), y(ny);
  Eigen::MatrixXd rho_h(1, options.known_schedule ? N + 1 : 1), d;
  if (options.disturbance_preview || options.forecast) d.setZero(nu, N + 1);
  // d̂ innovation from the applied inputs: the last estimator states z_{t−1}, z_{t−2}, z_{t−3} (ring).
  PredictionModel* rm = options.disturbance_gain > 0.0 ? options.residual_model.get() : nullptr;
  const int Nr = rm ? rm->horizon() : 0;
  Eigen::MatrixXd zring, rho_r, d_r;
  Eigen::VectorXd V_r, yf_r;
  if (rm) {
    if (rm->stateSize() != pr.stateSize() || rm->nu() != nu || rm->nc() != nc ||
        rm->controlled() != pr.controlled() || Nr < 2)
      throw InputError(
          "runClosedLoop: residual_model must predict the controller's model over the same channels "
          "with horizon >= 2 (state size " +
          std::to_string(rm->stateSize()) + " vs " + std::to_string(pr.stateSize()) + ", horizon " +
          std::to_string(Nr) + ")");
    zring.setZero(pr.stateSize(), 4);
    rho_r.setZero(1, Nr + 1);
    d_r.setZero(nu, Nr + 1);
    V_r.setZero(Nr * nc);
    yf_r.setZero(Nr * rm->ny());
  }
  std::vector<double> times;
  Eigen::VectorXd dhat = Eigen::VectorXd::Zero(nt);
  int on_bound = 0, last_bound = 0;
  for (Eigen::Index t = 1; t <= T; ++t) {
    estimate(sc.rho(t - 1), x, z);
    if (options.record_states) res.states.col(t - 1) = z;
    if (rm) zring.col((t - 1) % 4) = z;
    if (options.disturbance_gain > 0.0 && t >= 3) {
      if (rm) {
        // One step of the model from z_{t−3} with the applied inputs (held after u_{t−1}) along ρ.
        // Schedule columns ρ_{t−3}, ρ_{t−2}, ρ_{t−1}, …; input columns u_{t−2}, u_{t−1}, u_{t−1}, ….
        for (int k = 0; k <= Nr; ++k) {
          rho_r(0, k) = sc.rho(std::min<Eigen::Index>(t - 3 + k, t - 1));
          d_r.col(k) = res.u.col(std::min<Eigen::Index>(t - 2 + k, t - 1));
        }
        rm->schedule(rho_r);
        for (int k = 0; k < Nr; ++k)
          for (Eigen::Index c = 0; c < nc; ++c)
            V_r(k * nc + c) = d_r(pr.controlled()[static_cast<std::size_t>(c)], k) - rm->ubar()(k * nc + c);
        rm->freeResponse(zring.col((t - 3) % 4), res.u.col(t - 3), d_r, yf_r);
        for (Eigen::Index o = 0; o < nt; ++o) {
          const int out = tracked[static_cast<std::size_t>(o)];
          const double y1 = rm->theta().row(out).dot(V_r) + yf_r(out) + rm->ybar()(out);
          dhat(o) += options.disturbance_gain * (res.y(out, t - 2) - y1 - res.disturbance(o, t - 2));
        }
      } else {
        for (Eigen::Index o = 0; o < nt; ++o)
          dhat(o) += options.disturbance_gain *
                     (res.y(tracked[static_cast<std::size_t>(o)], t - 2) - res.predicted(o, t - 2));
      }
    }
    res.disturbance.col(t) = dhat;
    for (int k = 0; k < N; ++k)
      for (Eigen::Index o = 0; o < nt; ++o)
        r(k * nt + o) = sc.reference(o, std::min<Eigen::Index>(t + k, T)) - dhat(o);
    if (options.known_schedule)
      for (int k = 0; k <= N; ++k) rho_h(0, k) = sc.rho(std::min<Eigen::Index>(t - 1 + k, T));
    else
      rho_h(0, 0) = sc.rho(t - 1);
    if (options.disturbance_preview)
      for (int k = 0; k <= N; ++k) d.col(k) = sc.inputs.col(std::min<Eigen::Index>(t + k, T));
    else if (options.forecast)
      options.forecast->forecast(t, res.u.col(t - 1), sc.rho(t - 1), d);
    const auto& info = mpc.step(rho_h, z, res.u.col(t - 1), d, r, u0);
    res.step_ms(t) = 1e3 * info.seconds;
    for (Eigen::Index o = 0; o < nt; ++o)
      res.predicted(o, t) = mpc.predictedOutputs()(tracked[static_cast<std::size_t>(o)]) + dhat(o);
    times.push_back(res.step_ms(t));
    res.qp_not_solved += info.qp_solved ? 0 : 1;
    res.outside_grid += info.outside_grid ? 1 : 0;
    bool bound_now = false;
    for (Eigen::Index c = 0; c < nc; ++c) {
      const double v = u0(c);
      res.u(pr.controlled()[static_cast<std::size_t>(c)], t) = v;
      if (copt.u_min.size()) res.max_bound_violation = std::max(res.max_bound_violation, copt.u_min(c) - v);
      if (copt.u_max.size()) res.max_bound_violation = std::max(res.max_bound_violation, v - copt.u_max(c));
      if (copt.u_min.size() && copt.u_max.size()) {
        const double tol = 1e-9 * (copt.u_max(c) - copt.u_min(c));
        const int side = v <= copt.u_min(c) + tol ? -1 : (v >= copt.u_max(c) - tol ? 1 : 0);
        if (side != 0) {
          bound_now = true;
          if (last_bound == -side) ++res.bound_reversals;
          last_bound = side;
        }
      }
    }
    on_bound += bound_now ? 1 : 0;
    plant.output(sc.rho(t - 1), x, res.u.col(t - 1), res.u.col(t), y);
    res.y.col(t - 1) = y;
    plant.step(sc.rho(t - 1), x, res.u.col(t - 1), res.u.col(t), xn);
    x.swap(xn);
  }
  plant.output(sc.rho(T), x, res.u.col(T), res.u.col(T), y);
  res.y.col(T) = y;

  // J_CL with the weights of the controller (seed 003 eq. (23) over the run).
  res.tracking_rms.setZero(nt);
  res.prediction_rms.setZero(nt);
  Eigen::VectorXd e(nt), du_prev(nc), du(nc);
  for (Eigen::Index c = 0; c < nc; ++c)
    du_prev(c) = res.u(pr.controlled()[static_cast<std::size_t>(c)], 0) - u_trim(c);
  for (Eigen::Index t = 1; t <= T; ++t) {
    for (Eigen::Index o = 0; o < nt; ++o)
      e(o) = res.y(tracked[static_cast<std::size_t>(o)], t) - sc.reference(o, t);
    for (Eigen::Index c = 0; c < nc; ++c)
      du(c) = res.u(pr.controlled()[static_cast<std::size_t>(c)], t) - u_trim(c);
    res.J_tracking += e.dot(copt.weights.N * e);
    res.J_effort += du.dot(copt.weights.M * du);
    res.J_rate += (du - du_prev).dot(copt.weights.M_delta * (du - du_prev));
    res.tracking_rms += e.cwiseAbs2();
    for (Eigen::Index o = 0; o < nt; ++o)
      res.prediction_rms(o) +=
          std::pow(res.y(tracked[static_cast<std::size_t>(o)], t) - res.predicted(o, t), 2);
    du_prev = du;
  }
  res.tracking_rms = (res.tracking_rms / double(T)).cwiseSqrt();
  res.prediction_rms = (res.prediction_rms / double(T)).cwiseSqrt();
  res.J_CL = res.J_tracking + res.J_effort + res.J_rate;
  res.bound_fraction = double(on_bound) / double(T);
  std::sort(times.begin(), times.end());
  res.median_step_ms = times[times.size() / 2];
  res.max_step_ms = times.back();
  if (res.qp_not_solved)
    res.warnings.push_back(
        {"qp_not_solved", std::to_string(res.qp_not_solved) + " MPC step(s) ended without a solved QP"});
  if (res.outside_grid)
    res.warnings.push_back(
        {"outside_grid", std::to_string(res.outside_grid) + " step(s) with ρ outside the model grid"});
  return res;
}

PredictionErrorResult predictionErrorAlongLoop(PredictionModel& model, const ClosedLoopResult& loop,
                                               const Eigen::Ref<const Eigen::RowVectorXd>& rho,
                                               const std::vector<int>& tracked, int steps, int stride,
                                               bool known_schedule) {
  const Eigen::Index T = loop.u.cols() - 1, nu = model.nu(), ny = model.ny(), nc = model.nc();
  const int Nm = model.horizon();
  const Eigen::Index nt = static_cast<Eigen::Index>(tracked.size());
  if (steps < 1 || stride < 1 || Nm < steps + 1 || loop.u.rows() != nu || rho.size() != T + 1 ||
      loop.states.rows() != model.stateSize() || loop.states.cols() != T + 1 || loop.y.cols() != T + 1)
    throw InputError("predictionErrorAlongLoop: steps " + std::to_string(steps) + ", stride " +
                     std::to_string(stride) + ", model horizon " + std::to_string(Nm) +
                     " (needs ≥ steps + 1), " + "loop inputs " + std::to_string(loop.u.rows()) + " × " +
                     std::to_string(loop.u.cols()) + " (model n_u = " + std::to_string(nu) + "), states " +
                     std::to_string(loop.states.rows()) + " × " + std::to_string(loop.states.cols()) +
                     " (model state size " + std::to_string(model.stateSize()) +
                     "; run the loop with record_states), ρ " + std::to_string(rho.size()));
  for (int o : tracked)
    if (o < 0 || o >= ny || o >= loop.y.rows())
      throw InputError("predictionErrorAlongLoop: tracked output " + std::to_string(o) +
                       " outside n_y = " + std::to_string(ny));
  PredictionErrorResult res;
  res.steps = steps;
  res.final_rms.setZero(nt);
  res.horizon_rms.setZero(nt);
  Eigen::VectorXd V(Nm * nc), yf(Nm * ny), yp(Nm * ny);
  Eigen::MatrixXd d(nu, Nm + 1), rho_h(1, known_schedule ? Nm + 1 : 1);
  for (Eigen::Index t = 1; t + Nm <= T; t += stride) {
    if (known_schedule) {
      for (int k = 0; k <= Nm; ++k) rho_h(0, k) = rho(t - 1 + k);
      model.schedule(rho_h);
    } else {
      model.freeze(Eigen::VectorXd::Constant(1, rho(t - 1)));
    }
    d = loop.u.middleCols(t, Nm + 1);
    for (int k = 0; k < Nm; ++k)
      for (Eigen::Index c = 0; c < nc; ++c)
        V(k * nc + c) =
            loop.u(model.controlled()[static_cast<std::size_t>(c)], t + k) - model.ubar()(k * nc + c);
    model.freeResponse(loop.states.col(t - 1), loop.u.col(t - 1), d, yf);
    yp.noalias() = model.theta() * V;
    yp += yf + model.ybar();
    for (Eigen::Index o = 0; o < nt; ++o) {
      const int out = tracked[static_cast<std::size_t>(o)];
      for (int k = 0; k < steps; ++k) {
        const double e = yp(k * ny + out) - loop.y(out, t + k);
        res.horizon_rms(o) += e * e;
        if (k == steps - 1) res.final_rms(o) += e * e;
      }
    }
    ++res.starts;
  }
  if (res.starts > 0) {
    res.final_rms = (res.final_rms / double(res.starts)).cwiseSqrt();
    res.horizon_rms = (res.horizon_rms / double(res.starts * steps)).cwiseSqrt();
  }
  return res;
}

}  // namespace snaprom
