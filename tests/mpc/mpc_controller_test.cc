// Condensed cost of seed 003 eq. (23) vs its direct sum over a step-by-step simulation; the MPC step
// with the own solver vs the Ceres backend (1e-7) and vs the unconstrained KKT point; bounds hold.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "mpc/mpc_controller.h"
#include "random_local_model.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

LpvModel randomModel(std::mt19937_64& rng) {
  test::GaussianMatrices rnd(rng);
  LpvModel m;
  m.dt = 0.006;
  m.grid = Grid::fromValues({20.0, 35.0, 50.0}, "V");
  for (int j = 0; j < 3; ++j) {
    LocalModel p = test::randomDynamics(rnd, 6, 2, 3, 0.95);
    p.zbar = rnd(6, 1);
    p.ubar = 0.1 * rnd(2, 1);
    p.ybar = rnd(3, 1);
    m.points.push_back(p);
  }
  return m;
}

// Direct eq. (23): simulate step by step with the predictor's local models, sum the three terms.
double directCost(const Predictor& pr, const MpcWeights& w, const Eigen::VectorXd& z_prev,
                  const Eigen::VectorXd& u_prev, const Eigen::VectorXd& V, const Eigen::VectorXd& r_abs) {
  const int N = pr.horizon();
  const Eigen::Index nc = pr.nc();
  auto uAbs = [&](int k) {
    Eigen::VectorXd u = u_prev;  // disturbance channels held
    if (k < 0) return u;
    const int kk = std::min(k, N - 1);
    for (Eigen::Index c = 0; c < nc; ++c)
      u(pr.controlled()[c]) = V(kk * nc + c) + pr.model(kk).ubar(pr.controlled()[c]);
    return u;
  };
  Eigen::VectorXd z = z_prev, zn(z.size());
  Eigen::VectorXd uprev_dev(nc);
  for (Eigen::Index c = 0; c < nc; ++c)
    uprev_dev(c) = u_prev(pr.controlled()[c]) - pr.model(-1).ubar(pr.controlled()[c]);
  double J = 0.0;
  for (int k = 0; k < N; ++k) {
    Predictor::step(pr.model(k - 1), pr.model(k), z, uAbs(k - 1), uAbs(k), zn);
    z = zn;
    const LocalModel& m = pr.model(k);
    const Eigen::VectorXd y = m.ybar + m.H * z + m.D * (uAbs(k) - m.ubar) + m.P * (uAbs(k + 1) - m.ubar);
    Eigen::VectorXd e(w.outputs.size());
    for (std::size_t o = 0; o < w.outputs.size(); ++o) e(o) = y(w.outputs[o]) - r_abs(k * e.size() + o);
    const Eigen::VectorXd v = V.segment(k * nc, nc);
    const Eigen::VectorXd dv = v - (k == 0 ? uprev_dev : Eigen::VectorXd(V.segment((k - 1) * nc, nc)));
    J += e.dot(w.N * e) + v.dot(w.M * v) + dv.dot(w.M_delta * dv);
  }
  return J;
}

struct Fixture {
  std::mt19937_64 rng{test::testSeed()};
  LpvModel model = randomModel(rng);
  MpcControllerOptions opt;
  Eigen::VectorXd z_prev, u_prev, r;
  Fixture() {
    std::normal_distribution<double> g;
    opt.prediction.horizon = 10;
    opt.prediction.controlled = {1};
    opt.weights = MpcWeights::scalar({0, 2}, 1300.0, 10.0, 0.1, 2, 1);
    opt.weights.N(0, 1) = opt.weights.N(1, 0) = 200.0;  // a non-diagonal N
    z_prev = Eigen::VectorXd::NullaryExpr(6, [&] { return g(rng); });
    u_prev = Eigen::VectorXd::NullaryExpr(2, [&] { return 0.3 * g(rng); });
    r = Eigen::VectorXd::NullaryExpr(20, [&] { return g(rng); });
  }
};

TEST(MpcCost, CondensedEqualsDirectSumOfEq23) {
  Fixture fx;
  std::normal_distribution<double> g;
  Predictor pr(fx.model, fx.opt.prediction);
  Eigen::MatrixXd rho(1, 11);
  for (int i = 0; i <= 10; ++i) rho(0, i) = 30.0 + 0.9 * i;
  pr.schedule(rho);
  MpcCost cost(pr, fx.opt.weights);
  cost.updateHessian();
  Eigen::VectorXd yf(30), rdev(20), uprev_dev(1);
  pr.freeResponse(fx.z_prev, fx.u_prev, Eigen::MatrixXd(), yf);
  for (int k = 0; k < 10; ++k)
    for (int o = 0; o < 2; ++o)
      rdev(k * 2 + o) = fx.r(k * 2 + o) - pr.ybar()(k * 3 + fx.opt.weights.outputs[o]);
  uprev_dev(0) = fx.u_prev(1) - pr.ubarPrev()(0);
  cost.updateLinear(yf, rdev, uprev_dev);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd V = Eigen::VectorXd::NullaryExpr(10, [&] { return g(fx.rng); });
    const double direct = directCost(pr, fx.opt.weights, fx.z_prev, fx.u_prev, V, fx.r);
    // 1e-10 relative: J is a sum of ~30 squares of O(1e2) terms computed in two orders.
    EXPECT_NEAR(cost.evaluate(V), direct, 1e-10 * std::abs(direct));
  }
}

TEST(MpcController, OwnEqualsCeresAndKktAndRespectsBounds) {
  Fixture fx;
  Eigen::MatrixXd rho(1, 1);
  rho(0, 0) = 41.0;
  // Unconstrained: plan = −H⁻¹f.
  {
    MpcController c(fx.model, fx.opt);
    Eigen::VectorXd u0(1);
    c.step(rho, fx.z_prev, fx.u_prev, Eigen::MatrixXd(), fx.r, u0);
    const Eigen::VectorXd kkt = -c.cost().hessian().llt().solve(c.cost().linear());
    EXPECT_TRUE(test::matricesNear(c.plan(), kkt, 1e-9, "unconstrained plan vs KKT"));
    EXPECT_NEAR(u0(0), kkt(0) + c.predictor().ubar()(0), 1e-12);
  }
  // Tight bounds: own vs Ceres.
  fx.opt.u_min = Eigen::VectorXd::Constant(1, -0.05);
  fx.opt.u_max = Eigen::VectorXd::Constant(1, 0.05);
  MpcController own(fx.model, fx.opt);
  auto copt = fx.opt;
  copt.backend = QpBackend::ceres;
  MpcController cer(fx.model, copt);
  Eigen::VectorXd u_own(1), u_cer(1), u_prev = fx.u_prev;
  int active = 0;
  for (int step = 0; step < 5; ++step) {
    rho(0, 0) = 41.0 + step;
    const auto& si = own.step(rho, fx.z_prev, u_prev, Eigen::MatrixXd(), fx.r, u_own);
    EXPECT_TRUE(si.qp_solved);
    EXPECT_TRUE(cer.step(rho, fx.z_prev, u_prev, Eigen::MatrixXd(), fx.r, u_cer).qp_solved);
    EXPECT_TRUE(test::matricesNear(cer.plan(), own.plan(), 1e-7, "Ceres vs own plan"));
    const Eigen::VectorXd abs_plan = own.plan() + own.predictor().ubar();
    EXPECT_LE(abs_plan.maxCoeff(), 0.05 + 1e-15);  // bounds on ũ = u − ū(ρ): u within [u_min, u_max]
    EXPECT_GE(abs_plan.minCoeff(), -0.05 - 1e-15);
    active += int(((abs_plan.array().abs() - 0.05).abs() < 1e-12).count());
    u_prev(1) = u_own(0);
  }
  EXPECT_GT(active, 0) << "bounds must be active in this test";
}

}  // namespace
}  // namespace snaprom
