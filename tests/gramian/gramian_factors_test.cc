// Gramian factors (docs/design.md §4): Bartels–Stewart residuals, impulse / adjoint / initial-state factors
// against the exact Stein solutions of the same linear system, identified-model route on exactly
// low-rank data, and the warnings / errors of bad input.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "gramian/dataset_gramians.h"
#include "gramian/detail/dense_numerics.h"
#include "gramian/impulse_gramian.h"
#include "gramian/initial_state_gramian.h"
#include "gramian/model_gramian.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::MatrixXd randn(Eigen::Index r, Eigen::Index c, std::mt19937_64& g) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = n(g);
  return m;
}

// Random Schur-stable matrix with spectral radius `rho`.
Eigen::MatrixXd stableA(Eigen::Index n, double rho, std::mt19937_64& g) {
  Eigen::MatrixXd A = randn(n, n, g);
  return A * (rho / internal::spectralRadius(A));
}

struct System {
  Eigen::MatrixXd A, B, R, C;
};

System randomSystem(Eigen::Index n, Eigen::Index nu, Eigen::Index ny, std::mt19937_64& g, double rho = 0.8) {
  return {stableA(n, rho, g), randn(n, nu, g), randn(n, nu, g), randn(ny, n, g)};
}

// Impulse run of x_{k+1} = A x + B u + R u⁺ from trim xbar: u_0 = a e_i, else 0.
Trajectory impulseRun(const System& s, int channel, double a, int T, const Eigen::VectorXd& xbar) {
  Trajectory t;
  t.name = "imp" + std::to_string(channel) + (a > 0 ? "p" : "m");
  t.role = RunRole::impulse;
  t.channel = channel;
  t.amplitude = a;
  const Eigen::Index n = s.A.rows(), nu = s.B.cols();
  t.u = Eigen::MatrixXd::Zero(nu, T);
  t.u(channel, 0) = a;
  t.x.resize(n, T);
  Eigen::VectorXd x = s.R * t.u.col(0);  // x_0 (the impulse acts through R at k = 0)
  for (int k = 0; k < T; ++k) {
    t.x.col(k) = x + xbar;
    const Eigen::VectorXd u1 = k + 1 < T ? Eigen::VectorXd(t.u.col(k + 1)) : Eigen::VectorXd::Zero(nu);
    x = s.A * x + s.B * t.u.col(k) + s.R * u1;
  }
  t.y = Eigen::MatrixXd::Zero(0, T);
  return t;
}

// Tolerance for comparing Gramians of a system with ρ(A) = 0.8 sampled over 400 steps: the
// truncated tail is 0.8^800 ≈ 1e-78, so only round-off (≈1e-14 relative) separates them.
constexpr double kGramTol = 1e-10;

TEST(DenseNumerics, SteinAndLyapunovResiduals) {
  std::mt19937_64 g(test::testSeed(11));
  for (int n : {1, 5, 30}) {
    const Eigen::MatrixXd A = stableA(n, 0.95, g);
    const Eigen::MatrixXd Bq = randn(n, 2, g);
    const Eigen::MatrixXd Q = Bq * Bq.transpose();
    const Eigen::MatrixXd X = internal::solveStein(A, Q);
    EXPECT_LT((A * X * A.transpose() + Q - X).norm() / X.norm(), 1e-12) << "n = " << n;
    Eigen::MatrixXd Ac = randn(n, n, g);
    Ac.diagonal().array() -= (Ac.eigenvalues().real().maxCoeff() + 1.0);  // Hurwitz
    const Eigen::MatrixXd Y = internal::solveLyapunov(Ac, Q);
    EXPECT_LT((Ac * Y + Y * Ac.transpose() + Q).norm() / Y.norm(), 1e-11) << "n = " << n;
  }
}

TEST(DenseNumerics, SingularSteinIsAnError) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THROW(internal::solveStein(A, Eigen::MatrixXd::Identity(3, 3)), NumericalError);
}

TEST(ImpulseGramian, MatchesSteinSolutionIncludingR) {
  std::mt19937_64 g(test::testSeed(12));
  const System s = randomSystem(6, 2, 3, g);
  Eigen::VectorXd xbar = randn(6, 1, g);
  std::vector<Trajectory> runs;
  for (int i = 0; i < 2; ++i) {
    runs.push_back(impulseRun(s, i, 0.5, 400, xbar));
    runs.push_back(impulseRun(s, i, -0.5, 400, xbar));  // ± pair averaged
  }
  std::vector<const Trajectory*> rp;
  for (const auto& r : runs) rp.push_back(&r);
  ImpulseGramianOptions io;
  io.expected_channels = 2;
  const GramianFactorPart c = factorFromImpulseRuns(rp, xbar, io);
  EXPECT_TRUE(c.warnings.empty());
  const Eigen::MatrixXd Bh = s.A * s.R + s.B;
  const Eigen::MatrixXd Wc = internal::solveStein(s.A, Bh * Bh.transpose()) + s.R * s.R.transpose();
  EXPECT_TRUE(test::matricesNear(c.L * c.L.transpose(), Wc, kGramTol, "W_c from impulse runs"));

  // The model route gives the same Gramian and therefore the same HSVs.
  const GramianFactors gm = gramianFactorsFromModel(s.A, s.B, s.C, s.R);
  EXPECT_TRUE(test::matricesNear(gm.Lc * gm.Lc.transpose(), Wc, kGramTol, "W_c from the model"));
  GramianFactorPart o;
  o.L = gm.Lo;
  const GramianFactors ge = makeGramianFactors(c, o, "impulse");
  EXPECT_TRUE(test::matricesNear(ge.hsv, gm.hsv.head(ge.hsv.size()), 1e-10, "HSVs impulse vs model"));
}

TEST(ImpulseGramian, AdjointRunsGiveObservabilityGramian) {
  std::mt19937_64 g(test::testSeed(13));
  const System s = randomSystem(5, 1, 2, g);
  // Adjoint runs p_0 = Cᵀe_j a, p_{k+1} = Aᵀp_k (the adjoint system has B = Cᵀ and R = 0).
  System adj{s.A.transpose(), s.C.transpose(), Eigen::MatrixXd::Zero(5, 2), s.B.transpose()};
  std::vector<Trajectory> runs;
  for (int j = 0; j < 2; ++j) {
    Trajectory t = impulseRun(adj, j, 2.0, 400, Eigen::VectorXd::Zero(5));
    // impulseRun puts the impulse at x_1 = Aᵀ·0 + Cᵀe_j a; drop the zero x_0 sample: p_0 = Cᵀe_j a.
    t.x = Eigen::MatrixXd(t.x.rightCols(399));
    t.u = Eigen::MatrixXd(t.u.rightCols(399));
    t.y = Eigen::MatrixXd(0, 399);
    t.role = RunRole::adjoint;
    runs.push_back(t);
  }
  std::vector<const Trajectory*> rp = {&runs[0], &runs[1]};
  const GramianFactorPart o = factorFromImpulseRuns(rp, Eigen::VectorXd(), {}, "adjoint runs");
  const Eigen::MatrixXd Wo = internal::solveStein(s.A.transpose(), s.C.transpose() * s.C);
  EXPECT_TRUE(test::matricesNear(o.L * o.L.transpose(), Wo, kGramTol, "W_o from adjoint runs"));
}

TEST(InitialStateGramian, LallMarsdenGlavaskiEqualsSteinForLinearSystem) {
  std::mt19937_64 g(test::testSeed(14));
  const System s = randomSystem(6, 1, 2, g);
  const Eigen::VectorXd xbar = randn(6, 1, g), ybar = randn(2, 1, g);
  const double c = 0.3;
  const int T = 400;
  std::vector<Trajectory> runs;
  for (int l = 0; l < 6; ++l)
    for (double sgn : {1.0, -1.0}) {
      Trajectory t;
      t.name = "ic" + std::to_string(l) + (sgn > 0 ? "p" : "m");
      t.role = RunRole::initial_state;
      t.channel = l;
      t.amplitude = sgn * c;
      t.x.resize(6, T);
      t.y.resize(2, T);
      t.u = Eigen::MatrixXd::Zero(1, T);
      Eigen::VectorXd x = sgn * c * Eigen::VectorXd::Unit(6, l);
      for (int k = 0; k < T; ++k) {
        t.x.col(k) = xbar + x;
        t.y.col(k) = ybar + s.C * x;
        x = s.A * x;
      }
      runs.push_back(t);
    }
  std::vector<const Trajectory*> rp;
  for (const auto& r : runs) rp.push_back(&r);
  const GramianFactorPart o = observabilityFromInitialStateRuns(rp, Eigen::MatrixXd::Identity(6, 6), ybar);
  EXPECT_TRUE(o.warnings.empty());
  const Eigen::MatrixXd Wo = internal::solveStein(s.A.transpose(), s.C.transpose() * s.C);
  EXPECT_TRUE(test::matricesNear(o.L * o.L.transpose(), Wo, kGramTol, "W_o from initial-state runs"));

  // Missing direction → InputError naming it.
  rp.pop_back();
  rp.pop_back();
  try {
    observabilityFromInitialStateRuns(rp, Eigen::MatrixXd::Identity(6, 6), ybar);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("direction 5"), std::string::npos) << e.what();
  }
}

TEST(IdentifiedGramian, ExactOnLiftedLowOrderData) {
  // Order-6 system lifted into n_x = 40 by an orthonormal T, random inputs: the identified model of
  // order r_g = 6 is exact, so its HSVs equal those of (A, B, C) (L term left out, like the authors).
  std::mt19937_64 g(test::testSeed(15));
  const System s = randomSystem(6, 2, 2, g, 0.85);
  const Eigen::MatrixXd T = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(40, 6, g)).householderQ() *
                            Eigen::MatrixXd::Identity(40, 6);
  const int N = 300;
  const Eigen::MatrixXd u = randn(2, N + 2, g);
  Trajectory tr;
  tr.name = "train";
  tr.x.resize(40, N + 1);
  tr.u = u.leftCols(N + 1);
  tr.y.resize(2, N + 1);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(6);
  for (int k = 0; k <= N; ++k) {
    tr.x.col(k) = T * xi;
    tr.y.col(k) = s.C * xi;
    xi = s.A * xi + s.B * u.col(k) + s.R * u.col(k + 1);
  }
  SnapshotOptions so;
  so.state_trim = so.input_trim = so.output_trim = TrimSource::zero;
  const SnapshotSet set = SnapshotSet::build(std::vector<Trajectory>{tr}, nullptr, so);
  IdentifiedGramianOptions io;
  io.order = 6;
  const GramianFactors gi = gramianFactorsFromIdentifiedModel(set, io);
  ModelGramianOptions mo;
  mo.include_R = false;
  const GramianFactors gm = gramianFactorsFromModel(s.A, s.B, s.C, s.R, mo);
  EXPECT_EQ(gi.source, "identified_model");
  EXPECT_EQ(gi.Lc.rows(), 40);
  EXPECT_TRUE(test::matricesNear(gi.hsv, gm.hsv, 1e-8, "HSVs identified vs exact model"));
  // Order above the data rank: clear error.
  io.order = 7;
  EXPECT_THROW(gramianFactorsFromIdentifiedModel(set, io), InputError);
}

TEST(DatasetGramians, AutomaticPicksRunsWhenPresentElseIdentifiedModel) {
  std::mt19937_64 g(test::testSeed(17));
  const System s = randomSystem(5, 1, 2, g, 0.7);
  const Eigen::VectorXd xbar = Eigen::VectorXd::Zero(5);
  Dataset ds;
  ds.dt = 0.01;
  GridPoint p;
  p.id = "P000";
  p.rho = Eigen::VectorXd::Constant(1, 1.0);
  // Training run (random input) for the snapshot set.
  Trajectory tr;
  tr.name = "train";
  const int N = 200;
  tr.u = randn(1, N, g);
  tr.x.resize(5, N);
  tr.y.resize(2, N);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(5);
  for (int k = 0; k < N; ++k) {
    tr.x.col(k) = x;
    tr.y.col(k) = s.C * x;
    const Eigen::VectorXd u1 = k + 1 < N ? Eigen::VectorXd(tr.u.col(k + 1)) : Eigen::VectorXd::Zero(1);
    x = s.A * x + s.B * tr.u.col(k) + s.R * u1;
  }
  p.runs.push_back(tr);
  SnapshotOptions so;
  so.state_trim = so.input_trim = so.output_trim = TrimSource::zero;
  std::vector<SnapshotSet> sets = {SnapshotSet::build(std::vector<Trajectory>{tr}, nullptr, so)};
  ds.points.push_back(p);
  DatasetGramianOptions go;
  go.identified.order = 5;
  const DatasetGramians id = gramiansForDataset(ds, sets, go);
  EXPECT_EQ(id.used, GramianSource::identified);
  // Now add impulse and ± initial-state runs: automatic switches to them and reproduces the Stein
  // Gramians (impulse through B and R, Lall et al. with identity directions).
  Trajectory imp = impulseRun(s, 0, 1.0, 300, xbar);
  imp.y = Eigen::MatrixXd::Zero(2, 300);
  ds.points[0].runs.push_back(imp);
  for (int l = 0; l < 5; ++l)
    for (double sgn : {1.0, -1.0}) {
      Trajectory t;
      t.name = "ic" + std::to_string(l) + (sgn > 0 ? "p" : "m");
      t.role = RunRole::initial_state;
      t.channel = l;
      t.amplitude = 0.1 * sgn;
      t.x.resize(5, 300);
      t.y.resize(2, 300);
      t.u = Eigen::MatrixXd::Zero(1, 300);
      Eigen::VectorXd xi = 0.1 * sgn * Eigen::VectorXd::Unit(5, l);
      for (int k = 0; k < 300; ++k) {
        t.x.col(k) = xi;
        t.y.col(k) = s.C * xi;
        xi = s.A * xi;
      }
      ds.points[0].runs.push_back(t);
    }
  const DatasetGramians runs = gramiansForDataset(ds, sets, go);
  EXPECT_EQ(runs.used, GramianSource::runs);
  const GramianFactors gm = gramianFactorsFromModel(s.A, s.B, s.C, s.R);
  EXPECT_TRUE(
      test::matricesNear(runs.points[0].hsv.head(gm.hsv.size()), gm.hsv, 1e-10, "HSVs from dataset runs"));
  go.source = GramianSource::model;
  EXPECT_THROW(gramiansForDataset(ds, sets, go), InputError);  // no stored operators
}

TEST(GramianBadInput, NonDecayedRunsWarn) {
  std::mt19937_64 g(test::testSeed(16));
  const System s = randomSystem(4, 1, 1, g, 0.99);
  const Trajectory t = impulseRun(s, 0, 1.0, 20, Eigen::VectorXd::Zero(4));  // 0.99^20 ≫ 1e-2
  const GramianFactorPart c = factorFromImpulseRuns({&t}, Eigen::VectorXd::Zero(4));
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_EQ(c.warnings[0].code, "not_decayed");
  EXPECT_GT(c.worst_decay, 1e-2);
  EXPECT_TRUE(c.L.allFinite());
}

TEST(GramianBadInput, UnstableOrNonFiniteModelsAreErrors) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(3, 3) * 1.01;
  Eigen::MatrixXd B = Eigen::MatrixXd::Ones(3, 1), C = Eigen::MatrixXd::Ones(1, 3);
  EXPECT_THROW(gramianFactorsFromModel(A, B, C), NumericalError);
  ModelGramianOptions ct;
  ct.discrete = false;
  EXPECT_THROW(gramianFactorsFromModel(A, B, C, Eigen::MatrixXd(), ct), NumericalError);
  A(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(gramianFactorsFromModel(A, B, C), InputError);
  // Impulse run with zero amplitude or missing channel.
  Trajectory t;
  t.name = "bad";
  t.channel = 0;
  t.amplitude = 0;
  t.x = Eigen::MatrixXd::Ones(3, 5);
  t.u = Eigen::MatrixXd::Zero(1, 5);
  EXPECT_THROW(factorFromImpulseRuns({&t}, Eigen::VectorXd()), InputError);
  t.amplitude = 1;
  ImpulseGramianOptions io;
  io.expected_channels = 2;
  EXPECT_THROW(factorFromImpulseRuns({&t}, Eigen::VectorXd(), io), InputError);
  // Mismatched factor sizes.
  GramianFactorPart a, b;
  a.L = Eigen::MatrixXd::Ones(3, 2);
  b.L = Eigen::MatrixXd::Ones(4, 2);
  EXPECT_THROW(makeGramianFactors(a, b, "x"), InputError);
}

TEST(GramianBadInput, IndefiniteGramianIsFlagged) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Identity(3, 3);
  X(2, 2) = -0.5;
  double ratio = 0;
  const Eigen::MatrixXd L = internal::psdFactor(X, 1e-13, &ratio);
  EXPECT_LT(ratio, 0);
  EXPECT_EQ(L.cols(), 2);  // negative part dropped
  EXPECT_TRUE(L.allFinite());
}

}  // namespace
}  // namespace snaprom
