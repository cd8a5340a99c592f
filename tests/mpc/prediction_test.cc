// The condensed prediction Θ V + ỹ_free equals step-by-step simulation of seed 003 eq. (20) — by the
// LPV simulator of lpv/ (written independently) and by a direct loop — to 1e-12, frozen and along a
// schedule, with L, P, disturbance channels and ρ-dependent trims (z̄, ū, ȳ) all non-zero.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "core/error.h"
#include "lpv/lpv_simulator.h"
#include "mpc/prediction.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Rounding of N = 10 products of O(1) matrices: 1e-12 relative leaves a factor ~100 over eps·N·n_z.
constexpr double kExact = 1e-12;

LpvModel randomModel(std::mt19937_64& rng, Eigen::Index nz = 5, Eigen::Index nu = 3, Eigen::Index ny = 2) {
  std::normal_distribution<double> g;
  auto rnd = [&](Eigen::Index r, Eigen::Index c, double s) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = s * g(rng);
    return m;
  };
  LpvModel m;
  m.method = "test";
  m.dt = 0.006;
  m.grid = Grid::fromValues({20.0, 30.0, 45.0}, "V");
  for (int j = 0; j < 3; ++j) {
    LocalModel p;
    Eigen::MatrixXd F = rnd(nz, nz, 1.0);
    F *= 0.9 / F.eigenvalues().cwiseAbs().maxCoeff();
    p.F = F;
    p.G = rnd(nz, nu, 1.0);
    p.L = rnd(nz, nu, 1.0);
    p.H = rnd(ny, nz, 1.0);
    p.D = rnd(ny, nu, 1.0);
    p.P = rnd(ny, nu, 1.0);
    p.zbar = rnd(nz, 1, 1.0);
    p.ubar = rnd(nu, 1, 0.5);
    p.ybar = rnd(ny, 1, 1.0);
    m.points.push_back(p);
  }
  return m;
}

// Direct loop of eq. (20) with the conventions of mpc/prediction.h; u has columns u_{−1}, u_0 … u_N.
Eigen::VectorXd directLoop(const Predictor& pr, const Eigen::VectorXd& z_prev, const Eigen::MatrixXd& u) {
  const int N = pr.horizon();
  Eigen::VectorXd y(N * pr.ny()), z = z_prev, zn(z.size());
  for (int k = 0; k < N; ++k) {
    Predictor::step(pr.model(k - 1), pr.model(k), z, u.col(k), u.col(k + 1), zn);
    z = zn;
    const LocalModel& m = pr.model(k);
    y.segment(k * pr.ny(), pr.ny()) = m.H * z + m.D * (u.col(k + 1) - m.ubar) + m.P * (u.col(k + 2) - m.ubar);
  }
  return y;
}

struct Case {
  Eigen::VectorXd z_prev, u_prev, V;
  Eigen::MatrixXd d, u;  // d: n_u × (N+1); u: absolute inputs, columns u_{−1}, u_0 … u_N
};

Case randomCase(const Predictor& pr, std::mt19937_64& rng, TailInput tail) {
  std::normal_distribution<double> g;
  const int N = pr.horizon();
  Case c;
  c.z_prev = Eigen::VectorXd::NullaryExpr(pr.nz(), [&] { return g(rng); });
  c.u_prev = Eigen::VectorXd::NullaryExpr(pr.nu(), [&] { return g(rng); });
  c.V = Eigen::VectorXd::NullaryExpr(N * pr.nc(), [&] { return g(rng); });
  c.d = Eigen::MatrixXd::NullaryExpr(pr.nu(), N + 1, [&] { return g(rng); });
  c.u.resize(pr.nu(), N + 2);
  c.u.col(0) = c.u_prev;
  for (int k = 0; k <= N; ++k) {
    c.u.col(k + 1) = c.d.col(k);
    for (Eigen::Index j = 0; j < pr.nc(); ++j) {
      const int ch = pr.controlled()[static_cast<std::size_t>(j)];
      const int kk = std::min(k, N - 1);
      const double ubar = pr.model(kk).ubar(ch);
      c.u(ch, k + 1) = (k < N || tail == TailInput::hold) ? c.V(kk * pr.nc() + j) + ubar : ubar;
    }
  }
  return c;
}

Eigen::VectorXd condensed(Predictor& pr, const Case& c) {
  Eigen::VectorXd yf(pr.horizon() * pr.ny());
  pr.freeResponse(c.z_prev, c.u_prev, c.d, yf);
  return pr.theta() * c.V + yf;
}

TEST(Prediction, FrozenEqualsDirectLoopAndLpvSimulator) {
  std::mt19937_64 rng(test::testSeed());
  const LpvModel model = randomModel(rng);
  PredictionOptions opt;
  opt.horizon = 10;
  opt.controlled = {0, 2};
  Predictor pr(model, opt);
  pr.freeze(27.0);
  const Case c = randomCase(pr, rng, TailInput::hold);
  const Eigen::VectorXd y = condensed(pr, c);
  EXPECT_TRUE(test::matricesNear(y, directLoop(pr, c.z_prev, c.u), kExact, "condensed vs direct loop"));
  // LPV simulator: initial state z_{−1}, inputs u_{−1} … u_N.
  const auto sim = simulateFrozen(model, Eigen::VectorXd::Constant(1, 27.0), c.u, c.z_prev);
  Eigen::VectorXd ysim(y.size());
  for (int k = 0; k < opt.horizon; ++k) ysim.segment(k * 2, 2) = sim.y.col(k + 1);
  EXPECT_TRUE(test::matricesNear(y + pr.ybar(), ysim, kExact, "condensed + ȳ vs lpv simulateFrozen"));
}

TEST(Prediction, ScheduleEqualsLpvSimulatorIncludingTrimOffsets) {
  std::mt19937_64 rng(test::testSeed() + 1);
  const LpvModel model = randomModel(rng);
  PredictionOptions opt;
  opt.horizon = 10;
  opt.controlled = {1};
  Predictor pr(model, opt);
  Eigen::MatrixXd rho(1, opt.horizon + 1);
  for (int i = 0; i <= opt.horizon; ++i) rho(0, i) = 24.0 + 1.7 * i;  // crosses the grid point 30
  pr.schedule(rho);
  const Case c = randomCase(pr, rng, TailInput::hold);
  const Eigen::VectorXd y = condensed(pr, c);
  EXPECT_TRUE(test::matricesNear(y, directLoop(pr, c.z_prev, c.u), kExact, "condensed vs direct loop"));
  Eigen::MatrixXd rho_sim(1, opt.horizon + 2);
  rho_sim << rho, rho(0, opt.horizon);  // ρ_N only sets the trim the state would move to after y_{N−1}
  const auto sim = simulate(model, rho_sim, c.u, c.z_prev);
  Eigen::VectorXd ysim(y.size());
  for (int k = 0; k < opt.horizon; ++k) ysim.segment(k * 2, 2) = sim.y.col(k + 1);
  EXPECT_TRUE(test::matricesNear(y + pr.ybar(), ysim, kExact, "schedule: condensed + ȳ vs lpv simulate"));
  // The trim terms matter: dropping z̄(ρ_k) − z̄(ρ_{k+1}) (a frozen model per step) changes y.
  EXPECT_GT((pr.ybar().segment(0, 2) - pr.ybar().segment(18, 2)).norm(), 1e-3);
}

TEST(Prediction, TrimTailAndBlockStructure) {
  std::mt19937_64 rng(test::testSeed() + 2);
  const LpvModel model = randomModel(rng);
  PredictionOptions opt;
  opt.horizon = 6;
  opt.tail = TailInput::trim;
  Predictor pr(model, opt);  // all channels controlled
  pr.freeze(33.0);
  const Case c = randomCase(pr, rng, TailInput::trim);
  EXPECT_TRUE(test::matricesNear(condensed(pr, c), directLoop(pr, c.z_prev, c.u), kExact, "trim tail"));
  // Markov-parameter structure: ∂ỹ_k/∂ũ_{k+1} = P, ∂ỹ_k/∂ũ_k = D + H L, ∂ỹ_k/∂ũ_{k−1} = H(F L + G).
  const LocalModel& m = pr.model(0);
  const Eigen::Index ny = pr.ny(), nu = pr.nu();
  const auto& T = pr.theta();
  EXPECT_TRUE(test::matricesNear(T.block(2 * ny, 3 * nu, ny, nu), m.P, kExact, "Θ(2,3) = P"));
  EXPECT_TRUE(
      test::matricesNear(T.block(2 * ny, 2 * nu, ny, nu), m.D + m.H * m.L, kExact, "Θ(2,2) = D + HL"));
  EXPECT_TRUE(test::matricesNear(T.block(2 * ny, 1 * nu, ny, nu), m.H * (m.F * m.L + m.G), kExact,
                                 "Θ(2,1) = H(FL + G)"));
  EXPECT_TRUE(
      test::matricesNearAbs(T.block(0, 2 * nu, ny, nu), Eigen::MatrixXd::Zero(ny, nu), 0.0, "causality"));
}

// freeze() builds Θ from the Markov blocks of the one frozen model (block Toeplitz) and keeps it when
// ρ repeats; schedule() runs the general recursion. With a constant schedule both must agree, also
// after freezing at another ρ in between (the cached Θ is not stale) and over a long horizon.
TEST(Prediction, FrozenToeplitzThetaEqualsConstantSchedule) {
  std::mt19937_64 rng(test::testSeed() + 4);
  const LpvModel model = randomModel(rng, 6, 3, 2);
  for (TailInput tail : {TailInput::hold, TailInput::trim}) {
    PredictionOptions opt;
    opt.horizon = 40;
    opt.controlled = {2, 0};
    opt.tail = tail;
    Predictor frozen(model, opt), sched(model, opt);
    frozen.freeze(41.0);
    frozen.freeze(27.0);
    frozen.freeze(27.0);  // cached
    sched.schedule(Eigen::MatrixXd::Constant(1, opt.horizon + 1, 27.0));
    // 40 products of O(1) matrices with spectral radius 0.9: the same 1e-12 relative bound.
    EXPECT_TRUE(test::matricesNear(frozen.theta(), sched.theta(), kExact, "frozen Θ vs constant schedule"));
    EXPECT_TRUE(test::matricesNear(frozen.ybar(), sched.ybar(), kExact, "ȳ"));
    frozen.freeze(41.0);
    sched.schedule(Eigen::MatrixXd::Constant(1, opt.horizon + 1, 41.0));
    EXPECT_TRUE(test::matricesNear(frozen.theta(), sched.theta(), kExact, "after re-freezing"));
  }
}

TEST(Prediction, RejectsBadOptions) {
  std::mt19937_64 rng(test::testSeed() + 3);
  const LpvModel model = randomModel(rng);
  PredictionOptions opt;
  opt.controlled = {3};
  EXPECT_THROW(Predictor(model, opt), OptionError);
  opt.controlled = {0, 0};
  EXPECT_THROW(Predictor(model, opt), OptionError);
  opt.controlled = {};
  opt.horizon = 0;
  EXPECT_THROW(Predictor(model, opt), OptionError);
  Predictor pr(model, {});
  EXPECT_THROW(pr.freeze(60.0), InputError);  // outside the grid, model policy error
  Eigen::VectorXd yf(3);
  EXPECT_THROW(pr.freeResponse(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(3), Eigen::MatrixXd(), yf),
               InputError);
}

}  // namespace
}  // namespace snaprom
