// Exactness of every regressor (issue 4 check (a)): a random stable order-8 LTI system with
// algebraic terms, ξ_{k+1} = Aξ + Bũ + Rũ⁺, ỹ = Cξ + Dũ + Pũ⁺, lifted into n_x = 200 by an
// orthonormal T (x = x̄ + Tξ), trained on random inputs at 3 grid points (different A_j, common T).
// At n_z = 8 every method must predict a NEW input's outputs to 1e-8 relative; plus the bad-input
// behaviour of issue 4 check (d).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"
#include "gramian/model_gramian.h"
#include "rom/admdc.h"
#include "rom/bmd.h"
#include "rom/dmdc.h"
#include "rom/iorom.h"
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

constexpr int kNx = 200, kN = 8, kNu = 2, kNy = 3, kSamples = 300;

struct Plant {
  Eigen::MatrixXd A, B, R, C, D, P;
  Eigen::VectorXd xbar, ubar, ybar;
};

struct Fixture {
  Eigen::MatrixXd T;  // kNx × kN orthonormal
  std::vector<Plant> plants;
  RomData data;
};

// Runs the true (lifted) plant: samples k = 0..n−1, input u has n+1 columns (u_{k+1} needed).
Trajectory runPlant(const Plant& p, const Eigen::MatrixXd& T, const Eigen::MatrixXd& u_abs, Eigen::Index n) {
  Trajectory t;
  t.name = "run";
  t.x.resize(kNx, n);
  t.u = u_abs.leftCols(n);
  t.y.resize(kNy, n);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(kN);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd uk = u_abs.col(k) - p.ubar, uk1 = u_abs.col(k + 1) - p.ubar;
    t.x.col(k) = p.xbar + T * xi;
    t.y.col(k) = p.ybar + p.C * xi + p.D * uk + p.P * uk1;
    xi = p.A * xi + p.B * uk + p.R * uk1;
  }
  return t;
}

// Reduced local model from z̃_0 = 0 (the plant starts at trim); returns outputs k = 0..n−1.
Eigen::MatrixXd simulateLocal(const LocalModel& m, const Eigen::MatrixXd& u_abs, Eigen::Index n) {
  Eigen::MatrixXd y(m.ny(), n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m.nz());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd uk = u_abs.col(k) - m.ubar, uk1 = u_abs.col(k + 1) - m.ubar;
    y.col(k) = m.ybar + m.H * z + m.D * uk +
               (m.algebraic() ? Eigen::VectorXd(m.P * uk1) : Eigen::VectorXd::Zero(m.ny()));
    Eigen::VectorXd zn = m.F * z + m.G * uk;
    if (m.algebraic()) zn += m.L * uk1;
    z = zn;
  }
  return y;
}

Fixture makeFixture(std::uint64_t seed, int points = 3) {
  std::mt19937_64 g(seed);
  Fixture f;
  f.T = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(kNx, kN, g)).householderQ() *
        Eigen::MatrixXd::Identity(kNx, kN);
  std::vector<double> rho;
  SnapshotOptions so;  // trims from the "file"
  for (int j = 0; j < points; ++j) {
    Plant p;
    p.A = randn(kN, kN, g);
    p.A *= (0.85 + 0.03 * j) / internal::spectralRadius(p.A);
    p.B = randn(kN, kNu, g);
    p.R = randn(kN, kNu, g);
    p.C = randn(kNy, kN, g);
    p.D = randn(kNy, kNu, g);
    p.P = randn(kNy, kNu, g);
    p.xbar = randn(kNx, 1, g);
    p.ubar = randn(kNu, 1, g);
    p.ybar = randn(kNy, 1, g);
    const Eigen::MatrixXd u = randn(kNu, kSamples + 2, g).colwise() + p.ubar;
    const Trajectory tr = runPlant(p, f.T, u, kSamples + 1);
    Trim trim{p.xbar, p.ubar, p.ybar};
    f.data.points.push_back(
        SnapshotSet::build(std::vector<Trajectory>{tr}, &trim, so, "P" + std::to_string(j)));
    f.plants.push_back(p);
    rho.push_back(20.0 + 10.0 * j);
  }
  f.data.grid = Grid::fromValues(rho, "V");
  return f;
}

// Exact in exact arithmetic; round-off through regressions with condition numbers ≲ 1e3 leaves
// ≲ 1e-12, so 1e-8 has margin while a wrong L/P term or basis gives O(1) errors.
constexpr double kExact = 1e-8;

double relErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

class Exactness : public ::testing::Test {
 protected:
  void SetUp() override {
    f = makeFixture(test::testSeed(2026));
    std::mt19937_64 g(test::testSeed(2026) + 1);
    for (const auto& p : f.plants) {
      Eigen::MatrixXd u = randn(kNu, 201, g);
      u.colwise() += p.ubar;
      // NEW input: a sine on channel 0 (never seen in training) plus random values on the others.
      u.row(0) = (Eigen::ArrayXd::LinSpaced(201, 0, 20).sin() + p.ubar(0)).matrix().transpose();
      inputs.push_back(u);
      truths.push_back(runPlant(p, f.T, u, 200).y);
    }
  }
  void expectExact(const LpvModel& m, const std::string& what) {
    double worst = 0;
    for (std::size_t j = 0; j < f.plants.size(); ++j) {
      const LocalModel lm = m.at(f.data.grid.value(static_cast<Eigen::Index>(j)));
      const double e = relErr(simulateLocal(lm, inputs[j], 200), truths[j]);
      EXPECT_LT(e, kExact) << what << " at point " << j;
      worst = std::max(worst, e);
    }
    std::printf("%s: worst relative output error on the new input %.2e\n", what.c_str(), worst);
  }
  Fixture f;
  std::vector<Eigen::MatrixXd> inputs, truths;
};

TEST_F(Exactness, Iorom) {
  for (IoromBasis b : {IoromBasis::stacked, IoromBasis::incremental}) {
    IoromOptions o;
    o.order = kN;
    o.basis = b;
    const RomFit fit = fitIorom(f.data, o);
    EXPECT_EQ(fit.model.V.cols(), kN);
    expectExact(fit.model, std::string("iorom ") + toString(b));
    for (double r : fit.result.regression_residual) EXPECT_LT(r, 1e-10);
  }
}

TEST_F(Exactness, BmdWithExactAndIdentifiedGramians) {
  // Exact factors: Gramians of the order-8 plants lifted by T (include R: the impulse acts through it).
  std::vector<GramianFactors> exact, identified;
  for (std::size_t j = 0; j < f.plants.size(); ++j) {
    const auto& p = f.plants[j];
    GramianFactors g = gramianFactorsFromModel(p.A, p.B, p.C, p.R);
    g.Lc = f.T * g.Lc;
    g.Lo = f.T * g.Lo;
    exact.push_back(g);
    IdentifiedGramianOptions io;
    io.order = kN;
    identified.push_back(gramianFactorsFromIdentifiedModel(f.data.points[j], io));
  }
  for (bool weighting : {false, true}) {
    BmdOptions o;
    o.order = kN;
    o.hsv_weighting = weighting;
    for (const auto* gs : {&exact, &identified}) {
      const RomFit fit = fitBmd(f.data, *gs, o);
      expectExact(fit.model, std::string("bmd") + (weighting ? " weighted" : "") +
                                 (gs == &exact ? " exact Gramians" : " identified Gramians"));
      for (const auto& lm : fit.model.points) {
        // W_jᵀ V = I to 1e-10 (thin QR construction, Algorithm 1 lines 13–16).
        EXPECT_TRUE(test::matricesNearAbs(lm.W.transpose() * fit.model.V, Eigen::MatrixXd::Identity(kN, kN),
                                          1e-10, "W_j^T V"));
        EXPECT_TRUE(test::matricesNear(lm.zbar, lm.W.transpose() * lm.xbar, 1e-14, "zbar = W^T xbar"));
      }
    }
  }
}

TEST_F(Exactness, AdmdcBankAndSingleDmdc) {
  DmdcOptions o;
  o.order = kN;  // r̃ = n_z + 10 = 18 > rank(Ω) = 12: clipped to the rank with a warning
  const AdmdcFit fit = fitAdmdc(f.data, o);
  bool clipped = false, not_lpv = false;
  for (const auto& w : fit.result.warnings) {
    clipped |= w.code == "truncation_clipped";
    not_lpv |= w.code == "not_lpv";
  }
  EXPECT_TRUE(clipped);
  EXPECT_TRUE(not_lpv);
  for (std::size_t j = 0; j < f.plants.size(); ++j) {
    // Each local model in its own coordinates (frozen at the point) …
    EXPECT_LT(relErr(simulateLocal(fit.bank.members[j].model, inputs[j], 200), truths[j]), kExact)
        << "admdc " << j;
    // … and the bank simulator at the frozen grid value (weights pick that member), both interpolations.
    for (BankInterpolation bi : {BankInterpolation::linear, BankInterpolation::spline}) {
      BankSimulationOptions bo;
      bo.interpolation = bi;
      bo.lift_states = true;
      Eigen::MatrixXd rho(1, 1);
      rho(0, 0) = f.data.grid.value(static_cast<Eigen::Index>(j));
      const auto sim = simulateBank(fit.bank, rho, inputs[j].leftCols(200), bo);
      // The bank holds the input after the last sample, so compare up to the second-to-last one.
      EXPECT_LT(relErr(sim.y.leftCols(199), truths[j].leftCols(199)), kExact)
          << "bank " << toString(bi) << " " << j;
      const Trajectory tr = runPlant(f.plants[j], f.T, inputs[j], 200);
      EXPECT_LT(relErr(sim.x.leftCols(199), tr.x.leftCols(199)), kExact) << "lifted states " << j;
    }
  }
  // Known output map y = C x̂ + D u + P u⁺ (C = C_ξ Tᵀ in the lifted coordinates): exact too.
  DmdcOptions km = o;
  km.output = DmdcOutput::known_map;
  km.output_C = f.plants[0].C * f.T.transpose();
  km.output_D = f.plants[0].D;
  km.output_P = f.plants[0].P;
  const DmdcLocal dk = fitDmdc(f.data.points[0], km);
  EXPECT_LT(relErr(simulateLocal(dk.model, inputs[0], 200), truths[0]), kExact) << "dmdc known output map";
  // Plain DMDc (no U1) cannot represent R, P: it must be clearly worse than exact.
  DmdcOptions plain = o;
  plain.algebraic = false;
  const DmdcLocal d = fitDmdc(f.data.points[0], plain);
  EXPECT_FALSE(d.model.algebraic());
  EXPECT_GT(relErr(simulateLocal(d.model, inputs[0], 200), truths[0]), 1e-3);
}

TEST_F(Exactness, SweepsEqualSingleFits) {
  const std::vector<int> orders = {2, 5, 8};
  IoromOptions io;
  const RomSweep si = fitIoromSweep(f.data, io, orders);
  BmdOptions bo;
  std::vector<GramianFactors> gr;
  for (const auto& s : f.data.points) {
    IdentifiedGramianOptions ig;
    ig.order = kN;
    gr.push_back(gramianFactorsFromIdentifiedModel(s, ig));
  }
  const RomSweep sb = fitBmdSweep(f.data, gr, bo, orders);
  DmdcOptions dopt;
  const AdmdcSweep sa = fitAdmdcSweep(f.data, dopt, orders);
  for (std::size_t i = 0; i < orders.size(); ++i) {
    io.order = bo.order = dopt.order = orders[i];
    const RomFit a = fitIorom(f.data, io), b = fitBmd(f.data, gr, bo);
    const AdmdcFit c = fitAdmdc(f.data, dopt);
    for (std::size_t j = 0; j < f.plants.size(); ++j) {
      EXPECT_TRUE(
          test::matricesNear(si.fits[i].model.points[j].F, a.model.points[j].F, 1e-12, "iorom sweep F"));
      EXPECT_TRUE(
          test::matricesNear(sb.fits[i].model.points[j].F, b.model.points[j].F, 1e-12, "bmd sweep F"));
      EXPECT_TRUE(test::matricesNear(sa.fits[i].bank.members[j].model.F, c.bank.members[j].model.F, 1e-12,
                                     "admdc sweep F"));
    }
  }
}

TEST(BmdOrder, FromHsvThresholdTakesTheLargestCountOverTheGrid) {
  const Fixture f = makeFixture(test::testSeed(10));
  std::vector<GramianFactors> gr;
  for (const auto& p : f.plants) {
    GramianFactors g = gramianFactorsFromModel(p.A, p.B, p.C, p.R);
    g.Lc = f.T * g.Lc;
    g.Lo = f.T * g.Lo;
    gr.push_back(g);
  }
  const double thr = 0.05;
  int expected = 0;
  for (const auto& g : gr) {
    int c = 0;
    for (Eigen::Index i = 0; i < g.hsv.size(); ++i) c += g.hsv(i) > thr * g.hsv(0);
    expected = std::max(expected, c);
  }
  EXPECT_EQ(bmdOrderFromHsv(gr, thr), expected);
  BmdOptions o;
  o.order = 0;
  o.hsv_threshold = thr;
  const RomFit fit = fitBmd(f.data, gr, o);
  EXPECT_EQ(fit.model.nz(), expected);
  EXPECT_EQ(fit.result.order, expected);
  EXPECT_FALSE(fit.result.summary().empty());
  EXPECT_EQ(fit.result.spectral_radius.size(), f.plants.size());
  for (double r : fit.result.spectral_radius) EXPECT_LT(r, 1.0);
}

TEST(RegressorBadInput, OrderAboveDataRank) {
  const Fixture f = makeFixture(test::testSeed(7));
  IoromOptions io;
  io.order = kN + 1;
  EXPECT_THROW(fitIorom(f.data, io), InputError);
  DmdcOptions d;
  d.order = kN + 1;
  EXPECT_THROW(fitAdmdc(f.data, d), InputError);
  std::vector<GramianFactors> gr;
  for (const auto& p : f.plants) {
    GramianFactors g = gramianFactorsFromModel(p.A, p.B, p.C, p.R);
    g.Lc = f.T * g.Lc;
    g.Lo = f.T * g.Lo;
    gr.push_back(g);
  }
  BmdOptions b;
  b.order = kN + 1;
  try {
    fitBmd(f.data, gr, b);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the rank"), std::string::npos) << e.what();
  }
  // Wrong number of Gramians / bad options.
  gr.pop_back();
  b.order = 4;
  EXPECT_THROW(fitBmd(f.data, gr, b), InputError);
  b.order = 0;
  b.hsv_threshold = 0;
  EXPECT_THROW(b.validate(), OptionError);
}

TEST(RegressorBadInput, RankDeficientRegressionWarnsAndStaysFinite) {
  Fixture f = makeFixture(test::testSeed(8), 2);
  // Input channel 1 identically at trim: U0, U1 rows of zeros → regression rank deficient.
  for (auto& s : f.data.points) {
    s.U0.row(1).setZero();
    s.U1.row(1).setZero();
  }
  IoromOptions io;
  io.order = 4;
  const RomFit fit = fitIorom(f.data, io);
  bool warned = false;
  for (const auto& w : fit.result.warnings) warned |= w.code == "rank_deficient";
  EXPECT_TRUE(warned) << fit.result.summary();
  for (const auto& p : fit.model.points) {
    EXPECT_TRUE(p.F.allFinite() && p.G.allFinite() && p.L.allFinite() && p.H.allFinite() && p.D.allFinite() &&
                p.P.allFinite());
    EXPECT_NEAR(p.G.col(1).norm(), 0.0, 1e-12);  // minimum-norm solution: no weight on the dead channel
  }
  DmdcOptions d;
  d.order = 4;
  const AdmdcFit a = fitAdmdc(f.data, d);
  for (const auto& p : a.model.points) EXPECT_TRUE(p.F.allFinite() && p.H.allFinite());
}

TEST(RegressorBadInput, NonFiniteDataAndOutsideGrid) {
  Fixture f = makeFixture(test::testSeed(9), 2);
  DmdcOptions d;
  d.order = 3;
  const AdmdcFit a = fitAdmdc(f.data, d);
  Eigen::MatrixXd rho(1, 1);
  rho(0, 0) = 100.0;
  EXPECT_THROW(simulateBank(a.bank, rho, Eigen::MatrixXd::Zero(kNu, 5)), InputError);
  f.data.points[1].X0(3, 7) = std::numeric_limits<double>::quiet_NaN();
  try {
    fitIorom(f.data, IoromOptions{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point 1"), std::string::npos) << e.what();
  }
}

TEST(SplineWeights, ReproduceCubicsAndMatchNotAKnot) {
  // Not-a-knot splines reproduce cubic polynomials exactly (any knot layout).
  const std::vector<double> xs = {30, 32, 33.5, 36, 38, 40};
  auto p = [](double x) { return 0.01 * x * x * x - 0.3 * x * x + 2 * x - 1; };
  Eigen::VectorXd vals(6);
  for (int i = 0; i < 6; ++i) vals(i) = p(xs[i]);
  for (double r : {30.0, 31.0, 34.7, 39.9, 41.0, 29.0})
    EXPECT_NEAR(splineWeights(xs, r).dot(vals), p(r), 1e-9) << r;
  EXPECT_NEAR(splineWeights(xs, 33.5).cwiseAbs().sum(), 1.0, 1e-12);
}

}  // namespace
}  // namespace snaprom
