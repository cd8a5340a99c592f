// aDMDc bank prediction Θ V + ỹ_free + ȳ equals running every member in parallel step by step and
// interpolating the outputs (seed 003 Sec. 2.2) to 1e-12, frozen and along a schedule.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "mpc/bank_prediction.h"
#include "random_local_model.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(BankPrediction, EqualsParallelMembersWithInterpolatedOutputs) {
  std::mt19937_64 rng(test::testSeed());
  test::GaussianMatrices rnd(rng);
  const std::vector<double> vals = {20.0, 30.0, 40.0, 50.0};
  std::vector<LocalModel> members;
  for (int j = 0; j < 4; ++j) {
    LocalModel p = test::randomDynamics(rnd, 4, 2, 2, 0.9);
    p.ubar = 0.2 * rnd(2, 1);
    p.ybar = rnd(2, 1);
    p.zbar = Eigen::VectorXd::Zero(4);
    members.push_back(p);
  }
  PredictionOptions opt;
  opt.horizon = 8;
  opt.controlled = {0};
  BankPredictor bank(Grid::fromValues(vals), members, opt);
  const int N = opt.horizon;
  for (int mode = 0; mode < 2; ++mode) {
    Eigen::MatrixXd rho(1, N + 1);
    for (int k = 0; k <= N; ++k) rho(0, k) = mode == 0 ? 33.0 : 27.0 + 1.5 * k;
    if (mode == 0)
      bank.freeze(rho.col(0));
    else
      bank.schedule(rho);
    const Eigen::VectorXd z0 = rnd(16, 1), u_prev = rnd(2, 1), V = rnd(N, 1);
    Eigen::VectorXd yf(N * 2);
    bank.freeResponse(z0, u_prev, Eigen::MatrixXd(), yf);
    const Eigen::VectorXd y = bank.theta() * V + yf + bank.ybar();
    // Reference: absolute inputs, every member advanced, outputs interpolated with the weights at ρ_k.
    Eigen::MatrixXd u(2, N + 2);
    u.col(0) = u_prev;
    for (int k = 0; k <= N; ++k) {
      u(1, k + 1) = u_prev(1);
      const int kk = std::min(k, N - 1);
      u(0, k + 1) = V(kk) + bank.ubar()(kk);
    }
    Eigen::VectorXd z = z0, yref(N * 2), yk(2);
    for (int k = 0; k < N; ++k) {
      bank.advance(z, u.col(k), u.col(k + 1));
      bank.output(rho(0, mode == 0 ? 0 : k + 1), z, u.col(k + 1), u.col(k + 2), yk);
      for (int i = 0; i < 2; ++i)
        yref(k * 2 + i) = yk(i);  // (a 2-element segment copy trips GCC 12 -Wstringop-overread)
    }
    if (mode == 0) bank.freeze(rho.col(0));
    EXPECT_TRUE(test::matricesNear(y, yref, 1e-12, mode == 0 ? "bank frozen" : "bank schedule"));
    // Independent of BankPredictor: each member's own equations (lpv/local_model.h)
    //   z_{k+1} = F z_k + G ũ_k + L ũ_{k+1},  ŷ_k = H z_k + D ũ_k + P ũ_{k+1} + ȳ,  ũ = u − ū_j,
    // from the same stacked initial state, and the outputs blended with hand-computed linear weights
    // in V on the grid 20, 30, 40, 50 (w = distance to the other neighbour / 10).
    auto weight = [&](int j, double r) {
      const double v = vals[static_cast<std::size_t>(j)];
      return std::abs(r - v) < 10.0 ? 1.0 - std::abs(r - v) / 10.0 : 0.0;
    };
    std::vector<Eigen::VectorXd> zj(4);
    for (int j = 0; j < 4; ++j) zj[j] = z0.segment(4 * j, 4);
    Eigen::VectorXd yind = Eigen::VectorXd::Zero(N * 2);
    for (int k = 0; k < N; ++k) {
      const double r = rho(0, mode == 0 ? 0 : k + 1);
      for (int j = 0; j < 4; ++j) {
        const LocalModel& p = members[static_cast<std::size_t>(j)];
        const Eigen::VectorXd u0 = u.col(k) - p.ubar, u1 = u.col(k + 1) - p.ubar, u2 = u.col(k + 2) - p.ubar;
        Eigen::VectorXd zn = p.F * zj[j] + p.G * u0;
        if (p.L.size()) zn += p.L * u1;
        zj[j] = zn;
        Eigen::VectorXd yj = p.H * zj[j] + p.D * u1 + p.ybar;
        if (p.P.size()) yj += p.P * u2;
        for (int i = 0; i < 2; ++i) yind(k * 2 + i) += weight(j, r) * yj(i);
      }
    }
    // 1e-12: the same arithmetic in another order (members summed by hand, Θ V + free response).
    EXPECT_TRUE(test::matricesNear(y, yind, 1e-12,
                                   mode == 0 ? "bank frozen vs members" : "bank schedule vs members"));
  }
}

}  // namespace
}  // namespace snaprom
