// The per-step path of the own box-QP solver (setHessian, setLinear, setBounds, warmStart, solve)
// performs no heap allocation: a replaced global operator new counts every allocation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "mpc/box_qp.h"
#include "mpc/mpc_controller.h"
#include "random_local_model.h"
#include "support/test_support.h"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace snaprom {
namespace {

TEST(BoxQpAlloc, PerStepPathDoesNotAllocate) {
  std::mt19937_64 rng(test::testSeed());
  std::normal_distribution<double> g;
  const Eigen::Index n = 10;
  Eigen::MatrixXd A(n, n);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  const Eigen::MatrixXd H = A * A.transpose() + Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd f(n), lb = Eigen::VectorXd::Constant(n, -0.2), ub = Eigen::VectorXd::Constant(n, 0.2);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  BoxQpSolver qp(n);  // setup: allocates
  long active = 0;
  const long before = g_allocations.load();
  for (int step = 0; step < 50; ++step) {
    for (Eigen::Index i = 0; i < n; ++i) f(i) = 5.0 * g(rng);
    qp.setHessian(H);
    qp.setLinear(f);
    qp.setBounds(lb, ub);
    qp.warmStart(x0);
    const auto& s = qp.solve();
    active += s.active_lower + s.active_upper;
    x0 = qp.solution();  // same-size assignment: no allocation
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0) << "heap allocations in 50 MPC-like steps";
  EXPECT_GT(active, 0) << "the steps must exercise active bounds";
}

TEST(MpcControllerAlloc, OwnBackendStepDoesNotAllocate) {
  // n_z = 14, one controlled input of two, N_c = 10, ρ moving every step (re-interpolation, new Θ).
  std::mt19937_64 rng(test::testSeed() + 1);
  test::GaussianMatrices rnd(rng);
  LpvModel model;
  model.dt = 0.006;
  model.grid = Grid::fromValues({20.0, 30.0, 40.0, 50.0}, "V");
  for (int j = 0; j < 4; ++j) {
    LocalModel p = test::randomDynamics(rnd, 14, 2, 2, 0.9);
    p.zbar = rnd(14, 1);
    p.ubar = Eigen::VectorXd::Zero(2);
    p.ybar = rnd(2, 1);
    model.points.push_back(p);
  }
  MpcControllerOptions opt;
  opt.prediction.controlled = {1};
  opt.weights = MpcWeights::scalar({0}, 1300.0, 10.0, 0.1, 1, 1);
  opt.u_min = Eigen::VectorXd::Constant(1, -0.1);
  opt.u_max = Eigen::VectorXd::Constant(1, 0.1);
  MpcController mpc(model, opt);
  Eigen::MatrixXd rho(1, 1), d;
  Eigen::VectorXd z = rnd(14, 1), u_prev = Eigen::VectorXd::Zero(2), r = rnd(10, 1), u0(1);
  rho(0, 0) = 27.0;
  mpc.step(rho, z, u_prev, d, r, u0);  // first call may size lazily-allocated internals
  const long before = g_allocations.load();
  for (int step = 0; step < 50; ++step) {
    rho(0, 0) = 27.0 + 0.4 * step;
    mpc.step(rho, z, u_prev, d, r, u0);
    u_prev(1) = u0(0);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "heap allocations in 50 MPC steps";
}

}  // namespace
}  // namespace snaprom
