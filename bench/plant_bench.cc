// Timing of the A3D wing plant (docs/plant.md §6): assembly, 500 structured steps, and for REF the dense
// explicit loop as the in-process baseline; then the n_x ≈ 1e4 and ≈ 1e5 stress cases with peak
// memory. Usage: bench_plant [--skip-large]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <string>

#include "solvers/wing.h"

using namespace snaprom;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Process CPU time (s): on a shared machine the per-step CPU time is steadier than the wall time.
double cpuNow() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

// Peak resident set size (MB) from /proc/self/status.
double peakRssMb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

Eigen::MatrixXd inputs(Eigen::Index n) {
  std::mt19937_64 gen(42);
  std::normal_distribution<double> N01;
  Eigen::MatrixXd U(6, n);
  const double amp[6] = {0.0175, 0.2, 0.2, 0.2, 0.035, 0.035};
  for (Eigen::Index k = 0; k < n; ++k)
    for (int i = 0; i < 6; ++i) U(i, k) = amp[i] * N01(gen);
  return U;
}

void runCase(const char* name, const WingConfig& cfg, bool dense_baseline) {
  const double t0 = now();
  const WingPlant w(cfg, 35.0);
  const double t_build = now() - t0;
  const Eigen::MatrixXd U = inputs(501);
  const double t1 = now(), c1 = cpuNow();
  // Large cases start from a random state so that every wake column is active (the step skips
  // zero entries, which would flatter a run from x_0 = 0 while the wake fills).
  const Eigen::VectorXd x0 = dense_baseline ? Eigen::VectorXd::Zero(w.nx())
                                            : Eigen::VectorXd(1e-3 * Eigen::VectorXd::Random(w.nx()));
  const Trajectory tr = w.simulate(U, x0, dense_baseline);
  const double t_sim = now() - t1, c_sim = cpuNow() - c1;
  const double mb_aw = 8.0 * static_cast<double>(w.lattice().K) * w.lattice().Kw / 1e6;
  std::printf(
      "%-8s n_x = %7ld (K = %ld, K_w = %ld, n_q = %ld): assembly %.3f s, 500 steps %.3f s "
      "(%.3f ms/step wall, %.3f ms/step CPU), A_w %.1f MB, peak RSS %.0f MB\n",
      name, static_cast<long>(w.nx()), static_cast<long>(w.lattice().K), static_cast<long>(w.lattice().Kw),
      static_cast<long>(w.layout().nq), t_build, t_sim, 1e3 * t_sim / 500.0, 1e3 * c_sim / 500.0, mb_aw,
      peakRssMb());
  for (const auto& t : w.timings()) std::printf("           %-10s %.3f s\n", t.first.c_str(), t.second);
  if (!dense_baseline) return;
  const double t2 = now();
  const LinearModel m = w.explicitOperators();
  const double t_op = now() - t2;
  const double t3 = now();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(m.nx()), xn(m.nx());
  Eigen::MatrixXd Y(6, U.cols());
  for (Eigen::Index k = 0; k < U.cols(); ++k) {
    Y.col(k) = m.C * x + m.D * U.col(k);
    if (k + 1 < U.cols()) {
      xn.noalias() = m.A * x;
      xn.noalias() += m.B * U.col(k) + m.R * U.col(k + 1);
      x.swap(xn);
    }
  }
  const double t_dense = now() - t3;
  std::printf(
      "           explicit (A,B,R) formation %.3f s; dense 500-step loop %.4f s; "
      "structured/dense time ratio %.2f; max |y_struct - y_dense| / max |y| = %.2e\n",
      t_op, t_dense, t_sim / t_dense, (tr.y - Y).cwiseAbs().maxCoeff() / Y.cwiseAbs().maxCoeff());
}

}  // namespace

int main(int argc, char** argv) {
  bool large = true;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--skip-large") == 0) large = false;

  // REF: the 16-point grid with one 500-step run each (docs/plant.md §6 target < 1 s).
  {
    const double t0 = now();
    const Eigen::MatrixXd U = inputs(501);
    for (int j = 0; j < 16; ++j) {
      const WingPlant w(WingConfig(), 20.0 + 2.0 * j);
      const Trajectory tr = w.simulate(U);
      if (!tr.y.allFinite()) std::printf("non-finite output at V = %g\n", 20.0 + 2.0 * j);
    }
    std::printf("REF grid: 16 speeds x (assembly + 500 steps) %.3f s\n", now() - t0);
  }
  runCase("REF", WingConfig(), true);
  if (!large) return 0;
  WingConfig c4;
  c4.span_panels = 32;
  c4.chord_panels = 8;
  c4.wake_rows = 148;
  c4.modes = 6;
  runCase("1e4", c4, false);
  WingConfig c5;
  c5.span_panels = 32;
  c5.chord_panels = 4;
  c5.wake_rows = 1560;
  c5.modes = 6;
  runCase("1e5", c5, false);
  return 0;
}
