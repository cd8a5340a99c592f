// Time per MPC step (docs/design.md §12, issue 6): n_z = 14, N_c = 10, one controlled input (F_s of the six
// plant inputs), lift output tracked, ρ moving every step (re-interpolation + new Θ + QP), bounds
// active part of the time. Own active-set QP (the default) vs the Ceres backend, and the aDMDc bank
// (16 members of n_z = 14 advanced every step, two of them predicted) for comparison. The sample time
// of the plant is 6 ms. Usage: bench_mpc [steps]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "mpc/bank_prediction.h"
#include "mpc/mpc_controller.h"

using namespace snaprom;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<LocalModel> randomPoints(int ng, Eigen::Index nz, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  auto rnd = [&](Eigen::Index r, Eigen::Index c, double s) {
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = s * g(rng);
    return m;
  };
  std::vector<LocalModel> pts;
  for (int j = 0; j < ng; ++j) {
    LocalModel p;
    const Eigen::MatrixXd F = rnd(nz, nz, 1.0);
    p.F = F * (0.97 / F.eigenvalues().cwiseAbs().maxCoeff());
    p.G = rnd(nz, 6, 0.1);
    p.L = rnd(nz, 6, 1.0);
    p.H = rnd(5, nz, 0.1);
    p.D = rnd(5, 6, 0.01);
    p.P = Eigen::MatrixXd::Zero(5, 6);
    p.zbar = rnd(nz, 1, 0.1);
    p.ubar = Eigen::VectorXd::Zero(6);
    p.ybar = rnd(5, 1, 0.1);
    pts.push_back(p);
  }
  return pts;
}

MpcControllerOptions options(QpBackend b) {
  MpcControllerOptions o;
  o.prediction.horizon = 10;
  o.prediction.controlled = {4};
  o.weights = MpcWeights::scalar({1}, 1300.0, 10.0, 0.1, 1, 1);
  o.u_min = Eigen::VectorXd::Constant(1, -3.0);
  o.u_max = Eigen::VectorXd::Constant(1, 3.0);
  o.backend = b;
  return o;
}

struct Stat {
  double mean_ms = 0, median_ms = 0, p99_ms = 0;
  double active = 0;
};

// Closed-loop-like sequence: the reference is a square wave, so bounds become active, and the model
// state follows the model's own prediction (no plant needed for timing).
template <class Step>
Stat run(int steps, Step&& stepFn) {
  Stat s;
  std::vector<double> t(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    const double t0 = now();
    s.active += stepFn(k);
    t[static_cast<std::size_t>(k)] = (now() - t0) * 1e3;
    s.mean_ms += t[static_cast<std::size_t>(k)];
  }
  std::sort(t.begin(), t.end());
  s.median_ms = t[t.size() / 2];
  s.p99_ms = t[t.size() * 99 / 100];
  s.mean_ms /= steps;
  s.active /= steps;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 4000;
  std::mt19937_64 rng(7);
  const Eigen::Index nz = 14;
  const int ng = 16;
  std::vector<double> speeds;
  for (int j = 0; j < ng; ++j) speeds.push_back(20.0 + 2.0 * j);
  LpvModel model;
  model.method = "bench";
  model.dt = 0.006;
  model.grid = Grid::fromValues(speeds, "V");
  model.points = randomPoints(ng, nz, rng);
  const auto bank_members = randomPoints(ng, nz, rng);

  double amp = 0.2;
  auto reference = [&](int k, int N) {
    Eigen::VectorXd r(N);
    for (int i = 0; i < N; ++i) r(i) = ((k + i) / 200) % 2 ? amp : -amp;
    return r;
  };
  auto speed = [](int k) { return 27.0 + 23.0 * (0.5 - 0.5 * std::cos(1e-3 * k)); };

  auto lpvRun = [&](QpBackend b, int n) {
    MpcController mpc(model, options(b));
    Eigen::MatrixXd rho(1, 1), d;
    Eigen::VectorXd z = Eigen::VectorXd::Zero(nz), zn(nz), u = Eigen::VectorXd::Zero(6), un = u, u0(1);
    return run(n, [&](int k) {
      rho(0, 0) = speed(k);
      const auto& info = mpc.step(rho, z, u, d, reference(k, 10), u0);
      un(4) = u0(0);
      const auto& pr = static_cast<const Predictor&>(mpc.predictor());
      Predictor::step(pr.model(-1), pr.model(0), z, u, un, zn);
      z = zn;
      u = un;
      (void)info;
      return std::abs(std::abs(u0(0)) - 3.0) < 1e-12 ? 1.0 : 0.0;
    });
  };
  auto bankRun = [&](int n) {
    auto bp = std::make_unique<BankPredictor>(model.grid, bank_members, options(QpBackend::own).prediction);
    BankPredictor* bank = bp.get();
    MpcController mpc(std::move(bp), options(QpBackend::own));
    Eigen::MatrixXd rho(1, 1), d;
    Eigen::VectorXd z = Eigen::VectorXd::Zero(nz * ng), u = Eigen::VectorXd::Zero(6), un = u, u0(1);
    return run(n, [&](int k) {
      rho(0, 0) = speed(k);
      mpc.step(rho, z, u, d, reference(k, 10), u0);
      un(4) = u0(0);
      bank->advance(z, u, un);  // every member, every sample
      u = un;
      return std::abs(std::abs(u0(0)) - 3.0) < 1e-12 ? 1.0 : 0.0;
    });
  };

  // Reference amplitude so that the |F_s| ≤ 3 bound is active in part of the steps.
  for (double a : {0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
    amp = a;
    if (lpvRun(QpBackend::own, 400).active > 0.1) break;
  }
  const Stat own = lpvRun(QpBackend::own, steps);
  const Stat cer = lpvRun(QpBackend::ceres, std::max(200, steps / 10));
  const Stat bnk = bankRun(steps);
  std::printf("MPC step, n_z = %ld, N_c = 10, n_u = 6 (1 controlled), 16 grid points, %d steps\n", long(nz),
              steps);
  std::printf("  %-34s %9s %9s %9s %12s\n", "case", "median ms", "mean ms", "p99 ms", "u at bound");
  auto row = [](const char* name, const Stat& s) {
    std::printf("  %-34s %9.4f %9.4f %9.4f %11.0f%%\n", name, s.median_ms, s.mean_ms, s.p99_ms,
                100 * s.active);
  };
  row("LPV model, own active-set QP", own);
  row("LPV model, Ceres backend", cer);
  row("aDMDc bank (16 members), own QP", bnk);
  std::printf(
      "ratios (medians): Ceres / own = %.1f, aDMDc bank / LPV own = %.2f, own step / 6 ms sample = %.4f\n",
      cer.median_ms / own.median_ms, bnk.median_ms / own.median_ms, own.median_ms / 6.0);
  return 0;
}
