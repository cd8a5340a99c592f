#pragma once
// A small dataset for the fit / simulate / export CLI tests: a 5-state system whose matrices and
// trims are exactly affine in ρ (tests/lpv/lpv_test_models.h), recorded in absolute coordinates at
// 3 grid points (training + validation runs, stored trims) and along one speed sweep. A model of
// order n_z = n_x fitted by IOROM is then exact, and linear interpolation reproduces the sweep.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "core/dataset.h"
#include "io/dataset_file.h"
#include "lpv/lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom::test {

inline Trajectory recordRun(const AffineSystem& s, const Eigen::MatrixXd& rho, const Eigen::MatrixXd& u,
                            const std::string& name, RunRole role) {
  const Eigen::Index T1 = u.cols(), nx = s.A0.rows(), ny = s.C0.rows();
  Trajectory t;
  t.name = name;
  t.role = role;
  t.u = u;
  t.x.resize(nx, T1);
  t.y.resize(ny, T1);
  t.x.col(0) = s.xb0 + rho(0, 0) * s.xb1;
  for (Eigen::Index k = 0; k < T1; ++k) {
    const double r = rho(0, k);
    const Eigen::VectorXd xb = s.xb0 + r * s.xb1, ub = s.ub0 + r * s.ub1, yb = s.yb0 + r * s.yb1;
    t.y.col(k) = yb + (s.C0 + r * s.C1) * (t.x.col(k) - xb) + (s.D0 + r * s.D1) * (u.col(k) - ub);
    if (k + 1 < T1)
      t.x.col(k + 1) = xb + (s.A0 + r * s.A1) * (t.x.col(k) - xb) + (s.B0 + r * s.B1) * (u.col(k) - ub);
  }
  return t;
}

inline Eigen::MatrixXd randomInputs(int nu, int T1, unsigned seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd u(nu, T1);
  for (int k = 0; k < T1; ++k)
    for (int i = 0; i < nu; ++i) u(i, k) = nd(g);
  return u;
}

inline AffineSystem cliSystem() {
  return makeAffineSystem(5, 2, 2, 4242, /*algebraic=*/false);
}

inline void writeCliDataset(const std::string& path) {
  const AffineSystem s = cliSystem();
  Dataset d;
  d.dt = 0.01;
  d.parameter_names = {"V"};
  d.channels.inputs = {"u0", "u1"};
  d.channels.outputs = {"lift", "moment"};
  const double grid[3] = {20, 35, 50};
  for (int j = 0; j < 3; ++j) {
    GridPoint p;
    p.id = "P00" + std::to_string(j);
    p.rho = Eigen::VectorXd::Constant(1, grid[j]);
    Trim t;
    t.x = s.xb0 + grid[j] * s.xb1;
    t.u = s.ub0 + grid[j] * s.ub1;
    t.y = s.yb0 + grid[j] * s.yb1;
    p.trim = t;
    const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 200, grid[j]);
    Eigen::MatrixXd u = randomInputs(2, 200, 10 + j);
    u.colwise() += t.u;
    p.runs.push_back(recordRun(s, r, u, "train", RunRole::training));
    Eigen::MatrixXd uv(2, 150);
    for (int k = 0; k < 150; ++k) uv.col(k) = t.u + Eigen::Vector2d(std::sin(0.2 * k), std::cos(0.13 * k));
    p.runs.push_back(recordRun(s, r.leftCols(150), uv, "val_sine", RunRole::validation));
    d.points.push_back(p);
  }
  Eigen::MatrixXd rho(1, 300), u(2, 300);
  for (int k = 0; k < 300; ++k) {
    rho(0, k) = 22 + 26.0 * k / 299;
    u.col(k) = s.ub0 + rho(0, k) * s.ub1 + Eigen::Vector2d(std::sin(0.1 * k), 0.5 * std::sin(0.37 * k));
  }
  Trajectory sw = recordRun(s, rho, u, "ramp_sine", RunRole::validation);
  sw.rho = rho;
  d.sweeps.push_back(sw);
  writeDataset(d, path);
}

// Fixture of the CLI tests that start from a fitted model: the dataset above in a temporary
// directory and one `snaprom fit <fit_args>` of it. Skips when the CLI is not built.
class FittedCliModel : public ::testing::Test {
 protected:
  void fit(const std::string& fit_args) {
    if (cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
    data = (tmp / "d.h5").string();
    model = (tmp / "m.h5").string();
    writeCliDataset(data);
    const auto r = runCli("fit " + fit_args + " '" + data + "' -o '" + model + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  TempDir tmp;
  std::string data, model;
};

}  // namespace snaprom::test
