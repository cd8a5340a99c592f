#pragma once
// Closed loop of an MPC controller with a full-order plant (seed 003 Sec. 4.4): at every sample t
// the plant state x_{t−1} is mapped to the prediction model's state (estimator), the controller
// chooses u_t (controlled channels; the other channels carry the scenario's disturbance inputs,
// e.g. gust + turbulence angle of attack, unmeasured: the controller holds their last value), and
// the plant steps x_t = f(ρ_{t−1}; x_{t−1}, u_{t−1}, u_t). The closed-loop cost is eq. (23) summed
// over the run with the plant's outputs:
//   J_CL = Σ_{t=1}^{T} ‖y_t − r_t‖²_N + ‖ũ_t‖²_M + ‖Δũ_t‖²_{MΔ},  ũ_t = u_t − u_trim (controlled).
// Plant and estimator are interfaces so that this library does not depend on solvers/.
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>

#include "core/diagnostics.h"
#include "mpc/mpc_controller.h"

namespace snaprom {

class ClosedLoopPlant {
 public:
  virtual ~ClosedLoopPlant() = default;
  virtual Eigen::Index nx() const = 0;
  virtual Eigen::Index nu() const = 0;
  virtual Eigen::Index ny() const = 0;
  // x_next = f(ρ; x, u_k, u_{k+1}) and y_k = g(ρ; x_k, u_k, u_{k+1}).
  virtual void step(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
                    Eigen::Ref<Eigen::VectorXd> x_next) = 0;
  virtual void output(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& uk,
                      const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> y) = 0;
};

// z = estimate(ρ, x): the prediction model's state from the plant state (projection onto the ROM
// basis, identity for the exact operators, member projections for the aDMDc bank).
using StateEstimator = std::function<void(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
                                          Eigen::Ref<Eigen::VectorXd> z)>;

// Forecast of the non-controlled input channels (disturbances whose past values the controller
// sees) over the horizon, e.g. the conditional mean of a turbulence model. runClosedLoop calls it at
// t = 1, 2, … T in order (t = 1 starts a new run: forget the previous one) with the inputs applied
// at t − 1 and ρ_{t−1}; it writes d (n_u × (N+1)), columns u_t … u_{t+N} (controlled rows ignored).
class DisturbanceForecast {
 public:
  virtual ~DisturbanceForecast() = default;
  virtual void forecast(Eigen::Index t, const Eigen::Ref<const Eigen::VectorXd>& u_prev, double rho_prev,
                        Eigen::Ref<Eigen::MatrixXd> d) = 0;
};

struct ClosedLoopScenario {
  Eigen::RowVectorXd rho;     // ρ_t, t = 0 … T (e.g. the speed schedule)
  Eigen::MatrixXd inputs;     // n_u × (T+1) plant inputs; controlled rows are overwritten by the MPC
  Eigen::MatrixXd reference;  // n_t × (T+1) absolute references of the tracked outputs
  Eigen::VectorXd u_trim;     // n_c trim of the controlled inputs for ũ in J_CL (empty: 0)
  Eigen::VectorXd x0;         // initial plant state (empty: 0, the trim)
};

struct ClosedLoopOptions {
  // Predict along the known schedule ρ_{t−1} … ρ_{t+N−1} instead of freezing ρ_{t−1}.
  bool known_schedule = false;
  // Offset-free tracking with an output-disturbance state (Muske & Badgwell 2002; Pannocchia &
  // Rawlings 2003): d̂ ← d̂ + gain·(y_{t−2} − ŷ_{t−2}) from the last complete output and the
  // controller's one-step prediction of it (which included d̂), held over the horizon, so the
  // controller tracks r − d̂ with the model. A constant model mismatch or disturbance then leaves
  // no steady-state offset. 0: off (seed 003); (0, 1]: filter gain per sample.
  double disturbance_gain = 0.0;
  // Innovation of d̂ from the inputs actually applied: when set (a fresh predictor of the controller's
  // model over the same channels, horizon ≥ 2), y_{t−2} is compared with this model's one-step output
  // from z_{t−3} driven by the applied u_{t−3}, u_{t−2}, u_{t−1} (all channels) along the actual
  // ρ_{t−3}, ρ_{t−2}, instead of the controller's prediction (which used the disturbance forecast, the
  // planned next input and the frozen ρ). d̂ then absorbs only the model's own error; with the exact
  // operators the innovation is zero and d̂ stays 0, so the estimator is optimal for them.
  std::shared_ptr<PredictionModel> residual_model;
  // The controller knows the disturbance inputs over the horizon (the scenario's non-controlled
  // channels at t … t+N, e.g. a gust and turbulence preview); off: `forecast`, else it holds their
  // last value u_{t−1}.
  bool disturbance_preview = false;
  std::shared_ptr<DisturbanceForecast> forecast;
  // Keep the estimator's states (ClosedLoopResult::states) for predictionErrorAlongLoop().
  bool record_states = false;
  void validate() const;
};

struct ClosedLoopResult {
  Eigen::MatrixXd y;           // n_y × (T+1) plant outputs
  Eigen::MatrixXd u;           // n_u × (T+1) applied inputs
  Eigen::MatrixXd reference;   // n_t × (T+1)
  Eigen::MatrixXd predicted;   // n_t × (T+1): the controller's one-step prediction of y_t made at t
  Eigen::RowVectorXd step_ms;  // wall time of the MPC step at each t (0 at t = 0)
  double J_CL = 0.0, J_tracking = 0.0, J_effort = 0.0, J_rate = 0.0;
  Eigen::VectorXd tracking_rms;      // per tracked output, RMS of y − r over t = 1 … T
  Eigen::VectorXd prediction_rms;    // per tracked output, RMS of y_t − ŷ_t (one-step model error)
  int qp_not_solved = 0;             // steps whose QP did not report success
  int outside_grid = 0;              // steps with ρ outside the model's grid
  double max_bound_violation = 0.0;  // max over t of how far u_t left [u_min, u_max] (0 expected)
  // Constraint activity: share of the steps t = 1 … T with a controlled input on a bound (within
  // 1e-9 of the range), and the number of moves from one bound to the opposite one (a bang-bang
  // limit cycle shows both: most steps on the bounds, many reversals per second).
  double bound_fraction = 0.0;
  int bound_reversals = 0;
  Eigen::MatrixXd disturbance;  // n_t × (T+1): d̂ used at step t (zero when disturbance_gain = 0)
  Eigen::MatrixXd states;       // stateSize × (T+1): column t−1 = z_{t−1} used at step t (record_states)
  double median_step_ms = 0.0, max_step_ms = 0.0;
  Warnings warnings;
  std::string summary() const;
};

// Throws InputError on inconsistent sizes. The controller's tracked outputs index the plant outputs.
ClosedLoopResult runClosedLoop(ClosedLoopPlant& plant, MpcController& mpc, const StateEstimator& estimate,
                               const ClosedLoopScenario& scenario,
                               const MpcControllerOptions& controller_options,
                               const ClosedLoopOptions& options = {});

// N_c-step open-loop prediction error of a model along a closed loop (prediction quality next to
// J_CL): from the recorded estimator state z_{t−1} at every `stride`-th step t, the model — frozen at
// ρ_{t−1}, or along the schedule — is driven by the inputs the loop actually applied (u_t, u_{t+1}, …,
// controlled and disturbance channels) and its tracked outputs ŷ_t … ŷ_{t+steps−1} are compared with
// the plant's. `model` must be a fresh predictor over the loop's input channels with horizon ≥
// steps + 1 (the last compared output needs the input after it) on the same controlled channels;
// `loop` must carry states. Throws InputError on inconsistent sizes.
struct PredictionErrorResult {
  int steps = 0, starts = 0;
  Eigen::VectorXd final_rms;    // per tracked output: RMS over starts of the error at step `steps`
  Eigen::VectorXd horizon_rms;  // per tracked output: RMS over starts and steps 1 … `steps`
};
PredictionErrorResult predictionErrorAlongLoop(PredictionModel& model, const ClosedLoopResult& loop,
                                               const Eigen::Ref<const Eigen::RowVectorXd>& rho,
                                               const std::vector<int>& tracked, int steps, int stride,
                                               bool known_schedule = false);

}  // namespace snaprom
