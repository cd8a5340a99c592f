#include "studies/mpc_scenario.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "lpv/lpv_simulator.h"
#include "mpc/bank_prediction.h"
#include "signals/dryden.h"
#include "signals/dryden_predictor.h"
#include "signals/gust.h"
#include "solvers/wing_config.h"

namespace snaprom {

std::vector<double> InterpolatedWing::defaultSpeeds() {
  std::vector<double> s;
  for (int j = 0; j < 16; ++j) s.push_back(20.0 + 2.0 * j);
  return s;
}

InterpolatedWing::InterpolatedWing(const nlohmann::json& wing, std::vector<double> speeds)
    : wing_(wing), speeds_(std::move(speeds)) {
  if (speeds_.size() < 2) throw InputError("InterpolatedWing: needs at least two speeds");
  for (double v : speeds_) plants_.push_back(makeWingPlant(wing_, v));
  xa_.setZero(nx());
}

std::pair<std::size_t, double> InterpolatedWing::bracket(double v) const {
  v = std::clamp(v, speeds_.front(), speeds_.back());
  std::size_t i = 0;
  while (i + 2 < speeds_.size() && v > speeds_[i + 1]) ++i;
  return {i, (v - speeds_[i]) / (speeds_[i + 1] - speeds_[i])};
}

void InterpolatedWing::step(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::VectorXd>& uk,
                            const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> xn) {
  const auto [i, t] = bracket(rho);
  plants_[i]->step(x, uk, uk1, xn);
  if (t > 0.0) {
    plants_[i + 1]->step(x, uk, uk1, xa_);
    xn = (1.0 - t) * xn + t * xa_;
  }
}

void InterpolatedWing::output(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& uk,
                              const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> y) {
  const auto [i, t] = bracket(rho);
  y = plants_[i]->output(x, uk, uk1);
  if (t > 0.0) y = (1.0 - t) * y + t * plants_[i + 1]->output(x, uk, uk1);
}

LpvModel InterpolatedWing::exactModel() const {
  LpvModel m;
  m.method = "exact";
  m.dt = dt();
  m.grid = Grid::fromValues(speeds_, "V");
  m.out_of_grid = OutOfGrid::clamp;
  for (const auto& p : plants_) {
    const PlantMatrices op = p->explicitOperators();
    LocalModel lm;
    lm.F = op.A;
    lm.G = op.B;
    lm.L = op.R;
    lm.H = op.C;
    lm.D = op.D;
    lm.P = op.P.size() ? op.P : Eigen::MatrixXd::Zero(op.C.rows(), op.B.cols());
    lm.zbar = Eigen::VectorXd::Zero(op.A.rows());
    lm.ubar = Eigen::VectorXd::Zero(op.B.cols());
    lm.ybar = Eigen::VectorXd::Zero(op.C.rows());
    m.points.push_back(lm);
  }
  return m;
}

const char* toString(DisturbanceModel m) {
  switch (m) {
    case DisturbanceModel::dryden:
      return "dryden";
    case DisturbanceModel::preview:
      return "preview";
    default:
      return "hold";
  }
}

DisturbanceModel disturbanceModelFromString(const std::string& s) {
  if (s == "hold") return DisturbanceModel::hold;
  if (s == "dryden") return DisturbanceModel::dryden;
  if (s == "preview") return DisturbanceModel::preview;
  throw OptionError("disturbance", s, "expected hold, dryden or preview");
}

// The α channel's forecast from the Dryden model: the turbulence is generated as a gust velocity w at
// the filter speed and enters as w / V, so the measured α_{t−1}·V_{t−1} feeds the Kalman predictor and
// α̂_{t+k} = ŵ_{t+k} / V_{t−1} (frozen, as the prediction). The gust is not in the model: the
// predictor treats it as turbulence. Other non-controlled channels are held.
DrydenAlphaForecast::DrydenAlphaForecast(const signals::DrydenOptions& filter, int channel)
    : predictor_(std::make_unique<signals::DrydenPredictor>(filter)), channel_(channel) {}

DrydenAlphaForecast::~DrydenAlphaForecast() = default;

void DrydenAlphaForecast::forecast(Eigen::Index t, const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                                   double rho_prev, Eigen::Ref<Eigen::MatrixXd> d) {
  if (t == 1) predictor_->reset();
  predictor_->update(u_prev(channel_) * rho_prev);
  w_.resize(d.cols());
  predictor_->forecast(w_);
  for (Eigen::Index k = 0; k < d.cols(); ++k) {
    d.col(k) = u_prev;
    d(channel_, k) = w_(k) / rho_prev;
  }
}

MpcTuning MpcTuning::seed() {
  return MpcTuning{};
}

std::string MpcTuning::wellPosedRationale() {
  return "Why this default: dt = 6 ms; the first bending mode rings at about 10 Hz (0.1 s, 17 samples) with "
         "ζ ≈ 0.07, a decay time 1/(ζω) ≈ 0.23 s, and the wake keeps the shed circulation for M_w·dt = 0.18 "
         "s. "
         "The seed's N_c = 10 (60 ms) sees less than one bending period, so the plan ignores the rebound it "
         "causes and the exact-operator MPC falls into a bang-bang limit cycle in bending; N_c = 100 (0.6 s) "
         "covers several periods, the wake memory and about 2.5 decay times. The seed's M on the absolute "
         "input trades the reference against the input needed to hold it (a steady-state offset): the "
         "default penalises only the increments (MΔ, which keeps the QP Hessian positive definite). With "
         "MΔ = 1 or 10 the exact-operator loop at 50 m/s sustains or grows a 15 Hz oscillation (the "
         "torsion-like least-damped root) in bending even without turbulence; MΔ = 100 keeps it damped. An "
         "output-disturbance state (gain 0.1 per sample, about 60 ms) removes the offset a model's static "
         "error leaves; its innovation is the model's one-step error with the inputs actually applied "
         "(including the measured α), so it absorbs model error only and stays exactly 0 for the exact "
         "operators (fed with the controller's own prediction error it integrated the unpredictable "
         "turbulence into a held output offset, which cost the exact-operator MPC 4 % of J_CL in lift). "
         "Over the horizon α is forecast by the conditional mean of the Dryden model the turbulence comes "
         "from (L/V = 0.2 s correlation time), fed with the measured α·V, instead of holding its last "
         "value for 0.6 s; the 1 − cos gust is not in that model.";
}

MpcTuning MpcTuning::wellPosed() {
  // Reasoning from the plant's time scales: wellPosedRationale().
  MpcTuning t;
  t.horizon = 100;
  t.output_weight_lift = 1300.0;
  t.output_weight_bending = 13000.0;
  t.input_weight = 0.0;
  t.rate_weight = 100.0;
  t.disturbance_gain = 0.1;
  t.applied_residual = true;
  t.disturbance = DisturbanceModel::dryden;
  return t;
}

MpcTuning MpcTuning::preset(const std::string& name) {
  if (name == "seed") return seed();
  if (name == "default") return wellPosed();
  throw OptionError("MpcScenarioOptions::preset", name, "expected default or seed");
}

void MpcTuning::validate() const {
  if (horizon < 1) throw OptionError("horizon", std::to_string(horizon), "must be at least 1");
  if (!(output_weight_lift > 0.0))
    throw OptionError("output-weight", std::to_string(output_weight_lift), "must be > 0");
  if (!(output_weight_bending > 0.0))
    throw OptionError("output-weight", std::to_string(output_weight_bending), "must be > 0");
  if (!(input_weight >= 0.0)) throw OptionError("input-weight", std::to_string(input_weight), "must be >= 0");
  if (!(rate_weight >= 0.0)) throw OptionError("rate-weight", std::to_string(rate_weight), "must be >= 0");
  if (!(input_weight > 0.0 || rate_weight > 0.0))
    throw OptionError("input-weight", std::to_string(input_weight),
                      "input weight and rate weight are both 0: the QP Hessian would be singular");
  if (!(disturbance_gain >= 0.0 && disturbance_gain <= 1.0))
    throw OptionError("disturbance-gain", std::to_string(disturbance_gain), "must lie in [0, 1]");
}

MpcTuning MpcScenarioOptions::tuning() const {
  MpcTuning t = MpcTuning::preset(preset);
  if (horizon) t.horizon = *horizon;
  if (output_weight) t.output_weight_lift = t.output_weight_bending = *output_weight;
  if (input_weight) t.input_weight = *input_weight;
  if (rate_weight) t.rate_weight = *rate_weight;
  if (disturbance_gain) t.disturbance_gain = *disturbance_gain;
  if (applied_residual) t.applied_residual = *applied_residual;
  if (disturbance) t.disturbance = *disturbance;
  if (known_schedule) t.known_schedule = *known_schedule;
  return t;
}

void MpcScenarioOptions::validate() const {
  if (case_name != "lift" && case_name != "bending")
    throw OptionError("case", case_name, "expected lift or bending");
  if (!(duration >= 1.0)) throw OptionError("duration", std::to_string(duration), "must be at least 1 s");
  if (!(turbulence_sigma >= 0.0))
    throw OptionError("turbulence-sigma", std::to_string(turbulence_sigma), "must be >= 0");
  tuning().validate();
  qpBackendFromString(backend);
}

namespace {

double smoothStep(double t, double t0, double width) {
  if (t <= t0) return 0.0;
  if (t >= t0 + width) return 1.0;
  return 0.5 - 0.5 * std::cos(M_PI * (t - t0) / width);
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Wraps an estimator to collect its wall times; returns the median through `median_ms`.
struct TimedEstimator {
  StateEstimator inner;
  std::vector<double> ms;
  StateEstimator fn() {
    return [this](double rho, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> z) {
      const auto t0 = std::chrono::steady_clock::now();
      inner(rho, x, z);
      ms.push_back(msSince(t0));
    };
  }
  void report(MpcRunExtras* extras) {
    if (!extras || ms.empty()) return;
    std::sort(ms.begin(), ms.end());
    extras->estimate_ms = ms[ms.size() / 2];
  }
};

ClosedLoopOptions loopOptions(const MpcCase& c, int prediction_stride,
                              std::shared_ptr<PredictionModel> residual_model = nullptr) {
  ClosedLoopOptions o = c.loop;
  o.record_states = prediction_stride > 0;
  if (c.tuning.applied_residual && c.tuning.disturbance_gain > 0.0)
    o.residual_model = std::move(residual_model);
  return o;
}

// The one-step model of d̂'s innovation (ClosedLoopOptions::residual_model): horizon 2.
PredictionOptions residualPrediction(const MpcCase& c) {
  PredictionOptions po = c.controller.prediction;
  po.horizon = 2;
  return po;
}

// The prediction options of the N_c-step error evaluation: one step longer than the controller's.
PredictionOptions evaluationPrediction(const MpcCase& c) {
  PredictionOptions po = c.controller.prediction;
  po.horizon += 1;
  return po;
}

void predictionError(PredictionModel& evaluator, ClosedLoopResult& r, const MpcCase& c, int stride,
                     MpcRunExtras* extras) {
  if (stride <= 0) return;
  if (extras)
    extras->prediction =
        predictionErrorAlongLoop(evaluator, r, c.scenario.rho, {c.tracked}, c.controller.prediction.horizon,
                                 stride, c.loop.known_schedule);
  r.states.resize(0, 0);  // n_z × T per run: not kept
}

}  // namespace

MpcCase makeMpcCase(const MpcScenarioOptions& options, const InterpolatedWing& plant) {
  options.validate();
  MpcCase c;
  c.options = options;
  c.lift = options.case_name == "lift";
  c.tracked = c.lift ? 1 : 0;
  const WingConfig wc = WingConfig::fromJson(plant.wingConfig());
  const double dt = plant.dt();
  const Eigen::Index T = static_cast<Eigen::Index>(std::round(options.duration / dt));
  c.s_F = 0.003 / (wc.chord * (1.0 - wc.hinge));
  ClosedLoopScenario& sc = c.scenario;
  sc.rho.resize(T + 1);
  sc.inputs.setZero(plant.nu(), T + 1);
  sc.reference.resize(1, T + 1);
  signals::OneMinusCosineGustOptions go;
  go.samples = static_cast<int>(T + 1);
  go.dt = dt;
  go.amplitude = M_PI / 180.0;
  go.start = 4.5 * options.duration / 6.0;
  go.duration = 0.5;
  const Eigen::RowVectorXd gust = signals::oneMinusCosineGust(go);
  signals::DrydenOptions dry;
  dry.samples = static_cast<int>(T + 1);
  dry.dt = dt;
  dry.speed = 50.0;
  dry.sigma = options.turbulence_sigma;
  dry.seed = options.seed;
  const Eigen::RowVectorXd turb =
      options.turbulence_sigma > 0 ? signals::dryden(dry) : Eigen::RowVectorXd::Zero(T + 1);
  {
    // Static gain of the tracked output to F_s at 27 m/s from the exact operators (reference size).
    const PlantMatrices op = makeWingPlant(plant.wingConfig(), 27.0)->explicitOperators();
    const Eigen::Index n = op.A.rows();
    const Eigen::VectorXd xs =
        (Eigen::MatrixXd::Identity(n, n) - op.A).partialPivLu().solve(op.B.col(c.fs) + op.R.col(c.fs));
    const double gain = (op.C.row(c.tracked) * xs)(0) + op.D(c.tracked, c.fs);
    c.amp = 3.0 * c.s_F * std::abs(gain);
  }
  const double sc6 = options.duration / 6.0;
  c.t = Eigen::RowVectorXd::LinSpaced(T + 1, 0.0, T * dt);
  for (Eigen::Index k = 0; k <= T; ++k) {
    const double t = k * dt;
    sc.rho(k) = 27.0 + 23.0 * smoothStep(t, 1.0 * sc6, 3.0 * sc6);
    sc.inputs(0, k) = gust(k) + turb(k) / sc.rho(k);
    sc.reference(0, k) = c.amp * (0.5 * smoothStep(t, 0.5 * sc6, 0.3) - 1.0 * smoothStep(t, 2.5 * sc6, 0.3) +
                                  0.75 * smoothStep(t, 4.0 * sc6, 0.3));
  }
  MpcControllerOptions& opt = c.controller;
  c.tuning = options.tuning();
  opt.prediction.horizon = c.tuning.horizon;
  opt.prediction.controlled = {c.fs};
  c.N_weight = c.lift ? c.tuning.output_weight_lift : c.tuning.output_weight_bending;
  // Weights on normalised output (÷ y_s = amp) and input (÷ s_F), applied in model units.
  opt.weights =
      MpcWeights::scalar({c.tracked}, c.N_weight / (c.amp * c.amp), c.tuning.input_weight / (c.s_F * c.s_F),
                         c.tuning.rate_weight / (c.s_F * c.s_F), 1, 1);
  opt.u_min = Eigen::VectorXd::Constant(1, -3.0 * c.s_F);
  opt.u_max = Eigen::VectorXd::Constant(1, 3.0 * c.s_F);
  opt.backend = qpBackendFromString(options.backend);
  c.loop.known_schedule = c.tuning.known_schedule;
  c.loop.disturbance_gain = c.tuning.disturbance_gain;
  c.loop.disturbance_preview = c.tuning.disturbance == DisturbanceModel::preview;
  if (c.tuning.disturbance == DisturbanceModel::dryden) {
    signals::DrydenOptions fo = dry;
    fo.sigma = 1.0;  // the conditional mean does not depend on σ (also forecast the gust with σ = 0)
    c.loop.forecast = std::make_shared<DrydenAlphaForecast>(fo, 0);
  }
  return c;
}

ClosedLoopResult runLpvLoop(InterpolatedWing& plant, const LpvModel& model, const MpcCase& c,
                            MpcRunExtras* extras, int prediction_stride) {
  if (!model.hasBasis())
    throw InputError(model.method + " model: the MPC needs the model basis to project the plant state");
  if (model.V.rows() != plant.nx() || model.nu() != plant.nu())
    throw InputError(model.method + " model: " + std::to_string(model.V.rows()) + " states / " +
                     std::to_string(model.nu()) + " inputs, the wing has n_x = " +
                     std::to_string(plant.nx()) + ", n_u = " + std::to_string(plant.nu()));
  if (std::abs(model.dt - plant.dt()) > 1e-9 * plant.dt())
    throw InputError(model.method + " model: sample time " + std::to_string(model.dt) + " s, the wing has " +
                     std::to_string(plant.dt()) + " s");
  LpvModel m = model;
  m.out_of_grid = OutOfGrid::clamp;
  MpcController mpc(m, c.controller);
  TimedEstimator est{
      [&m](double rho, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> z) {
        z = initialReducedState(m, Eigen::VectorXd::Constant(1, rho), x);
      },
      {}};
  ClosedLoopResult r =
      runClosedLoop(plant, mpc, est.fn(), c.scenario, c.controller,
                    loopOptions(c, prediction_stride, std::make_shared<Predictor>(m, residualPrediction(c))));
  est.report(extras);
  if (prediction_stride > 0) {
    Predictor evaluator(m, evaluationPrediction(c));
    predictionError(evaluator, r, c, prediction_stride, extras);
  }
  return r;
}

ClosedLoopResult runBankLoop(InterpolatedWing& plant, const AdmdcBank& bank, const MpcCase& c,
                             MpcRunExtras* extras, int prediction_stride) {
  if (bank.members.empty()) throw InputError("aDMDc bank: no members");
  std::vector<LocalModel> members;
  for (std::size_t j = 0; j < bank.members.size(); ++j) {
    const DmdcLocal& mem = bank.members[j];
    if (mem.Uhat.rows() != plant.nx() || mem.Uhat.cols() != mem.model.nz())
      throw InputError("aDMDc bank member " + std::to_string(j) + ": basis Uhat is " +
                       std::to_string(mem.Uhat.rows()) + " × " + std::to_string(mem.Uhat.cols()) +
                       ", expected n_x × n_z = " + std::to_string(plant.nx()) + " × " +
                       std::to_string(mem.model.nz()) + " (fit without --no-basis)");
    members.push_back(mem.model);
  }
  const Eigen::Index nz = bank.members.front().model.nz();
  auto pred = std::make_unique<BankPredictor>(bank.grid, members, c.controller.prediction, OutOfGrid::clamp);
  MpcController mpc(std::move(pred), c.controller);
  // Member states z_j = Û_jᵀ(x − x̄_j) (POD bases are orthonormal).
  TimedEstimator est{
      [&bank, nz](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> z) {
        for (std::size_t j = 0; j < bank.members.size(); ++j) {
          const DmdcLocal& mem = bank.members[j];
          auto zj = z.segment(static_cast<Eigen::Index>(j) * nz, nz);
          zj.noalias() = mem.Uhat.transpose() * x;
          if (mem.model.xbar.size() == x.size()) zj.noalias() -= mem.Uhat.transpose() * mem.model.xbar;
        }
      },
      {}};
  ClosedLoopResult r = runClosedLoop(
      plant, mpc, est.fn(), c.scenario, c.controller,
      loopOptions(
          c, prediction_stride,
          std::make_shared<BankPredictor>(bank.grid, members, residualPrediction(c), OutOfGrid::clamp)));
  est.report(extras);
  if (prediction_stride > 0) {
    BankPredictor evaluator(bank.grid, members, evaluationPrediction(c), OutOfGrid::clamp);
    predictionError(evaluator, r, c, prediction_stride, extras);
  }
  return r;
}

ClosedLoopResult runExactLoop(InterpolatedWing& plant, const LpvModel& exact, const MpcCase& c,
                              MpcRunExtras* extras, int prediction_stride) {
  MpcController mx(exact, c.controller);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  ClosedLoopResult r = runClosedLoop(
      plant, mx, identity, c.scenario, c.controller,
      loopOptions(c, prediction_stride, std::make_shared<Predictor>(exact, residualPrediction(c))));
  if (prediction_stride > 0) {
    Predictor evaluator(exact, evaluationPrediction(c));
    predictionError(evaluator, r, c, prediction_stride, extras);
  }
  return r;
}

nlohmann::json loopJson(const ClosedLoopResult& r) {
  return {{"J_CL", r.J_CL},
          {"J_tracking", r.J_tracking},
          {"J_effort", r.J_effort},
          {"J_rate", r.J_rate},
          {"tracking_rms", r.tracking_rms(0)},
          {"prediction_rms", r.prediction_rms(0)},
          {"median_step_ms", r.median_step_ms},
          {"max_step_ms", r.max_step_ms},
          {"max_bound_violation", r.max_bound_violation},
          {"bound_fraction", r.bound_fraction},
          {"bound_reversals", r.bound_reversals},
          {"qp_not_solved", r.qp_not_solved}};
}

}  // namespace snaprom
