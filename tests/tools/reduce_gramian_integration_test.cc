// `snaprom reduce --method oblique --gramian runs` (seed 002 eq. (7): empirical Gramian factors from the
// dataset's impulse and initial-state runs) is the projection `fit --method bmd` builds on the same
// factors (seed 003 Algorithm 1 lines 1–18, rom/bmd.h): on the typical-section plant data set the fixed
// basis V and every test space W_k agree, compared through the basis-invariant projectors V Vᵀ and
// V W_kᵀ. And the absolute order rule trace(Σ₂²) < ε (seed 002 Sec. III-D) picks the order a
// direct count of the Hankel singular values gives.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gramian/dataset_gramians.h"
#include "io/dataset_file.h"
#include "io/snapshot_conventions.h"
#include "lpv/model_file.h"
#include "rom/bmd.h"
#include "rom/rom_common.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(ReduceGramianCli, ObliqueOnEmpiricalGramiansEqualsTheBmdProjection) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const std::string recipe = (test::sourceDir() / "datasets/standard/typical_section.json").string();
  auto r = test::runCli("--config " + recipe + " plant generate -o d.h5", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("plant export-linear d.h5", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const int nz = 6;
  r = test::runCli(
      "--json reduce --method oblique --gramian runs --order " + std::to_string(nz) + " d.h5 -o m.h5",
      tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("gramian"), "runs") << r.out;
  const LpvModel m = readModelFile((tmp / "m.h5").string());

  // The same factors, independently: the dataset's Gramians as `fit --method bmd` builds them.
  ReadOptions ro;
  ro.sweeps = false;
  const Dataset ds = readDataset((tmp / "d.h5").string(), ro);
  const RomData data = RomData::fromDataset(ds, snapshotOptionsFromAttributes(ds), RunRole::training);
  DatasetGramianOptions go;
  go.source = GramianSource::runs;
  const DatasetGramians g = gramiansForDataset(ds, data.points, go);
  BmdOptions bo;
  bo.hsv_weighting = true;  // reduce's default (eq. 25)
  const BmdProjection p = bmdProjection(g.points, nz, bo);
  ASSERT_EQ(m.V.rows(), p.V.rows());
  ASSERT_EQ(m.V.cols(), nz);
  ASSERT_EQ(m.points.size(), p.W.size());
  // Round-off of two SVD pipelines (BDCSVD vs the cached leading SVD) on well-separated singular
  // values: 1e-9 relative to the projector norms (‖VVᵀ‖_F = √n_z) leaves room for gaps of 1e-6.
  const double tol = 1e-9;
  const Eigen::MatrixXd Pm = m.V * m.V.transpose(), Pb = p.V * p.V.transpose();
  EXPECT_LT((Pm - Pb).norm(), tol * Pb.norm());
  for (std::size_t k = 0; k < p.W.size(); ++k) {
    const Eigen::MatrixXd Om = m.V * m.points[k].W.transpose(), Ob = p.V * p.W[k].transpose();
    EXPECT_LT((Om - Ob).norm(), tol * Ob.norm()) << "point " << k;
  }
  // Absolute order rule: the smallest r with Σ_{i>r} σ_i² < ε at every point.
  const double eps = 1e-8;
  r = test::runCli(
      "--json reduce --method oblique --gramian runs --epsilon-absolute --epsilon 1e-8 d.h5 -o a.h5",
      tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Eigen::Index want = 0;
  for (const auto& gp : g.points) {
    Eigen::Index rk = 0;
    double tail = gp.hsv.squaredNorm();
    while (rk < gp.hsv.size() && !(tail < eps)) tail -= gp.hsv(rk) * gp.hsv(rk), ++rk;
    want = std::max(want, rk);
  }
  EXPECT_EQ(nlohmann::json::parse(r.out).at("n_z").get<Eigen::Index>(), want) << r.out;
  // Butterworth weights need the Lyapunov Gramians; --gramian only for oblique.
  r = test::runCli("reduce --method oblique --gramian runs --input-filter 2:50 d.h5 -o b.h5", tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = test::runCli("reduce --method modal --gramian runs d.h5 -o b.h5", tmp.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace snaprom
