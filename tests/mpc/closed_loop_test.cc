// Closed loop around a synthetic full-order LPV plant: with the plant's own (exact) model as the
// prediction model and no disturbance, the controller's one-step prediction equals the plant output
// at every step (checks the timing of the loop against the prediction, including the u_{k+1}
// feed-through); the input bounds are never left; own and Ceres backends give the same loop; a
// disturbance makes the prediction differ and J_CL grow.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/error.h"
#include "mpc/closed_loop.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Plant = linear interpolation of two LTI points (A, B, R, C, D) in ρ ∈ [20, 50]; P = 0.
struct TwoPointPlant final : ClosedLoopPlant {
  LpvModel m;  // the exact model (points carry the plant matrices; trims 0)
  Eigen::Index nx() const override { return m.nz(); }
  Eigen::Index nu() const override { return m.nu(); }
  Eigen::Index ny() const override { return m.ny(); }
  void step(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
            Eigen::Ref<Eigen::VectorXd> xn) override {
    const LocalModel p = m.at(rho);
    xn = p.F * x + p.G * uk + p.L * uk1;
  }
  void output(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
              const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
              Eigen::Ref<Eigen::VectorXd> y) override {
    const LocalModel p = m.at(rho);
    y = p.H * x + p.D * uk + p.P * uk1;
  }
};

TwoPointPlant makePlant(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  auto rnd = [&](Eigen::Index r, Eigen::Index c, double s) {
    Eigen::MatrixXd a(r, c);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = s * g(rng);
    return a;
  };
  TwoPointPlant pl;
  pl.m.dt = 0.006;
  pl.m.grid = Grid::fromValues({20.0, 50.0}, "V");
  for (int j = 0; j < 2; ++j) {
    LocalModel p;
    const Eigen::MatrixXd A = rnd(20, 20, 1.0);
    p.F = A * (0.95 / A.eigenvalues().cwiseAbs().maxCoeff());
    p.G = rnd(20, 2, 0.2);
    p.L = rnd(20, 2, 1.0);
    p.H = rnd(2, 20, 0.3);
    p.D = rnd(2, 2, 0.1);
    p.P = Eigen::MatrixXd::Zero(2, 2);
    p.zbar = Eigen::VectorXd::Zero(20);
    p.ubar = Eigen::VectorXd::Zero(2);
    p.ybar = Eigen::VectorXd::Zero(2);
    pl.m.points.push_back(p);
  }
  return pl;
}

ClosedLoopScenario scenario(Eigen::Index T, bool disturbed, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  ClosedLoopScenario sc;
  sc.rho.resize(T + 1);
  sc.inputs.setZero(2, T + 1);
  sc.reference.resize(1, T + 1);
  for (Eigen::Index t = 0; t <= T; ++t) {
    sc.rho(t) = 27.0 + 23.0 * double(t) / double(T);
    sc.reference(0, t) = t > T / 3 ? 1.0 : 0.0;
    if (disturbed) sc.inputs(0, t) = 0.3 * g(rng);
  }
  return sc;
}

MpcControllerOptions options(QpBackend b) {
  MpcControllerOptions o;
  o.prediction.horizon = 10;
  o.prediction.controlled = {1};
  o.weights = MpcWeights::scalar({0}, 1300.0, 10.0, 0.1, 1, 1);
  o.u_min = Eigen::VectorXd::Constant(1, -0.5);
  o.u_max = Eigen::VectorXd::Constant(1, 0.5);
  o.backend = b;
  return o;
}

TEST(ClosedLoop, ExactModelPredictsPlantAndBoundsHold) {
  std::mt19937_64 rng(test::testSeed());
  TwoPointPlant plant = makePlant(rng);
  auto sc = scenario(300, false, rng);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  for (bool known : {false, true}) {
    const auto opt = options(QpBackend::own);
    MpcController mpc(plant.m, opt);
    ClosedLoopOptions clo;
    clo.known_schedule = known;
    // Frozen prediction is exact only when ρ does not move; the known schedule is exact always.
    if (!known)
      sc.rho.setConstant(35.0);
    else
      sc = scenario(300, false, rng);
    const auto res = runClosedLoop(plant, mpc, identity, sc, opt, clo);
    // Step t−1 → t with M(ρ_{t−1}), output at t with M(ρ_t): as the plant.
    EXPECT_TRUE(test::matricesNear(res.predicted.rightCols(300), res.y.topRows(1).rightCols(300), 1e-9,
                                   "one-step prediction vs plant"))
        << res.summary();
    EXPECT_LE(res.max_bound_violation, 0.0);
    EXPECT_EQ(res.qp_not_solved, 0);
    EXPECT_GT(((res.u.row(1).array().abs() - 0.5).abs() < 1e-12).count(), 0) << "bounds must become active";
    EXPECT_NEAR(res.J_CL, res.J_tracking + res.J_effort + res.J_rate, 1e-9 * res.J_CL);
  }
}

TEST(ClosedLoop, OwnAndCeresBackendsGiveTheSameLoop) {
  std::mt19937_64 rng(test::testSeed() + 1);
  TwoPointPlant plant = makePlant(rng);
  const auto sc = scenario(120, true, rng);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  const auto o1 = options(QpBackend::own), o2 = options(QpBackend::ceres);
  MpcController m1(plant.m, o1), m2(plant.m, o2);
  const auto r1 = runClosedLoop(plant, m1, identity, sc, o1);
  const auto r2 = runClosedLoop(plant, m2, identity, sc, o2);
  EXPECT_TRUE(test::matricesNear(r2.u, r1.u, 1e-6, "inputs, Ceres vs own"));
  EXPECT_NEAR(r2.J_CL, r1.J_CL, 1e-6 * r1.J_CL);
  // The unmeasured disturbance makes the one-step prediction err.
  EXPECT_GT(r1.prediction_rms(0), 1e-3);
}

// Constraint activity: bound_fraction and bound_reversals count what the applied inputs show.
TEST(ClosedLoop, BoundActivityMatchesTheAppliedInputs) {
  std::mt19937_64 rng(test::testSeed() + 2);
  TwoPointPlant plant = makePlant(rng);
  const auto sc = scenario(300, true, rng);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  const auto opt = options(QpBackend::own);
  MpcController mpc(plant.m, opt);
  const auto res = runClosedLoop(plant, mpc, identity, sc, opt);
  int on = 0, reversals = 0, last = 0;
  for (Eigen::Index t = 1; t <= 300; ++t) {
    const double v = res.u(1, t);
    const int side = v <= -0.5 + 1e-9 ? -1 : (v >= 0.5 - 1e-9 ? 1 : 0);
    if (side) {
      ++on;
      reversals += last == -side;
      last = side;
    }
  }
  ASSERT_GT(on, 0) << "the scenario must reach the bounds";
  EXPECT_DOUBLE_EQ(res.bound_fraction, on / 300.0);
  EXPECT_EQ(res.bound_reversals, reversals);
}

// N_c-step prediction error along the loop: the plant's own model, driven by the applied inputs from
// the recorded states, predicts the plant to round-off along the known schedule, and the frozen-ρ
// prediction does so at constant ρ; a model with a 10 % output-gain error does not.
TEST(ClosedLoop, PredictionErrorAlongLoopIsZeroForTheExactModel) {
  std::mt19937_64 rng(test::testSeed() + 3);
  TwoPointPlant plant = makePlant(rng);
  auto sc = scenario(200, true, rng);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  const auto opt = options(QpBackend::own);
  PredictionOptions po = opt.prediction;
  po.horizon = 11;  // N_c + 1: the N_c-th output needs the input after it
  for (bool known : {true, false}) {
    if (!known) sc.rho.setConstant(41.0);
    MpcController mpc(plant.m, opt);
    ClosedLoopOptions clo;
    clo.known_schedule = known;
    clo.record_states = true;
    const auto res = runClosedLoop(plant, mpc, identity, sc, opt, clo);
    Predictor exact(plant.m, po);
    const auto pe = predictionErrorAlongLoop(exact, res, sc.rho, {0}, 10, 3, known);
    EXPECT_EQ(pe.starts, (200 - 11 - 1) / 3 + 1);
    const double scale = res.y.row(0).cwiseAbs().maxCoeff();
    // 10 steps of O(1) products: 1e-9 relative to the output range is far above round-off.
    EXPECT_LT(pe.final_rms(0), 1e-9 * scale) << (known ? "known schedule" : "frozen");
    EXPECT_LT(pe.horizon_rms(0), 1e-9 * scale);
    LpvModel off = plant.m;
    for (auto& p : off.points) p.H *= 0.9;
    Predictor wrong(off, po);
    const auto pw = predictionErrorAlongLoop(wrong, res, sc.rho, {0}, 10, 3, known);
    EXPECT_GT(pw.final_rms(0), 1e-3 * scale);
    Predictor short_model(plant.m, opt.prediction);  // horizon 10 < 10 + 1
    EXPECT_THROW(predictionErrorAlongLoop(short_model, res, sc.rho, {0}, 10, 3, known), InputError);
  }
}

// Offset-free tracking: with a 20 % output-gain error in the prediction model and no input weight,
// the loop without a disturbance state settles with an offset; with the output-disturbance state it
// settles on the reference (the offset-free property of Muske & Badgwell 2002).
TEST(ClosedLoop, DisturbanceStateRemovesTheSteadyStateOffset) {
  std::mt19937_64 rng(test::testSeed() + 4);
  TwoPointPlant plant = makePlant(rng);
  auto sc = scenario(600, false, rng);
  sc.rho.setConstant(35.0);
  LpvModel model = plant.m;
  for (auto& p : model.points) p.H *= 0.8;
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  auto opt = options(QpBackend::own);
  opt.weights = MpcWeights::scalar({0}, 1300.0, 0.0, 0.1, 1, 1);
  opt.u_min = Eigen::VectorXd::Constant(1, -1e3);
  opt.u_max = Eigen::VectorXd::Constant(1, 1e3);
  double offset[2];
  for (int with : {0, 1}) {
    MpcController mpc(model, opt);
    ClosedLoopOptions clo;
    clo.disturbance_gain = with ? 0.2 : 0.0;
    const auto res = runClosedLoop(plant, mpc, identity, sc, opt, clo);
    offset[with] = std::abs(res.y(0, 600) - sc.reference(0, 600));
    // At rest the prediction with d̂ meets the plant output: d̂ has absorbed the model's gain error.
    if (with) {
      EXPECT_NEAR(res.predicted(0, 600), res.y(0, 600), 1e-8);
    }
  }
  EXPECT_GT(offset[0], 1e-2) << "the gain error must leave an offset without the disturbance state";
  EXPECT_LT(offset[1], 1e-8) << "offset-free with the disturbance state";
  ClosedLoopOptions bad;
  bad.disturbance_gain = 1.5;
  EXPECT_THROW(bad.validate(), OptionError);
}

// d̂'s innovation from the applied inputs (ClosedLoopOptions::residual_model): with the plant's own
// model, the one-step output driven by the applied inputs along the actual ρ is the plant's output,
// so under an unmeasured disturbance and a moving ρ d̂ stays 0 (the exact-operator loop equals the one
// without d̂), while the innovation from the controller's prediction (held disturbance, frozen ρ)
// moves d̂. With a 20 % output-gain error the applied-input innovation still removes the offset.
TEST(ClosedLoop, AppliedInputInnovationIsZeroForTheExactModelAndStillOffsetFree) {
  std::mt19937_64 rng(test::testSeed() + 5);
  TwoPointPlant plant = makePlant(rng);
  const auto sc = scenario(300, true, rng);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  auto opt = options(QpBackend::own);
  PredictionOptions po = opt.prediction;
  po.horizon = 2;
  MpcController m0(plant.m, opt), m1(plant.m, opt), m2(plant.m, opt);
  const auto none = runClosedLoop(plant, m0, identity, sc, opt);
  ClosedLoopOptions clo;
  clo.disturbance_gain = 0.3;
  const auto planned = runClosedLoop(plant, m1, identity, sc, opt, clo);
  clo.residual_model = std::make_shared<Predictor>(plant.m, po);
  const auto applied = runClosedLoop(plant, m2, identity, sc, opt, clo);
  const double scale = none.y.row(0).cwiseAbs().maxCoeff();
  // One step of O(1) products: 1e-10 of the output range is far above round-off.
  EXPECT_LT(applied.disturbance.cwiseAbs().maxCoeff(), 1e-10 * scale);
  EXPECT_TRUE(test::matricesNear(applied.u, none.u, 1e-8, "applied-input d̂ vs no d̂"));
  EXPECT_GT(planned.disturbance.cwiseAbs().maxCoeff(), 1e-3 * scale) << "the disturbance must move d̂";

  auto rest = scenario(600, false, rng);
  rest.rho.setConstant(35.0);
  LpvModel model = plant.m;
  for (auto& p : model.points) p.H *= 0.8;
  opt.weights = MpcWeights::scalar({0}, 1300.0, 0.0, 0.1, 1, 1);
  opt.u_min = Eigen::VectorXd::Constant(1, -1e3);
  opt.u_max = Eigen::VectorXd::Constant(1, 1e3);
  MpcController mw(model, opt);
  ClosedLoopOptions cw;
  cw.disturbance_gain = 0.2;
  cw.residual_model = std::make_shared<Predictor>(model, po);
  const auto res = runClosedLoop(plant, mw, identity, rest, opt, cw);
  EXPECT_LT(std::abs(res.y(0, 600) - rest.reference(0, 600)), 1e-8) << "offset-free";
  PredictionOptions bad = po;
  bad.horizon = 1;
  cw.residual_model = std::make_shared<Predictor>(model, bad);
  MpcController mb(model, opt);
  EXPECT_THROW(runClosedLoop(plant, mb, identity, rest, opt, cw), InputError);
}

// A DisturbanceForecast that returns the scenario's true future gives exactly the preview loop (the
// forecast reaches the controller as the disturbance channels over the horizon); it is called once
// per step, in order.
struct TrueFuture final : DisturbanceForecast {
  const ClosedLoopScenario* sc = nullptr;
  Eigen::Index calls = 0, last_t = 0;
  void forecast(Eigen::Index t, const Eigen::Ref<const Eigen::VectorXd>& u_prev, double,
                Eigen::Ref<Eigen::MatrixXd> d) override {
    EXPECT_EQ(t, last_t + 1);
    EXPECT_DOUBLE_EQ(u_prev(0), sc->inputs(0, t - 1));
    last_t = t;
    ++calls;
    const Eigen::Index T = sc->rho.size() - 1;
    for (Eigen::Index k = 0; k < d.cols(); ++k) d.col(k) = sc->inputs.col(std::min<Eigen::Index>(t + k, T));
  }
};

TEST(ClosedLoop, ForecastHookReachesThePrediction) {
  std::mt19937_64 rng(test::testSeed() + 6);
  TwoPointPlant plant = makePlant(rng);
  const auto sc = scenario(200, true, rng);
  const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> z) { z = x; };
  const auto opt = options(QpBackend::own);
  MpcController m1(plant.m, opt), m2(plant.m, opt), m3(plant.m, opt);
  ClosedLoopOptions preview;
  preview.disturbance_preview = true;
  const auto rp = runClosedLoop(plant, m1, identity, sc, opt, preview);
  auto f = std::make_shared<TrueFuture>();
  f->sc = &sc;
  ClosedLoopOptions fo;
  fo.forecast = f;
  const auto rf = runClosedLoop(plant, m2, identity, sc, opt, fo);
  EXPECT_EQ(f->calls, 200);
  EXPECT_TRUE(test::matricesNear(rf.u, rp.u, 1e-12, "forecast hook vs preview"));
  const auto rh = runClosedLoop(plant, m3, identity, sc, opt);
  EXPECT_GT((rh.u - rp.u).cwiseAbs().maxCoeff(), 1e-6) << "hold must differ from the preview";
}

}  // namespace
}  // namespace snaprom
