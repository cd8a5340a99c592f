// Own box-QP solver vs Ceres backend vs exact references: the KKT solution of the unconstrained
// problem (−H⁻¹f) and, with active bounds, the exhaustive search over all 3ⁿ active sets (the unique
// point satisfying the KKT conditions of the strictly convex problem).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "core/error.h"
#include "mpc/box_qp.h"
#include "mpc/ceres_box_qp.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// 1e-7: the agreement issue 6 asks for; the references are exact up to rounding (cond(H) ≤ 1e3 gives
// errors ~1e-13), Ceres stops at its tolerances (1e-16 on the parameter step).
constexpr double kAgree = 1e-7;

// SPD H = Q diag(λ) Qᵀ with λ log-spaced in [1, cond].
Eigen::MatrixXd randomSpd(Eigen::Index n, double cond, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd lam(n);
  for (Eigen::Index i = 0; i < n; ++i) lam(i) = std::pow(cond, n > 1 ? double(i) / double(n - 1) : 0.0);
  return Q * lam.asDiagonal() * Q.transpose();
}

Eigen::VectorXd randomVec(Eigen::Index n, double scale, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = scale * g(rng);
  return v;
}

// Exhaustive KKT search: every assignment free / lower / upper, solve the reduced system, keep the one
// that is primal feasible and dual feasible.
Eigen::VectorXd bruteForce(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::VectorXd& lb,
                           const Eigen::VectorXd& ub) {
  const int n = static_cast<int>(H.rows());
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  Eigen::VectorXd best;
  double best_obj = std::numeric_limits<double>::infinity();
  for (int code = 0; code < total; ++code) {
    std::vector<int> st(n);
    int c = code;
    for (int i = 0; i < n; ++i) st[i] = c % 3, c /= 3;  // 0 free, 1 lower, 2 upper
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    std::vector<int> fr;
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      if (st[i] == 1) x(i) = lb(i);
      if (st[i] == 2) x(i) = ub(i);
      if (st[i] != 0 && !std::isfinite(x(i))) ok = false;
      if (st[i] == 0) fr.push_back(i);
    }
    if (!ok) continue;
    if (!fr.empty()) {
      Eigen::MatrixXd Hff(fr.size(), fr.size());
      Eigen::VectorXd r(fr.size());
      for (std::size_t a = 0; a < fr.size(); ++a) {
        r(a) = -f(fr[a]);
        for (int j = 0; j < n; ++j)
          if (st[j] != 0) r(a) -= H(fr[a], j) * x(j);
        for (std::size_t b = 0; b < fr.size(); ++b) Hff(a, b) = H(fr[a], fr[b]);
      }
      const Eigen::VectorXd xf = Hff.llt().solve(r);
      for (std::size_t a = 0; a < fr.size(); ++a) x(fr[a]) = xf(a);
    }
    if ((x.array() < lb.array() - 1e-12).any() || (x.array() > ub.array() + 1e-12).any()) continue;
    const double obj = 0.5 * x.dot(H * x) + f.dot(x);
    if (obj < best_obj) best_obj = obj, best = x;  // the feasible minimum over faces = the QP optimum
  }
  return best;
}

void expectInBox(const Eigen::VectorXd& x, const Eigen::VectorXd& lb, const Eigen::VectorXd& ub) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    EXPECT_GE(x(i), lb(i)) << "entry " << i;  // exactly, no tolerance
    EXPECT_LE(x(i), ub(i)) << "entry " << i;
  }
}

TEST(BoxQp, UnconstrainedEqualsKkt) {
  std::mt19937_64 rng(test::testSeed());
  const double inf = std::numeric_limits<double>::infinity();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = 1 + trial % 12;
    const Eigen::MatrixXd H = randomSpd(n, 1e3, rng);
    const Eigen::VectorXd f = randomVec(n, 1.0, rng);
    const Eigen::VectorXd kkt = -H.llt().solve(f);
    // Unbounded, and bounded far away (inactive).
    for (double b : {inf, 1e3 * (1.0 + kkt.lpNorm<Eigen::Infinity>())}) {
      const Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -b), ub = Eigen::VectorXd::Constant(n, b);
      BoxQpSolver own(n);
      own.setHessian(H);
      own.setLinear(f);
      own.setBounds(lb, ub);
      const auto& s = own.solve();
      EXPECT_EQ(s.status, BoxQpStatus::solved) << s.summary();
      EXPECT_EQ(s.active_lower + s.active_upper, 0);
      EXPECT_TRUE(test::matricesNear(own.solution(), kkt, kAgree, "own vs KKT"));
      CeresBoxQpSolver cer(n);
      cer.setHessian(H);
      cer.setLinear(f);
      cer.setBounds(lb, ub);
      const auto& cs = cer.solve();
      EXPECT_TRUE(cs.converged) << cs.summary();
      EXPECT_TRUE(test::matricesNear(cer.solution(), kkt, kAgree, "Ceres vs KKT"));
      // Optimality of the objective value: ½xᵀHx + fᵀx = −½ fᵀH⁻¹f.
      EXPECT_NEAR(s.objective, 0.5 * f.dot(kkt), 1e-9 * (1.0 + std::abs(f.dot(kkt))));
    }
  }
}

TEST(BoxQp, ActiveBoundsAgreeWithExhaustiveKktAndCeres) {
  std::mt19937_64 rng(test::testSeed() + 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int total_active = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index n = 2 + trial % 6;  // ≤ 7: 3⁷ = 2187 faces for the exhaustive reference
    const Eigen::MatrixXd H = randomSpd(n, trial % 2 ? 1e3 : 10.0, rng);
    const Eigen::VectorXd f = randomVec(n, 5.0, rng);
    Eigen::VectorXd lb(n), ub(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      lb(i) = -0.1 - u01(rng);
      ub(i) = 0.1 + u01(rng);
      if (u01(rng) < 0.15) lb(i) = -std::numeric_limits<double>::infinity();
    }
    const Eigen::VectorXd ref = bruteForce(H, f, lb, ub);
    ASSERT_EQ(ref.size(), n);
    BoxQpSolver own(n);
    own.setHessian(H);
    own.setLinear(f);
    own.setBounds(lb, ub);
    const auto& s = own.solve();
    EXPECT_EQ(s.status, BoxQpStatus::solved) << s.summary();
    EXPECT_LE(s.kkt_residual, 1e-10 * (1.0 + f.lpNorm<Eigen::Infinity>())) << s.summary();
    total_active += s.active_lower + s.active_upper;
    expectInBox(own.solution(), lb, ub);
    EXPECT_TRUE(test::matricesNear(own.solution(), ref, kAgree, "own vs exhaustive KKT"));
    CeresBoxQpSolver cer(n);
    cer.setHessian(H);
    cer.setLinear(f);
    cer.setBounds(lb, ub);
    const auto& cs = cer.solve();
    EXPECT_TRUE(cs.converged) << cs.summary();
    expectInBox(cer.solution(), lb, ub);
    EXPECT_TRUE(test::matricesNear(cer.solution(), own.solution(), kAgree, "Ceres vs own")) << cs.summary();
  }
  EXPECT_GT(total_active, 40) << "the problems must exercise active bounds";
}

TEST(BoxQp, MpcSizedProblemsAgreeWithCeres) {
  // n = 10 (N_c = 10, one input), 30 and 60: no exhaustive reference, but own and Ceres must agree and
  // the own solution must satisfy the KKT conditions.
  std::mt19937_64 rng(test::testSeed() + 2);
  for (Eigen::Index n : {10, 30, 60}) {
    const Eigen::MatrixXd H = randomSpd(n, 1e3, rng);
    const Eigen::VectorXd f = randomVec(n, 20.0, rng);
    const Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -0.3), ub = Eigen::VectorXd::Constant(n, 0.3);
    BoxQpSolver own(n);
    own.setHessian(H);
    own.setLinear(f);
    own.setBounds(lb, ub);
    const auto& s = own.solve();
    EXPECT_EQ(s.status, BoxQpStatus::solved) << s.summary();
    EXPECT_GT(s.active_lower + s.active_upper, 0);
    expectInBox(own.solution(), lb, ub);
    CeresBoxQpSolver cer(n);
    cer.setHessian(H);
    cer.setLinear(f);
    cer.setBounds(lb, ub);
    cer.solve();
    expectInBox(cer.solution(), lb, ub);
    EXPECT_TRUE(
        test::matricesNear(cer.solution(), own.solution(), kAgree, "Ceres vs own, n=" + std::to_string(n)));
  }
}

TEST(BoxQp, WarmStartSameSolutionFewerIterations) {
  std::mt19937_64 rng(test::testSeed() + 3);
  const Eigen::Index n = 20;
  const Eigen::MatrixXd H = randomSpd(n, 100.0, rng);
  const Eigen::VectorXd f = randomVec(n, 10.0, rng);
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -0.2), ub = Eigen::VectorXd::Constant(n, 0.2);
  BoxQpSolver cold(n);
  cold.setHessian(H);
  cold.setLinear(f);
  cold.setBounds(lb, ub);
  const int cold_it = cold.solve().iterations;
  const Eigen::VectorXd x_cold = cold.solution();
  // Same problem, slightly perturbed linear term, started from the previous solution.
  const Eigen::VectorXd f2 = f + randomVec(n, 0.01, rng);
  BoxQpSolver fresh(n);
  fresh.setHessian(H);
  fresh.setLinear(f2);
  fresh.setBounds(lb, ub);
  fresh.solve();
  cold.setLinear(f2);
  cold.warmStart(x_cold);
  const auto& s = cold.solve();
  EXPECT_EQ(s.status, BoxQpStatus::solved);
  EXPECT_LT(s.iterations, cold_it);
  EXPECT_TRUE(test::matricesNear(cold.solution(), fresh.solution(), 1e-12, "warm vs cold"));
}

TEST(BoxQp, FixedVariablesAndInputErrors) {
  std::mt19937_64 rng(test::testSeed() + 4);
  const Eigen::Index n = 5;
  const Eigen::MatrixXd H = randomSpd(n, 10.0, rng);
  const Eigen::VectorXd f = randomVec(n, 3.0, rng);
  Eigen::VectorXd lb = Eigen::VectorXd::Constant(n, -1.0), ub = Eigen::VectorXd::Constant(n, 1.0);
  lb(2) = ub(2) = 0.25;  // a fixed variable
  BoxQpSolver own(n);
  own.setHessian(H);
  own.setLinear(f);
  own.setBounds(lb, ub);
  own.solve();
  EXPECT_EQ(own.solution()(2), 0.25);
  EXPECT_TRUE(test::matricesNear(own.solution(), bruteForce(H, f, lb, ub), kAgree, "fixed variable"));
  CeresBoxQpSolver cer(n);
  cer.setHessian(H);
  cer.setLinear(f);
  cer.setBounds(lb, ub);
  cer.solve();
  EXPECT_TRUE(test::matricesNear(cer.solution(), own.solution(), kAgree, "Ceres, fixed variable"));

  Eigen::MatrixXd indefinite = H;
  indefinite(0, 0) = -1.0;
  EXPECT_THROW(own.setHessian(indefinite), NumericalError);
  EXPECT_THROW(cer.setHessian(indefinite), NumericalError);
  Eigen::VectorXd bad = ub;
  bad(1) = -2.0;
  EXPECT_THROW(own.setBounds(lb, bad), InputError);
  EXPECT_THROW(own.setLinear(Eigen::VectorXd::Zero(n + 1)), InputError);
  EXPECT_THROW(BoxQpSolver(0), InputError);
  BoxQpOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(o.validate(), OptionError);
  BoxQpSolver fresh(3);
  EXPECT_THROW(fresh.solve(), InputError);
}

}  // namespace
}  // namespace snaprom
