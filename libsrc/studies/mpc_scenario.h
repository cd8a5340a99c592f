#pragma once
// The closed-loop MPC scenario of seed 003 Sec. 4.4 on the built-in wing, shared by `snaprom mpc`
// (one model) and `snaprom mpc --study` (the Fig. 9 study). Scenario:
//  * speed schedule: 27 m/s for 1 s, 1 − cos ramp to 50 m/s over [1, 4] s, 50 m/s to the end (6 s);
//    the plant is the linear interpolation in V of the exact plants at 20, 22, …, 50 m/s;
//  * disturbances on α: a 1 − cos gust of 0.5 s and 1° peak starting at 4.5 s (at the top speed) plus
//    Dryden vertical turbulence (σ = 0.1 m/s, L = 10 m, at 50 m/s, seeded) divided by V; unmeasured;
//  * only the symmetric morphing input F_s is controlled; normalised input F_s,n = F_s / s_F with
//    s_F = 3 mm / (c (1 − ξ_h)) rad (1 unit = 3 mm trailing-edge displacement, the seed's ±3 ↔ ±9 mm),
//    |F_s,n| ≤ 3; the weights M, MΔ act on the normalised input;
//  * tracked output: δC_L (lift) or η1 (first bending amplitude), normalised by y_s = |static gain of
//    the exact plant at 27 m/s from F_s| · 3 s_F (1 = the output change of F_s,n = 3), so that the
//    seed's weights act on O(1) quantities; reference: smooth (1 − cos, 0.3 s) steps to +0.5, −0.5,
//    +0.25 (normalised) at 0.5, 2.5 and 4 s (times scale with the duration);
//  * tuning (MpcTuning): the preset "seed" is seed 003's (N_c = 10, lift N = 1300, bending
//    N = 13000, M = 10, MΔ = 0.1, no disturbance state); the preset "default" is chosen from the
//    plant's time scales so that the exact-operator MPC is the best of the family (see
//    MpcTuning::wellPosed and libsrc/mpc/README.md).
// The ROM state is the projection of the plant state (lpv initialReducedState: W(ρ)ᵀ(x − x̄) or
// V⁺(x − x̄)); aDMDc bank members use Û_jᵀ(x − x̄_j); the reference MPC uses the plant's exact
// operators (n_z = n_x, z = x).
#include <Eigen/Dense>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lpv/lpv_model.h"
#include "mpc/closed_loop.h"
#include "rom/admdc.h"
#include "solvers/frozen_plant.h"

namespace snaprom {

// The V-interpolated full-order plant: Σ_j w_j(V) step_j (all plants are linear, same state layout).
class InterpolatedWing final : public ClosedLoopPlant {
 public:
  // wing: WingConfig keys (empty: REF); speeds ascending (default 20, 22, …, 50 m/s).
  explicit InterpolatedWing(const nlohmann::json& wing, std::vector<double> speeds = defaultSpeeds());
  static std::vector<double> defaultSpeeds();
  Eigen::Index nx() const override { return plants_[0]->nx(); }
  Eigen::Index nu() const override { return plants_[0]->nu(); }
  Eigen::Index ny() const override { return plants_[0]->ny(); }
  double dt() const { return plants_[0]->dt(); }
  void step(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
            Eigen::Ref<Eigen::VectorXd> xn) override;
  void output(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
              const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
              Eigen::Ref<Eigen::VectorXd> y) override;
  const nlohmann::json& wingConfig() const { return wing_; }
  // Exact operators at every plant speed as an LpvModel (n_z = n_x, zero trims, clamp).
  LpvModel exactModel() const;

 private:
  std::pair<std::size_t, double> bracket(double v) const;
  nlohmann::json wing_;
  std::vector<double> speeds_;
  std::vector<std::unique_ptr<FrozenPlant>> plants_;
  Eigen::VectorXd xa_;
};

// What the controller assumes for gust + turbulence (the α channel) over the horizon: its last value
// held (seed 003), the conditional mean of the Dryden model the turbulence comes from
// (signals/dryden_predictor.h, fed with the measured α_{t−1}·V_{t−1}), or the true future (preview).
enum class DisturbanceModel { hold, dryden, preview };
const char* toString(DisturbanceModel m);
DisturbanceModel disturbanceModelFromString(const std::string& s);  // OptionError otherwise

namespace signals {
struct DrydenOptions;
class DrydenPredictor;
}  // namespace signals

// DisturbanceModel::dryden for the closed loop: the Kalman predictor of the Dryden filter fed with the
// measured gust velocity α_{t−1}·V_{t−1} of channel `channel`; α̂_{t+k} = ŵ_{t+k} / V_{t−1}.
class DrydenAlphaForecast final : public DisturbanceForecast {
 public:
  DrydenAlphaForecast(const signals::DrydenOptions& filter, int channel);
  ~DrydenAlphaForecast() override;
  void forecast(Eigen::Index t, const Eigen::Ref<const Eigen::VectorXd>& u_prev, double rho_prev,
                Eigen::Ref<Eigen::MatrixXd> d) override;

 private:
  std::unique_ptr<signals::DrydenPredictor> predictor_;
  int channel_;
  Eigen::RowVectorXd w_;
};

// Horizon, weights (on the normalised output and input) and disturbance handling of the MPC.
struct MpcTuning {
  int horizon = 10;                        // N_c
  double output_weight_lift = 1300.0;      // N, lift case
  double output_weight_bending = 13000.0;  // N, bending case
  double input_weight = 10.0;              // M on ũ (absolute input deviation)
  double rate_weight = 0.1;                // MΔ on Δũ
  double disturbance_gain = 0.0;           // output-disturbance state (ClosedLoopOptions); 0: none
  // d̂'s innovation from the model driven by the applied inputs (ClosedLoopOptions::residual_model:
  // zero for the exact operators) instead of the controller's own prediction.
  bool applied_residual = false;
  DisturbanceModel disturbance = DisturbanceModel::hold;  // forecast of gust + turbulence
  bool known_schedule = false;                            // predict along the known speed schedule
  // Seed 003 Sec. 4.4: N_c = 10, N = 1300 / 13000, M = 10, MΔ = 0.1 (the preset "seed").
  static MpcTuning seed();
  // The preset "default" (see the definition for the reasoning from the plant's time scales).
  static MpcTuning wellPosed();
  static std::string wellPosedRationale();  // why (for the study report)
  // "seed" or "default"; OptionError otherwise.
  static MpcTuning preset(const std::string& name);
  void validate() const;
};

struct MpcScenarioOptions {
  std::string case_name = "lift";  // lift or bending
  double duration = 6.0;           // s (≥ 1)
  double turbulence_sigma = 0.1;   // Dryden RMS gust velocity (m/s); 0: none
  unsigned long seed = 1;          // turbulence seed
  std::string preset = "default";  // tuning preset: default or seed (MpcTuning::preset)
  // Overrides of the preset (unset: the preset's value).
  std::optional<int> horizon;
  std::optional<double> output_weight;  // N of the case
  std::optional<double> input_weight, rate_weight, disturbance_gain;
  std::optional<bool> applied_residual, known_schedule;
  std::optional<DisturbanceModel> disturbance;
  std::string backend = "own";  // own or ceres
  // The preset with the overrides applied (output weight: the lift one is used for both cases when
  // output_weight is set).
  MpcTuning tuning() const;
  void validate() const;
};

struct MpcCase {
  MpcScenarioOptions options;
  bool lift = true;
  int fs = 4, tracked = 1;      // controlled input (F_s) and tracked output (CL or eta1)
  double s_F = 0.0, amp = 0.0;  // input unit (rad) and output unit of the normalisation
  double N_weight = 1300.0;
  MpcTuning tuning;  // resolved (preset + overrides)
  Eigen::RowVectorXd t;
  ClosedLoopScenario scenario;
  MpcControllerOptions controller;
  ClosedLoopOptions loop;
};

MpcCase makeMpcCase(const MpcScenarioOptions& options, const InterpolatedWing& plant);

// Diagnostics of one closed loop beside ClosedLoopResult.
struct MpcRunExtras {
  double estimate_ms = 0.0;          // median wall time of the state estimator per step
  PredictionErrorResult prediction;  // N_c-step prediction error along the loop (when asked)
};

// Closed loops of one case. `extras` (optional) receives the estimator time and, when
// `prediction_stride` > 0, the N_c-step prediction error of the model along the loop from every
// prediction_stride-th step (mpc/closed_loop.h predictionErrorAlongLoop).
ClosedLoopResult runLpvLoop(InterpolatedWing& plant, const LpvModel& model, const MpcCase& c,
                            MpcRunExtras* extras = nullptr, int prediction_stride = 0);
ClosedLoopResult runBankLoop(InterpolatedWing& plant, const AdmdcBank& bank, const MpcCase& c,
                             MpcRunExtras* extras = nullptr, int prediction_stride = 0);
ClosedLoopResult runExactLoop(InterpolatedWing& plant, const LpvModel& exact, const MpcCase& c,
                              MpcRunExtras* extras = nullptr, int prediction_stride = 0);

// J_CL and its parts, RMS, step times of one run as JSON (normalised units, see above).
nlohmann::json loopJson(const ClosedLoopResult& r);

}  // namespace snaprom
