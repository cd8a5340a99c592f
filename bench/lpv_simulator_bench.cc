// Time per step of the LPV simulator (lpv/lpv_simulator.h) on a ramp through a 7-point grid, linear
// interpolation as the in-process baseline and monotone cubic (pchip) as the ratio against it
// (moved here from tests/lpv/lpv_simulator_test.cc: benchmarks measure, tests check).
// Usage: bench_lpv_simulator
#include <cstdio>

#include "../tests/lpv/lpv_test_models.h"
#include "lpv/lpv_simulator.h"

using namespace snaprom;

int main() {
  for (int nz : {14, 30}) {
    const auto sys = test::makeAffineSystem(nz, 6, 3, 3);
    LpvModel m = test::gridModel(sys, {20, 25, 30, 35, 40, 45, 50});
    const int T1 = 20000;
    const Eigen::MatrixXd rho = Eigen::RowVectorXd::LinSpaced(T1, 20, 50);
    const Eigen::MatrixXd u = Eigen::MatrixXd::Random(6, T1);
    const auto r = simulate(m, rho, u, Eigen::VectorXd::Zero(nz));
    m.interpolation = Interpolation::monotone_cubic;
    const auto rc = simulate(m, rho, u, Eigen::VectorXd::Zero(nz));
    std::printf(
        "n_z = %d, n_u = 6, n_y = 3, %d steps: linear %.3g us/step (baseline), pchip %.3g us/step = %.2fx\n",
        nz, T1, r.seconds_per_step * 1e6, rc.seconds_per_step * 1e6,
        rc.seconds_per_step / r.seconds_per_step);
  }
  return 0;
}
