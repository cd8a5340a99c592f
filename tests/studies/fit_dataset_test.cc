// fitDataset (studies/fit_dataset.h), the dispatch behind `snaprom fit` and snaprom.fit. Independent
// reference: a random stable order-4 LTI system with algebraic terms, lifted into n_x = 40 by an
// orthonormal T, at 3 grid points, with the file's trims as the snapshot convention. At n_z = 4 =
// rank every route (in memory from the file or a loaded dataset, out of core, a sweep) must
// reproduce its Markov parameters C A^k [B R] and [D P] (invariant under the reduced basis), as
// tests/rom/out_of_core_test.cc checks the regressors themselves.
#include "studies/fit_dataset.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"
#include "io/dataset_file.h"
#include "io/snapshot_conventions.h"
#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr int kNx = 40, kN = 4, kNu = 2, kNy = 2;
// Regressions with condition numbers ≲ 1e3 on exact data: round-off ≲ 1e-12; 1e-9 as in
// out_of_core_test's ExactSystemRecovered.
constexpr double kExact = 1e-9;

struct System {
  Eigen::MatrixXd A, B, R, C, D, P;
};

struct Fixture {
  test::TempDir tmp;
  std::string path = (tmp / "lifted.h5").string();
  std::vector<System> systems;
  Dataset dataset;
  Fixture() {
    std::mt19937_64 g(test::testSeed(1818));
    auto randn = [&](Eigen::Index r, Eigen::Index c) { return Eigen::MatrixXd(gaussianMatrix(r, c, g())); };
    const Eigen::MatrixXd T =
        Eigen::HouseholderQR<Eigen::MatrixXd>(randn(kNx, kN)).householderQ() * Eigen::MatrixXd::Identity(kNx, kN);
    Dataset& d = dataset;
    d.dt = 0.01;
    d.parameter_names = {"V"};
    SnapshotOptions so;
    so.state_trim = so.input_trim = so.output_trim = TrimSource::file;
    setSnapshotAttributes(d.attributes, so);
    for (int j = 0; j < 3; ++j) {
      Eigen::MatrixXd A = randn(kN, kN);
      A *= (0.7 + 0.05 * j) / internal::spectralRadius(A);
      const System s{A, randn(kN, kNu), randn(kN, kNu), randn(kNy, kN), randn(kNy, kNu), randn(kNy, kNu)};
      systems.push_back(s);
      const Eigen::VectorXd xbar = randn(kNx, 1), ubar = randn(kNu, 1), ybar = randn(kNy, 1);
      GridPoint p;
      p.id = "P" + std::to_string(j);
      p.rho = Eigen::VectorXd::Constant(1, 20.0 + 10.0 * j);
      p.trim = Trim{xbar, ubar, ybar};
      LinearModel m;  // the lifted operators, for model Gramians
      m.A = T * s.A * T.transpose();
      m.B = T * s.B;
      m.R = T * s.R;
      m.C = s.C * T.transpose();
      m.D = s.D;
      m.P = s.P;
      m.dt = d.dt;
      p.model = m;
      for (int r = 0; r < 2; ++r) {
        const Eigen::Index n = 90 + 17 * r + 3 * j;
        const Eigen::MatrixXd u = randn(kNu, n + 1).colwise() + ubar;
        Trajectory t;
        t.name = "train" + std::to_string(r);
        t.x.resize(kNx, n);
        t.u = u.leftCols(n);
        t.y.resize(kNy, n);
        Eigen::VectorXd xi = randn(kN, 1);
        for (Eigen::Index k = 0; k < n; ++k) {
          const Eigen::VectorXd uk = u.col(k) - ubar, uk1 = u.col(k + 1) - ubar;
          t.x.col(k) = xbar + T * xi;
          t.y.col(k) = ybar + s.C * xi + s.D * uk + s.P * uk1;
          xi = s.A * xi + s.B * uk + s.R * uk1;
        }
        p.runs.push_back(std::move(t));
      }
      d.points.push_back(std::move(p));
    }
    writeDataset(d, path);
  }
};

// Largest relative deviation of the local models' H F^k [G L] (k < 30) and [D P] from C A^k [B R],
// [D P] of the exact systems.
double exactDifference(const LpvModel& m, const std::vector<System>& sys) {
  double worst = 0;
  EXPECT_EQ(m.points.size(), sys.size());
  for (std::size_t j = 0; j < std::min(sys.size(), m.points.size()); ++j) {
    const LocalModel& p = m.points[j];
    const System& s = sys[j];
    if (p.nz() != kN) return INFINITY;
    Eigen::MatrixXd Fk = Eigen::MatrixXd::Identity(kN, kN), Ak = Fk;
    Eigen::MatrixXd GL(kN, 2 * kNu), BR(kN, 2 * kNu);
    GL << p.G, p.L;
    BR << s.B, s.R;
    const double scale = (s.C * BR).norm();
    for (int k = 0; k < 30; ++k) {
      worst = std::max(worst, (p.H * Fk * GL - s.C * Ak * BR).norm() / scale);
      Fk = p.F * Fk;
      Ak = s.A * Ak;
    }
    worst = std::max(worst, (p.D - s.D).norm() / s.D.norm());
    worst = std::max(worst, (p.P - s.P).norm() / s.P.norm());
  }
  return worst;
}

FitDatasetOptions options(Method method, int order) {
  FitDatasetOptions o;
  o.method = method;
  o.order = order;
  o.gramians.source = GramianSource::model;
  return o;
}

TEST(FitDataset, EveryMethodAndRouteRecoversTheExactSystem) {
  const Fixture f;
  for (Method m : {Method::iorom, Method::bmd, Method::admdc}) {
    SCOPED_TRACE(toString(m));
    FitDatasetOptions o = options(m, kN);
    if (m == Method::admdc) {  // r~ = rank [X0; U; U+] = n + 2 n_u
      o.dmdc.truncation_rule = DmdcTruncation::fixed;
      o.dmdc.truncation = kN + 2 * kNu;
    }
    const FitDatasetResult from_file = fitDataset(f.path, o);
    const FitDatasetResult loaded = fitDataset(f.dataset, o);
    ASSERT_EQ(from_file.models.size(), 1u);
    ASSERT_EQ(loaded.models.size(), 1u);
    EXPECT_FALSE(from_file.out_of_core);
    EXPECT_FALSE(from_file.sweep);
    EXPECT_LT(exactDifference(from_file.models[0].content.lpv, f.systems), kExact);
    EXPECT_LT(exactDifference(loaded.models[0].content.lpv, f.systems), kExact);
    EXPECT_EQ(from_file.models[0].content.lpv.dt, f.dataset.dt);
    EXPECT_EQ(from_file.options["method"], toString(m));
    EXPECT_EQ(from_file.options["algebraic"], true);
    EXPECT_EQ(!from_file.models[0].content.bank.empty(), m == Method::admdc) << "banks carry their members";
    if (m == Method::bmd) {
      EXPECT_EQ(from_file.options["gramian"], "model");
    }
    if (m != Method::admdc) {
      o.out_of_core = true;
      const FitDatasetResult ooc = fitDataset(f.path, o);
      EXPECT_TRUE(ooc.out_of_core);
      ASSERT_EQ(ooc.models.size(), 1u);
      EXPECT_LT(exactDifference(ooc.models[0].content.lpv, f.systems), kExact);
      EXPECT_GT(ooc.streaming.passes, 0);
    }
  }
}

TEST(FitDataset, SweepGivesOneModelPerOrderAscending) {
  const Fixture f;
  FitDatasetOptions o = options(Method::iorom, 0);
  o.orders = {4, 2, 3, 2};
  o.stability = FitStability::check;
  const FitDatasetResult r = fitDataset(f.path, o);
  EXPECT_TRUE(r.sweep);
  ASSERT_EQ(r.models.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.models[i].result.order, i + 2);
    EXPECT_EQ(r.models[i].content.lpv.nz(), i + 2);
    ASSERT_TRUE(r.models[i].stability.has_value());
    const auto rec = nlohmann::json::parse(r.models[i].content.lpv.options_json);
    EXPECT_EQ(rec["order"], i + 2);
  }
  EXPECT_LT(exactDifference(r.models[2].content.lpv, f.systems), kExact);
}

TEST(FitDataset, RefusesWhatItCannotDo) {
  const Fixture f;
  EXPECT_THROW(fitDataset(f.path, options(Method::iorom, 0)), OptionError);
  EXPECT_THROW(fitDataset(f.path, options(Method::dmdc, 0)), OptionError);
  FitDatasetOptions o = options(Method::admdc, kN);
  o.out_of_core = true;
  EXPECT_THROW(fitDataset(f.path, o), OptionError);  // no out-of-core path
  o = options(Method::iorom, kN);
  o.out_of_core = true;
  EXPECT_THROW(fitDataset(f.dataset, o), OptionError);  // streaming needs the file
  o = options(Method::admdc, kN);
  o.memory_limit = 1;  // below any in-memory fit, and admdc cannot stream
  EXPECT_THROW(fitDataset(f.path, o), InputError);
}

// The channels record of the model files: the largest per-point peak-to-peak of the training outputs,
// computed here from the runs in memory.
TEST(FitDataset, ModelChannelsHoldTheTrainingOutputRange) {
  const Fixture f;
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(kNy);
  for (const auto& p : f.dataset.points) {
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(kNy, INFINITY), hi = -lo;
    for (const auto& r : p.runs) {
      lo = lo.cwiseMin(r.y.rowwise().minCoeff());
      hi = hi.cwiseMax(r.y.rowwise().maxCoeff());
    }
    expected = expected.cwiseMax(hi - lo);
  }
  const ModelChannels c = modelChannels(DatasetReader(f.path));
  ASSERT_EQ(c.output_range.size(), kNy);
  EXPECT_LT((c.output_range - expected).norm(), 1e-12 * expected.norm());
}

}  // namespace
}  // namespace snaprom
