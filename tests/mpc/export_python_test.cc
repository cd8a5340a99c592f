// The model file (lpv/model_file.h) as an export for other MPC tools: the documented Python example
// libsrc/mpc/examples/predict_from_model_file.py (h5py + numpy) reproduces our condensed prediction
// Θ V + ỹ_free + ȳ to 1e-10. Skips when /usr/bin/python3 with h5py is not available.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "lpv/model_file.h"
#include "mpc/prediction.h"
#include "random_local_model.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

TEST(ExportPython, ExampleReproducesOurPrediction) {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with h5py and numpy not available";
  std::mt19937_64 rng(test::testSeed());
  test::GaussianMatrices rnd(rng);
  LpvModel model;
  model.method = "test";
  model.dt = 0.006;
  model.grid = Grid::fromValues({20.0, 30.0, 40.0}, "V");
  for (int j = 0; j < 3; ++j) {
    LocalModel p = test::randomDynamics(rnd, 5, 2, 3, 0.9);
    p.zbar = rnd(5, 1);
    p.ubar = 0.1 * rnd(2, 1);
    p.ybar = rnd(3, 1);
    model.points.push_back(p);
  }
  test::TempDir dir;
  const std::string file = (dir / "model.h5").string();
  writeModelFile(model, file);
  const LpvModel back = readModelFile(file);

  PredictionOptions opt;
  opt.horizon = 6;  // all channels controlled
  Predictor pr(back, opt);
  pr.freeze(33.0);
  const Eigen::VectorXd z_prev = rnd(5, 1), u_prev = rnd(2, 1), V = rnd(12, 1);
  Eigen::VectorXd yf(18);
  pr.freeResponse(z_prev, u_prev, Eigen::MatrixXd(), yf);
  const Eigen::VectorXd ours = pr.theta() * V + yf + pr.ybar();

  nlohmann::json c;
  c["rho"] = 33.0;
  c["z_prev"] = std::vector<double>(z_prev.data(), z_prev.data() + 5);
  c["u_prev"] = std::vector<double>(u_prev.data(), u_prev.data() + 2);
  c["u"] = nlohmann::json::array();
  for (int k = 0; k < 6; ++k)
    c["u"].push_back({V(2 * k) + pr.ubar()(2 * k), V(2 * k + 1) + pr.ubar()(2 * k + 1)});
  std::ofstream(dir / "case.json") << c.dump();
  const std::string script = (test::sourceDir() / "libsrc/mpc/examples/predict_from_model_file.py").string();
  const std::string out = run("/usr/bin/python3 " + script + " " + file + " " + (dir / "case.json").string());
  ASSERT_FALSE(out.empty()) << "the example printed nothing";
  const auto y = nlohmann::json::parse(out).at("y");
  ASSERT_EQ(y.size(), 6u);
  Eigen::VectorXd theirs(18);
  for (int k = 0; k < 6; ++k)
    for (int o = 0; o < 3; ++o) theirs(3 * k + o) = y[k][o].get<double>();
  // 1e-10: the same arithmetic in numpy (different summation order), O(1) values.
  EXPECT_TRUE(test::matricesNear(theirs, ours, 1e-10, "Python example vs condensed prediction"));
}

}  // namespace
}  // namespace snaprom
