// DMDc / aDMDc at one point (seed 003 eqs. (4)–(8)) on data of a known algebraic LTI system whose
// state rows are 10³ larger than its input rows (as in the built-in plant, where the modal
// accelerations dwarf the inputs in radians): the transfer function
//   G(z) = C (zI − A)⁻¹ (B + zR) + D + zP   (basis invariant)
// must be recovered exactly when r̃ is the rank of Ω = [X0; U0; U1]; a truncation below the rank
// drops the input directions first (they come last in the SVD), which the fit must report
// ("inputs_truncated", DmdcLocal::input_share_kept) instead of returning G ≈ L ≈ 0 silently.
// Plus: bounded singular vectors = all vectors; the bank does not depend on the thread count.
#include <gtest/gtest.h>

#include <omp.h>

#include <complex>
#include <random>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"
#include "rom/admdc.h"
#include "rom/dmdc.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr int kNx = 60, kN = 8, kNu = 2, kNy = 2, kSamples = 400;
constexpr double kStateGain = 1e3;  // x = kStateGain · T ξ

Eigen::MatrixXd randn(Eigen::Index r, Eigen::Index c, std::mt19937_64& g) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::MatrixXd::NullaryExpr(r, c, [&]() { return n(g); });
}

struct Lti {
  Eigen::MatrixXd A, B, R, C, D, P;  // ξ coordinates
  Eigen::MatrixXd T;                 // kNx × kN, orthonormal columns
  SnapshotSet data;
};

Lti makeSystem(std::uint64_t seed) {
  std::mt19937_64 g(seed);
  Lti s;
  s.A = randn(kN, kN, g);
  s.A *= 0.9 / internal::spectralRadius(s.A);
  s.B = randn(kN, kNu, g);
  s.R = randn(kN, kNu, g);
  s.C = randn(kNy, kN, g);
  s.D = randn(kNy, kNu, g);
  s.P = randn(kNy, kNu, g);
  s.T = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(kNx, kN, g)).householderQ() *
        Eigen::MatrixXd::Identity(kNx, kN);
  const Eigen::MatrixXd u = randn(kNu, kSamples + 1, g);
  Trajectory t;
  t.name = "train";
  t.u = u.leftCols(kSamples);
  t.x.resize(kNx, kSamples);
  t.y.resize(kNy, kSamples);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(kN);
  for (Eigen::Index k = 0; k < kSamples; ++k) {
    t.x.col(k) = kStateGain * (s.T * xi);
    t.y.col(k) = s.C * xi + s.D * u.col(k) + s.P * u.col(k + 1);
    xi = s.A * xi + s.B * u.col(k) + s.R * u.col(k + 1);
  }
  Trim zero{Eigen::VectorXd::Zero(kNx), Eigen::VectorXd::Zero(kNu), Eigen::VectorXd::Zero(kNy)};
  s.data = SnapshotSet::build(std::vector<Trajectory>{t}, &zero, SnapshotOptions{}, "lti");
  return s;
}

Eigen::MatrixXcd transfer(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& R,
                          const Eigen::MatrixXd& C, const Eigen::MatrixXd& D, const Eigen::MatrixXd& P,
                          std::complex<double> z) {
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(A.rows(), A.cols());
  const Eigen::MatrixXcd rhs = B.cast<std::complex<double>>() + z * R.cast<std::complex<double>>();
  return C.cast<std::complex<double>>() * (z * I - A.cast<std::complex<double>>()).partialPivLu().solve(rhs) +
         D.cast<std::complex<double>>() + z * P.cast<std::complex<double>>();
}

// Largest relative deviation of the model's G(z) from the system's over 16 points of the unit circle.
double transferError(const Lti& s, const LocalModel& m) {
  double worst = 0;
  for (int k = 0; k < 16; ++k) {
    const std::complex<double> z = std::polar(1.0, 3.14159265358979 * (k + 0.5) / 16);
    const Eigen::MatrixXcd ref = transfer(s.A, s.B, s.R, s.C, s.D, s.P, z);
    const Eigen::MatrixXcd got = transfer(m.F, m.G, m.L, m.H, m.D, m.P, z);
    worst = std::max(worst, (got - ref).norm() / ref.norm());
  }
  return worst;
}

bool hasWarning(const RomResult& r, const std::string& code) {
  for (const auto& w : r.warnings)
    if (w.code == code) return true;
  return false;
}

// Exact in exact arithmetic; the Ω SVD has condition ≈ 10³ · cond(ξ data) ≲ 1e5 here, leaving
// ≲ 1e-10 after round-off, while a dropped input direction gives O(1) errors.
constexpr double kExact = 1e-8;

TEST(Dmdc, FullTruncationRecoversTheTransferFunctionDespiteSmallInputRows) {
  const Lti s = makeSystem(test::testSeed(8));
  DmdcOptions o;
  o.order = kN;
  o.truncation_rule = DmdcTruncation::fixed;
  o.truncation = kN + 2 * kNu;  // rank(Ω) = 12
  RomResult res;
  const DmdcLocal d = fitDmdc(s.data, o, &res);
  EXPECT_EQ(d.truncation_rank, kN + 2 * kNu);
  const double e = transferError(s, d.model);
  std::printf("r = rank(Omega) = %d: transfer-function error %.2e, min input share kept %.6f\n",
              d.truncation_rank, e, d.input_share_kept.minCoeff());
  EXPECT_LT(e, kExact);
  ASSERT_EQ(d.input_share_kept.size(), 2 * kNu);
  EXPECT_GT(d.input_share_kept.minCoeff(), 1 - 1e-10);
  EXPECT_FALSE(hasWarning(res, "inputs_truncated"));
  // Gavish–Donoho on noise-free data keeps every nonzero σ: exact as well.
  o.truncation_rule = DmdcTruncation::gavish_donoho;
  RomResult rg;
  const DmdcLocal g = fitDmdc(s.data, o, &rg);
  EXPECT_LT(transferError(s, g.model), kExact);
  EXPECT_FALSE(hasWarning(rg, "inputs_truncated"));
}

TEST(Dmdc, TruncationBelowTheInputDirectionsIsReported) {
  const Lti s = makeSystem(test::testSeed(8));
  // The state rows (×10³) fill the first 8 singular directions, so r̃ = 9 keeps at most one of the
  // four input directions: G and L lose most of their information.
  DmdcOptions o;
  o.order = kN;
  o.truncation_rule = DmdcTruncation::fixed;
  o.truncation = kN + 1;
  RomResult res;
  const DmdcLocal d = fitDmdc(s.data, o, &res);
  const double e = transferError(s, d.model);
  std::printf("r = %d: transfer-function error %.2e, smallest / largest input share kept %.2e / %.2e\n",
              d.truncation_rank, e, d.input_share_kept.minCoeff(), d.input_share_kept.maxCoeff());
  EXPECT_GT(e, 0.1);
  // The state directions carry some input content (x_k depends on u_k through R), so a dropped
  // channel keeps a little (here ≈ 0.09); well below the warning threshold.
  EXPECT_LT(d.input_share_kept.minCoeff(), 0.5 * kInputShareWarning);
  EXPECT_TRUE(hasWarning(res, "inputs_truncated"));
  EXPECT_DOUBLE_EQ(d.model.diagnostics.at("input_share_kept"), d.input_share_kept.minCoeff());
  // The kept share is ‖Ω_i Ṽ_r‖² / ‖Ω_i‖², computed here from an independent (Jacobi) SVD.
  Eigen::MatrixXd Omega(kNx + 2 * kNu, s.data.pairs());
  Omega << s.data.X0, s.data.U0, s.data.U1;
  const Eigen::JacobiSVD<Eigen::MatrixXd> j(Omega, Eigen::ComputeThinV);
  const Eigen::MatrixXd Vr = j.matrixV().leftCols(d.truncation_rank);
  for (int i = 0; i < 2 * kNu; ++i) {
    const Eigen::RowVectorXd row = Omega.row(kNx + i);
    EXPECT_NEAR(d.input_share_kept(i), (row * Vr).squaredNorm() / row.squaredNorm(), 1e-10) << "row " << i;
  }
}

TEST(Dmdc, VectorsForTheLargestOrderOnlyGiveTheSameModels) {
  // DmdcPoint with max_order computes all singular values but only the vectors up to the largest
  // n_z (and its r̃): the same models as with every vector, up to round-off (basis invariant).
  const Lti s = makeSystem(test::testSeed(8));
  DmdcOptions o;
  o.truncation_offset = 2;
  const DmdcPoint all(s.data, o, "all"), bounded(s.data, o, "bounded", 6);
  EXPECT_EQ(bounded.omegaSingularValues().size(), all.omegaSingularValues().size());
  EXPECT_TRUE(test::matricesNear(bounded.x1SingularValues(), all.x1SingularValues(), 1e-12, "sigma(X1)"));
  for (int nz : {3, 6}) {
    RomResult ra, rb;
    const DmdcLocal a = all.fit(nz, ra), b = bounded.fit(nz, rb);
    EXPECT_EQ(a.truncation_rank, b.truncation_rank);
    double worst = 0;
    for (int k = 0; k < 16; ++k) {
      const std::complex<double> z = std::polar(1.0, 3.14159265358979 * (k + 0.5) / 16);
      const Eigen::MatrixXcd ga =
          transfer(a.model.F, a.model.G, a.model.L, a.model.H, a.model.D, a.model.P, z);
      const Eigen::MatrixXcd gb =
          transfer(b.model.F, b.model.G, b.model.L, b.model.H, b.model.D, b.model.P, z);
      worst = std::max(worst, (ga - gb).norm() / ga.norm());
    }
    EXPECT_LT(worst, 1e-10) << "n_z = " << nz;  // round-off of two factorizations, κ ≲ 1e5
    EXPECT_TRUE(test::matricesNear(b.input_share_kept, a.input_share_kept, 1e-10, "input share"));
  }
  RomResult r;
  EXPECT_THROW(bounded.fit(7, r), InputError);  // above the vectors computed
}

TEST(Admdc, ThreadCountDoesNotChangeTheBank) {
  // Points are factorized and fitted in parallel with one BLAS thread each and merged in grid
  // order: bit-identical banks and diagnostics for 1 and 2 threads.
  RomData data;
  for (int j = 0; j < 3; ++j) data.points.push_back(makeSystem(test::testSeed(8) + j).data);
  data.grid = Grid::fromValues({20.0, 30.0, 40.0}, "V");
  DmdcOptions o;
  o.truncation_offset = 2;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const AdmdcSweep one = fitAdmdcSweep(data, o, {3, 6});
  omp_set_num_threads(2);
  const AdmdcSweep two = fitAdmdcSweep(data, o, {3, 6});
  omp_set_num_threads(saved);
  ASSERT_EQ(one.fits.size(), two.fits.size());
  for (std::size_t i = 0; i < one.fits.size(); ++i) {
    const RomResult &a = one.fits[i].result, &b = two.fits[i].result;
    EXPECT_EQ(a.truncation_rank, b.truncation_rank);
    EXPECT_EQ(a.spectral_radius, b.spectral_radius);
    EXPECT_EQ(a.regression_residual, b.regression_residual);
    ASSERT_EQ(a.warnings.size(), b.warnings.size());
    for (std::size_t w = 0; w < a.warnings.size(); ++w)
      EXPECT_EQ(a.warnings[w].message, b.warnings[w].message);
    for (std::size_t j = 0; j < data.points.size(); ++j) {
      const LocalModel &ma = one.fits[i].bank.members[j].model, &mb = two.fits[i].bank.members[j].model;
      EXPECT_TRUE(ma.F == mb.F && ma.G == mb.G && ma.L == mb.L && ma.H == mb.H)
          << "order " << i << " point " << j;
    }
  }
}

TEST(Admdc, BankStartsFromAGivenFullOrderState) {
  // From x_0 = 10³ T ξ_0 ≠ 0 the true outputs are C A^k ξ_0 + (input terms); a member with Û spanning
  // T (n_z = 8, r̃ = rank Ω) started at z_0 = Ûᵀ x_0 reproduces them exactly, from z_0 = 0 it cannot.
  const Lti s = makeSystem(test::testSeed(8));
  RomData data;
  data.points.push_back(s.data);
  data.grid = Grid::fromValues({20.0}, "V");
  DmdcOptions o;
  o.order = kN;
  o.truncation_rule = DmdcTruncation::fixed;
  o.truncation = kN + 2 * kNu;
  const AdmdcFit fit = fitAdmdc(data, o);
  std::mt19937_64 g(test::testSeed(8) + 7);
  const Eigen::VectorXd xi0 = randn(kN, 1, g);
  const Eigen::MatrixXd u = randn(kNu, 101, g);
  Eigen::MatrixXd y(kNy, 100);
  Eigen::VectorXd xi = xi0;
  for (Eigen::Index k = 0; k < 100; ++k) {
    y.col(k) = s.C * xi + s.D * u.col(k) + s.P * u.col(k + 1);
    xi = s.A * xi + s.B * u.col(k) + s.R * u.col(k + 1);
  }
  Eigen::MatrixXd rho(1, 1);
  rho(0, 0) = 20.0;
  BankSimulationOptions bo;
  bo.initial_state = kStateGain * (s.T * xi0);
  const auto from_x0 = simulateBank(fit.bank, rho, u.leftCols(100), bo);
  // The bank holds the input after the last sample: compare up to the second-to-last one.
  const double e = (from_x0.y.leftCols(99) - y.leftCols(99)).norm() / y.leftCols(99).norm();
  EXPECT_LT(e, kExact);
  const auto from_trim = simulateBank(fit.bank, rho, u.leftCols(100), {});
  EXPECT_GT((from_trim.y.leftCols(99) - y.leftCols(99)).norm() / y.leftCols(99).norm(), 1e-3);
  bo.initial_state = Eigen::VectorXd::Zero(kNx - 1);
  EXPECT_THROW(simulateBank(fit.bank, rho, u.leftCols(100), bo), InputError);
}

}  // namespace
}  // namespace snaprom
