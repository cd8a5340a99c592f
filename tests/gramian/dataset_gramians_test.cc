// gramiansForDataset on a four-point dataset with impulse and adjoint runs: the points run in
// parallel, so the factors must be bit-identical for 1 and 2 OpenMP threads; the HSVs must equal
// those of the exact Stein Gramians of each point's system; and the kept Hankel factorization
// (GramianFactors::hankel) is returned only while L_c, L_o are the factors it came from.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdint>

#include "core/error.h"
#include "gramian/dataset_gramians.h"
#include "gramian/detail/dense_numerics.h"
#include "gramian/model_gramian.h"
#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Gaussian matrices from linalg's counter-based generator, one seed per draw.
struct Draws {
  std::uint64_t seed;
  Eigen::MatrixXd operator()(Eigen::Index r, Eigen::Index c) { return gaussianMatrix(r, c, seed++); }
};

struct System {
  Eigen::MatrixXd A, B, C, R;
};

// x_0 = R a e_i, x_{k+1} = A x_k + B u_k (u_0 = a e_i, else 0): the impulse run of seed 003's
// snapshot convention; the adjoint run is the same with (Aᵀ, 0, ·, Cᵀ).
Trajectory impulse(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& R, int channel,
                   double a, int T, RunRole role, Eigen::Index ny) {
  Trajectory t;
  t.name = std::string(role == RunRole::impulse ? "imp" : "adj") + std::to_string(channel);
  t.role = role;
  t.channel = channel;
  t.amplitude = a;
  const Eigen::Index n = A.rows();
  t.u = Eigen::MatrixXd::Zero(B.cols(), T);
  t.x.resize(n, T);
  t.y = Eigen::MatrixXd::Zero(ny, T);
  Eigen::VectorXd x = a * R.col(channel);
  for (int k = 0; k < T; ++k) {
    t.x.col(k) = x;
    x = A * x + (k == 0 ? Eigen::VectorXd(a * B.col(channel)) : Eigen::VectorXd::Zero(n));
  }
  return t;
}

struct Fixture {
  Dataset ds;
  std::vector<SnapshotSet> sets;
  std::vector<System> sys;
  Fixture() {
    Draws randn{test::testSeed(41)};
    const Eigen::Index n = 9, nu = 2, ny = 2;
    const int T = 400;  // ρ(A) ≤ 0.75: the truncated tail 0.75^800 is far below round-off
    ds.dt = 0.01;
    for (int j = 0; j < 4; ++j) {
      Eigen::MatrixXd A = randn(n, n);
      A *= (0.6 + 0.05 * j) / internal::spectralRadius(A);
      System s{A, randn(n, nu), randn(ny, n), randn(n, nu)};
      GridPoint p;
      p.id = "P00" + std::to_string(j);
      p.rho = Eigen::VectorXd::Constant(1, 20.0 + j);
      Trajectory tr;
      tr.name = "train";
      tr.u = randn(nu, 150);
      tr.x.resize(n, 150);
      tr.y.resize(ny, 150);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
      for (int k = 0; k < 150; ++k) {
        tr.x.col(k) = x;
        tr.y.col(k) = s.C * x;
        const Eigen::VectorXd u1 = k + 1 < 150 ? Eigen::VectorXd(tr.u.col(k + 1)) : Eigen::VectorXd::Zero(nu);
        x = s.A * x + s.B * tr.u.col(k) + s.R * u1;
      }
      p.runs.push_back(tr);
      for (int c = 0; c < nu; ++c) p.runs.push_back(impulse(s.A, s.B, s.R, c, 0.5, T, RunRole::impulse, ny));
      const Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, ny);
      for (int c = 0; c < ny; ++c)
        p.runs.push_back(impulse(s.A.transpose(), Z, s.C.transpose(), c, 2.0, T, RunRole::adjoint, ny));
      SnapshotOptions so;
      so.state_trim = so.input_trim = so.output_trim = TrimSource::zero;
      sets.push_back(SnapshotSet::build(std::vector<Trajectory>{tr}, nullptr, so));
      ds.points.push_back(p);
      sys.push_back(s);
    }
  }
};

TEST(DatasetGramiansParallel, ThreadCountDoesNotMatterAndHsvsAreExact) {
  Fixture f;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const DatasetGramians one = gramiansForDataset(f.ds, f.sets);
  omp_set_num_threads(2);
  const DatasetGramians two = gramiansForDataset(f.ds, f.sets);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.used, GramianSource::runs);
  ASSERT_EQ(one.points.size(), 4u);
  for (std::size_t j = 0; j < 4; ++j) {
    SCOPED_TRACE(j);
    EXPECT_TRUE(test::matricesNearAbs(one.points[j].Lc, two.points[j].Lc, 0.0, "L_c"));
    EXPECT_TRUE(test::matricesNearAbs(one.points[j].Lo, two.points[j].Lo, 0.0, "L_o"));
    EXPECT_TRUE(test::matricesNearAbs(one.points[j].hsv, two.points[j].hsv, 0.0, "HSVs"));
    // 2 channels × 400 samples compressed to the n_x × n_x triangular factor of the same Gramian.
    EXPECT_EQ(one.points[j].Lc.cols(), 9);
    ModelGramianOptions mo;
    const GramianFactors exact = gramianFactorsFromModel(f.sys[j].A, f.sys[j].B, f.sys[j].C, f.sys[j].R, mo);
    // Round-off only (≈ 1e-14 relative) separates the sampled and the Stein Gramians.
    EXPECT_TRUE(
        test::matricesNear(one.points[j].hsv.head(exact.hsv.size()), exact.hsv, 1e-10, "HSVs vs Stein"));
  }
  EXPECT_EQ(one.warnings.size(), two.warnings.size());
}

TEST(DatasetGramiansParallel, KeptHankelFactorizationOnlyForUnchangedFactors) {
  Fixture f;
  const DatasetGramians d = gramiansForDataset(f.ds, f.sets);
  for (const GramianFactors& g0 : d.points) {
    const auto h = g0.hankelFactorization();
    ASSERT_TRUE(h);
    EXPECT_TRUE((h->singularValues().array() == g0.hsv.array()).all());
    // The values of an independent SVD of L_cᵀ L_o, to round-off.
    EXPECT_TRUE(test::matricesNear(hankelSingularValues(g0.Lc, g0.Lo), g0.hsv, 1e-13, "HSVs recomputed"));
    GramianFactors g = g0;  // a copy keeps it
    EXPECT_EQ(g.hankelFactorization(), h);
    g.Lo(3, 2) = std::nextafter(g.Lo(3, 2), 1e300);  // one ulp in one entry
    EXPECT_FALSE(g.hankelFactorization());
    g = g0;
    g.Lc.conservativeResize(Eigen::NoChange, g.Lc.cols() - 1);
    EXPECT_FALSE(g.hankelFactorization());
  }
}

}  // namespace
}  // namespace snaprom

namespace snaprom {
namespace {

// Issue 16: impulse runs but no adjoint/initial-state runs → automatic takes L_c from the impulse
// runs and L_o from the identified model. With r_g = n on noise-free data of an order-n system the
// identified (F, H) are the system's in POD coordinates, so the HSVs equal the exact Stein
// Gramians' HSVs of (A, B, C, R) (independent reference: gramianFactorsFromModel).
TEST(DatasetGramiansImpulseIdentified, ImpulseRunsWithoutAdjointsGiveExactHsvs) {
  Fixture f;
  for (auto& p : f.ds.points) {
    std::vector<Trajectory> keep;
    for (auto& r : p.runs)
      if (r.role != RunRole::adjoint) keep.push_back(r);
    p.runs = keep;
  }
  EXPECT_FALSE(datasetHasGramianRuns(f.ds));
  EXPECT_TRUE(datasetHasImpulseRuns(f.ds));
  DatasetGramianOptions go;
  go.identified.order = 9;
  EXPECT_EQ(gramianSourceForDataset(f.ds, go).used, GramianSource::impulse_identified);
  const DatasetGramians g = gramiansForDataset(f.ds, f.sets, go);
  ASSERT_EQ(g.used, GramianSource::impulse_identified);
  for (std::size_t j = 0; j < f.sys.size(); ++j) {
    const System& s = f.sys[j];
    const GramianFactors ref = gramianFactorsFromModel(s.A, s.B, s.C, s.R);
    ASSERT_GE(g.points[j].hsv.size(), 9);
    EXPECT_TRUE(test::matricesNear(g.points[j].hsv.head(9), ref.hsv.head(9), 1e-8,
                                   "HSVs point " + std::to_string(j)));
  }
  // The explicit request on a dataset without impulse runs names the point.
  Fixture none;
  for (auto& p : none.ds.points) p.runs.resize(1);
  go.source = GramianSource::impulse_identified;
  EXPECT_THROW(gramiansForDataset(none.ds, none.sets, go), InputError);
  EXPECT_EQ(gramianSourceFromString("impulse_identified"), GramianSource::impulse_identified);
  EXPECT_EQ(chooseGramianSource(GramianSource::automatic, false, 40, true).used,
            GramianSource::impulse_identified);
  EXPECT_EQ(chooseGramianSource(GramianSource::automatic, true, 40, true).used, GramianSource::runs);
  EXPECT_EQ(chooseGramianSource(GramianSource::automatic, false, 40, false).used, GramianSource::identified);
}

}  // namespace
}  // namespace snaprom
