// `snaprom reduce` end to end: a dataset holding continuous-time linear models at three grid points is
// reduced by each method; the written model file reproduces the library result (transfer functions,
// basis invariant); a dataset without models is refused with exit code 2.
#include <gtest/gtest.h>

#include <random>

#include "io/dataset_file.h"
#include "lpv/model_file.h"
#include "mor/oblique_projection.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Dataset gridDataset(bool with_models) {
  Dataset d;
  d.dt = 0.0;
  d.parameter_names = {"V"};
  std::mt19937_64 gen(test::testSeed() + 11);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd B(6, 2), C(2, 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 2; ++j) {
      B(i, j) = nd(gen);
      C(j, i) = nd(gen);
    }
  for (int k = 0; k < 3; ++k) {
    GridPoint p;
    p.id = "P00" + std::to_string(k);
    p.rho = Eigen::VectorXd::Constant(1, 20.0 + 5.0 * k);
    if (with_models) {
      LinearModel m;
      m.A = Eigen::MatrixXd::Zero(6, 6);
      for (int j = 0; j < 3; ++j) {
        const double w = 1.0 + 2.0 * j + 0.1 * k, z = 0.1;
        m.A.block(2 * j, 2 * j, 2, 2) << -z * w, w, -w, -z * w;
      }
      m.B = B;
      m.C = C;
      m.D = Eigen::MatrixXd::Zero(2, 2);
      p.model = m;
    }
    Trajectory t;
    t.name = "train";
    t.u = Eigen::MatrixXd::Zero(2, 3);
    t.y = Eigen::MatrixXd::Zero(2, 3);
    t.x = Eigen::MatrixXd::Zero(6, 3);
    p.runs.push_back(t);
    d.points.push_back(p);
  }
  return d;
}

TEST(ReduceCli, ObliqueModalAlignWriteModels) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const Dataset d = gridDataset(true);
  writeDataset(d, (tmp / "d.h5").string());
  {
    const auto r = test::runCli("reduce --method oblique --order 3 d.h5 -o m.h5 --report rep", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const LpvModel m = readModelFile((tmp / "m.h5").string());
    EXPECT_EQ(m.nz(), 3);
    EXPECT_EQ(m.points.size(), 3u);
    std::vector<StateSpace> full;
    for (const auto& p : d.points) full.push_back(fromLinearModel(*p.model, 0.0));
    ObliqueProjectionOptions o;
    o.order = 3;
    const ObliqueProjectionResult lib = obliqueProjection(full, d.grid(), o);
    for (int k = 0; k < 3; ++k) {
      FrequencyResponse a(fromLocalModel(m.points[k], 0.0)), b(fromLocalModel(lib.reduced.points[k], 0.0));
      EXPECT_LT((a.at(1.1) - b.at(1.1)).norm(), 1e-10 * b.at(1.1).norm());
    }
    EXPECT_TRUE(std::filesystem::exists(tmp / "rep" / "nu_gap.csv"));
    EXPECT_TRUE(std::filesystem::exists(tmp / "rep" / "poles.csv"));
  }
  {
    const auto r = test::runCli("reduce --method modal --band 0:4 d.h5 -o mm.h5", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(readModelFile((tmp / "mm.h5").string()).nz(), 4);  // the 1 and 3 rad/s pairs
  }
  {
    const auto r = test::runCli("reduce --method align --modes 2 d.h5 -o ma.h5", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(readModelFile((tmp / "ma.h5").string()).nz(), 4);
  }
}

TEST(ReduceCli, DatasetWithoutModelsIsRefused) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  writeDataset(gridDataset(false), (tmp / "d.h5").string());
  const auto r = test::runCli("reduce --method oblique --order 2 d.h5 -o m.h5", tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("model"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "m.h5"));
}

}  // namespace
}  // namespace snaprom
