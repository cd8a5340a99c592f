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
  const Eigen::VectorXd u_trim = sc.u_trim.size() ? sc.u_trim : Eigen::VectorXd::Zero(nc);

  ClosedLoopResult res;
  res.y.setZero(ny, T + 1);
  res.u = sc.inputs;
  res.reference = sc.reference;
  res.step_ms.setZero(T + 1);
  res.predicted.setZero(nt, T + 1);
  for (Eigen::Index c = 0; c < nc; ++c) res.u(pr.controlled()[static_cast<std::size_t>(c)], 0) = u_trim(c);

  Eigen::VectorXd x = sc.x0.size() ? sc.x0 : Eigen::VectorXd::Zero(plant.nx()), xn(plant.nx());
  Eigen::VectorXd z(pr.stateSize()), r(N * nt), u0(nc), y(ny);
  Eigen::MatrixXd rho_h(1, options.known_schedule ? N + 1 : 1), d;
  std::vector<double> times;
  for (Eigen::Index t = 1; t <= T; ++t) {
    estimate(sc.rho(t - 1), x, z);
    for (int k = 0; k < N; ++k)
      for (Eigen::Index o = 0; o < nt; ++o) r(k * nt + o) = sc.reference(o, std::min<Eigen::Index>(t + k, T));
    if (options.known_schedule)
      for (int k = 0; k <= N; ++k) rho_h(0, k) = sc.rho(std::min<Eigen::Index>(t - 1 + k, T));
    else
      rho_h(0, 0) = sc.rho(t - 1);
    const auto& info = mpc.step(rho_h, z, res.u.col(t - 1), d, r, u0);
    res.step_ms(t) = 1e3 * info.seconds;
    for (Eigen::Index o = 0; o < nt; ++o)
      res.predicted(o, t) = mpc.predictedOutputs()(tracked[static_cast<std::size_t>(o)]);
    times.push_back(res.step_ms(t));
    res.qp_not_solved += info.qp_solved ? 0 : 1;
    res.outside_grid += info.outside_grid ? 1 : 0;
    for (Eigen::Index c = 0; c < nc; ++c) {
      const double v = u0(c);
      res.u(pr.controlled()[static_cast<std::size_t>(c)], t) = v;
      if (copt.u_min.size()) res.max_bound_violation = std::max(res.max_bound_violation, copt.u_min(c) - v);
      if (copt.u_max.size()) res.max_bound_violation = std::max(res.max_bound_violation, v - copt.u_max(c));
    }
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

}  // namespace snaprom
