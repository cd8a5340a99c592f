// Randomized and exact SVD (docs/design.md §3, HMT 2011) on matrices with designed spectra A = U Σ Vᵀ
// (random orthogonal factors): spectral-norm error against σ_{k+1}, orthonormality, determinism
// across seeds and thread counts, and operator equivalence (stacked vs concatenated).
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "core/error.h"
#include "linalg/exact_svd.h"
#include "linalg/gaussian_sketch.h"
#include "linalg/randomized_svd.h"
#include "linalg/svd.h"
#include "support/test_support.h"

#ifdef EIGEN_USE_BLAS
extern "C" void openblas_set_num_threads(int);
#endif

namespace snaprom {
namespace {

Eigen::MatrixXd randomOrthonormal(Eigen::Index m, Eigen::Index k, std::mt19937_64& g) {
  std::normal_distribution<double> d;
  Eigen::MatrixXd G(m, k);
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index i = 0; i < m; ++i) G(i, j) = d(g);
  return orthonormalBasis(G);
}

struct Designed {
  std::string name;
  Eigen::Index m, n;
  std::function<double(Eigen::Index)> sigma;  // σ_i, i = 0 … min(m,n)−1 (non-increasing)
};

Eigen::MatrixXd build(const Designed& d, Eigen::VectorXd& s, std::mt19937_64& g) {
  const Eigen::Index r = std::min(d.m, d.n);
  s.resize(r);
  for (Eigen::Index i = 0; i < r; ++i) s(i) = d.sigma(i);
  return randomOrthonormal(d.m, r, g) * s.asDiagonal() * randomOrthonormal(d.n, r, g).transpose();
}

double spectralNorm(const Eigen::MatrixXd& E) {
  if (E.size() == 0) return 0.0;
  return Eigen::BDCSVD<Eigen::MatrixXd>(E).singularValues()(0);
}

double orthoError(const Eigen::MatrixXd& U) {
  return (U.transpose() * U - Eigen::MatrixXd::Identity(U.cols(), U.cols())).cwiseAbs().maxCoeff();
}

// The designed spectra of the checks in issue 2.
std::vector<Designed> spectra() {
  return {
      {"fast_decay", 400, 200, [](Eigen::Index i) { return std::exp(-0.5 * double(i)); }},
      {"slow_decay", 400, 200, [](Eigen::Index i) { return 1.0 / double(i + 1); }},
      {"very_slow_decay", 300, 300, [](Eigen::Index i) { return 1.0 / std::sqrt(double(i + 1)); }},
      {"repeated", 300, 150,
       [](Eigen::Index i) { return i < 4    ? 5.0
                                   : i < 12 ? 3.0
                                            : 3.0 * std::exp(-0.3 * double(i - 11)); }},
      {"repeated_across_k", 300, 150,
       [](Eigen::Index i) { return i < 8    ? 4.0 - 0.1 * double(i)
                                   : i < 16 ? 2.0
                                            : 1.0 / double(i); }},
      {"tall", 1000, 60, [](Eigen::Index i) { return std::pow(0.8, double(i)); }},
      {"wide", 60, 1000, [](Eigen::Index i) { return std::pow(0.8, double(i)); }},
      {"rank_deficient", 300, 200, [](Eigen::Index i) { return i < 7 ? 10.0 / double(i + 1) : 0.0; }},
  };
}

// 3000 × 400 with σ_i = 1/(1 + i): the gap σ_20/σ_21 ≈ 1.05 amplifies round-off differences.
Eigen::MatrixXd harmonicMatrix(std::uint64_t seed_offset) {
  std::mt19937_64 g(test::testSeed() + seed_offset);
  const Designed d{"harmonic", 3000, 400, [](Eigen::Index i) { return 1.0 / (1.0 + double(i)); }};
  Eigen::VectorXd s;
  return build(d, s, g);
}

// HMT: E‖A − UΣVᵀ‖ ≤ (1 + ε)σ_{k+1} with q = 2; issue 2 asks for ε = 0.1. An absolute floor of
// 1e-13·σ_1 covers round-off when σ_{k+1} = 0 (rank-deficient case).
constexpr double kErrorFactor = 1.1;
constexpr double kRoundoff = 1e-13;
constexpr double kOrthoTol = 1e-12;

TEST(RandomizedSvd, DesignedSpectraErrorBound) {
  const std::uint64_t seed = test::testSeed();
  for (const Designed& d : spectra()) {
    std::mt19937_64 g(seed + d.m * 7 + d.n);
    Eigen::VectorXd s;
    const Eigen::MatrixXd A = build(d, s, g);
    for (Eigen::Index k : {Eigen::Index(5), Eigen::Index(10)}) {
      RandomizedSvdOptions o;
      o.rank = k;
      o.oversampling = 10;
      o.power_iterations = 2;
      o.seed = seed;
      const SvdResult r = randomizedSvd(A, o);
      ASSERT_EQ(r.U.rows(), d.m);
      ASSERT_EQ(r.U.cols(), k);
      ASSERT_EQ(r.V.rows(), d.n);
      ASSERT_EQ(r.S.size(), k);
      EXPECT_EQ(r.passes, 2 * o.power_iterations + 2);
      const double err = spectralNorm(A - r.U * r.S.asDiagonal() * r.V.transpose());
      const double bound = kErrorFactor * s(k) + kRoundoff * s(0);
      std::printf("  %-18s %4ld x %-4ld k = %2ld: ||A - U S V^T||_2 / sigma_{k+1} = %.6f\n", d.name.c_str(),
                  long(d.m), long(d.n), long(k), s(k) > 0 ? err / s(k) : err / s(0));
      EXPECT_LE(err, bound) << d.name << " k = " << k << ": ‖A − UΣVᵀ‖₂ = " << err << ", σ_{k+1} = " << s(k)
                            << ", ratio " << err / s(k);
      EXPECT_LE(orthoError(r.U), kOrthoTol) << d.name;
      EXPECT_LE(orthoError(r.V), kOrthoTol) << d.name;
      for (Eigen::Index i = 0; i + 1 < k; ++i) EXPECT_GE(r.S(i), r.S(i + 1)) << d.name;
      // Each computed value is ≤ the true one (Rayleigh–Ritz from a subspace) up to round-off.
      for (Eigen::Index i = 0; i < k; ++i) EXPECT_LE(r.S(i), s(i) * (1 + 1e-12) + kRoundoff * s(0)) << d.name;
      if (d.name == "rank_deficient" && k > 7) {
        ASSERT_FALSE(r.warnings.empty());
        EXPECT_EQ(r.warnings[0].code, "rank_deficient");
      }
    }
  }
}

TEST(RandomizedSvd, SameSeedSameBitsDifferentSeedSameAccuracy) {
  std::mt19937_64 g(test::testSeed() + 3);
  Eigen::VectorXd s;
  const Eigen::MatrixXd A = build(spectra()[0], s, g);
  RandomizedSvdOptions o;
  o.rank = 10;
  const SvdResult a = randomizedSvd(A, o), b = randomizedSvd(A, o);
  EXPECT_TRUE((a.U.array() == b.U.array()).all());
  EXPECT_TRUE((a.S.array() == b.S.array()).all());
  EXPECT_TRUE((a.V.array() == b.V.array()).all());
  o.seed += 1;
  const SvdResult c = randomizedSvd(A, o);
  EXPECT_FALSE((a.U.array() == c.U.array()).all());
  EXPECT_TRUE(test::matricesNear(c.S, a.S, 1e-10, "singular values, other seed"));
}

// OpenMP threads (the sketch fill, and --threads in the CLI) never change a bit. OpenBLAS (pthread
// build) partitions its GEMMs by its own thread count, so across BLAS thread counts the results agree
// to round-off only; bitwise identity needs a fixed OPENBLAS_NUM_THREADS (documented limitation).
TEST(RandomizedSvd, IndependentOfThreadCount) {
  const Eigen::MatrixXd A = harmonicMatrix(5);
  RandomizedSvdOptions o;
  o.rank = 20;
  const int saved = omp_get_max_threads();
  auto run = [&](int omp_threads) {
    omp_set_num_threads(omp_threads);
    return randomizedSvd(A, o);
  };
  const SvdResult one = run(1), two = run(2);
  omp_set_num_threads(saved);
  EXPECT_TRUE((one.S.array() == two.S.array()).all()) << (one.S - two.S).cwiseAbs().maxCoeff();
  EXPECT_TRUE((one.U.array() == two.U.array()).all()) << (one.U - two.U).cwiseAbs().maxCoeff();
  EXPECT_TRUE((one.V.array() == two.V.array()).all()) << (one.V - two.V).cwiseAbs().maxCoeff();
  omp_set_num_threads(1);  // 5000 × 37 ≥ 2^17 entries: generated by the threads
  const Eigen::MatrixXd G1 = gaussianMatrix(5000, 37, 42);
  omp_set_num_threads(2);
  const Eigen::MatrixXd G2 = gaussianMatrix(5000, 37, 42);
  omp_set_num_threads(saved);
  EXPECT_TRUE((G1.array() == G2.array()).all());
  // A block of the sketch equals the same block of a larger sketch (counter-based generation).
  EXPECT_TRUE((gaussianMatrix(100, 5, 42, 200, 30).array() == G1.block(200, 30, 100, 5).array()).all());
#ifdef EIGEN_USE_BLAS
  openblas_set_num_threads(1);
  const SvdResult b1 = randomizedSvd(A, o);
  openblas_set_num_threads(2);
  const SvdResult b2 = randomizedSvd(A, o);
  openblas_set_num_threads(saved);
  // Round-off differences in the products, amplified at most by the gap σ_k/σ_{k+1} ≈ 1.05.
  EXPECT_TRUE(test::matricesNear(b1.S, b2.S, 1e-12, "S across BLAS threads"));
  EXPECT_TRUE(test::matricesNear(b1.U * b1.S.asDiagonal() * b1.V.transpose(),
                                 b2.U * b2.S.asDiagonal() * b2.V.transpose(), 1e-10,
                                 "USV^T across BLAS threads"));
#endif
}

TEST(RandomizedSvd, StackedOperatorEqualsConcatenatedMatrix) {
  std::mt19937_64 g(test::testSeed() + 9);
  const Designed d{"stack", 500, 240, [](Eigen::Index i) { return std::pow(0.85, double(i)); }};
  Eigen::VectorXd s;
  const Eigen::MatrixXd A = build(d, s, g);
  const Eigen::MatrixXd A1 = A.leftCols(100), A2 = A.middleCols(100, 60), A3 = A.rightCols(80);
  const DenseOperator o1(A1), o2(A2), o3(A3);
  const StackedOperator stacked({&o1, &o2, &o3});
  RandomizedSvdOptions o;
  o.rank = 12;
  const SvdResult rs = randomizedSvd(stacked, o), rm = randomizedSvd(A, o);
  EXPECT_EQ(rs.passes, rm.passes);
  EXPECT_TRUE(test::matricesNear(rs.S, rm.S, 1e-12, "singular values"));
  // Basis-invariant comparison: the rank-k approximations agree.
  EXPECT_TRUE(test::matricesNear(rs.U * rs.S.asDiagonal() * rs.V.transpose(),
                                 rm.U * rm.S.asDiagonal() * rm.V.transpose(), 1e-12, "U S V^T"));
}

TEST(RandomizedSvd, ResidualNormEstimateIsALowerBoundThatConverges) {
  std::mt19937_64 g(test::testSeed() + 13);
  Eigen::VectorXd s;
  const Eigen::MatrixXd A = build(spectra()[0], s, g);
  RandomizedSvdOptions o;
  o.rank = 8;
  o.error_estimate_iterations = 40;
  const SvdResult r = randomizedSvd(A, o);
  const double exact = spectralNorm(A - r.U * r.S.asDiagonal() * r.V.transpose());
  EXPECT_LE(r.residual_norm_estimate, exact * (1 + 1e-10));
  // σ_{k+2}/σ_{k+1} = e^{−0.5}: 40 iterations converge to far better than 1 %.
  EXPECT_GE(r.residual_norm_estimate, 0.99 * exact);
  EXPECT_EQ(r.passes, 6);  // the estimate's passes are not counted in the fit
}

TEST(RandomizedSvd, RejectsBadOptionsAndSizes) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(20, 10);
  RandomizedSvdOptions o;
  o.rank = 11;
  EXPECT_THROW(randomizedSvd(A, o), InputError);
  o.rank = 0;
  EXPECT_THROW(randomizedSvd(A, o), OptionError);
  o.rank = 3;
  o.oversampling = -1;
  EXPECT_THROW(randomizedSvd(A, o), OptionError);
  o.oversampling = 10;
  o.power_iterations = -2;
  EXPECT_THROW(randomizedSvd(A, o), OptionError);
  o.power_iterations = 2;
  Eigen::MatrixXd B = A;
  B(3, 4) = std::nan("");
  EXPECT_THROW(randomizedSvd(B, o), InputError);
  // l = k + p is clamped to min(m, n): k + p = 13 > 10 still gives the exact answer.
  const SvdResult r = randomizedSvd(A, o);
  EXPECT_EQ(r.sketch_size, 10);
  EXPECT_TRUE(
      test::matricesNear(r.S, Eigen::BDCSVD<Eigen::MatrixXd>(A).singularValues().head(3), 1e-13, "S"));
}

// CholeskyQR2 (Fukaya et al. 2014; Yamamoto et al. 2015): for cond(Y) below about u^{-1/2} both
// the orthogonality ‖QᵀQ − I‖ and the residual ‖Y − QR‖/‖Y‖ are O(u) (bounds with constants of order
// m l²u; 1e-13 relative is ≈ 500 u, far below them for these sizes, yet 1e6× above what a failed
// second pass leaves). Beyond that limit it must refuse, so that the Householder fallback runs.
TEST(CholeskyQr2, OrthonormalAndExactBelowTheLimitRefusesAbove) {
  std::mt19937_64 g(test::testSeed() + 23);
  const Eigen::Index m = 2000, l = 30;
  const Eigen::MatrixXd U = randomOrthonormal(m, l, g), W = randomOrthonormal(l, l, g);
  for (double cond : {1.0, 1e4, 1e6, 1e12}) {
    Eigen::VectorXd c(l);
    for (Eigen::Index i = 0; i < l; ++i) c(i) = std::pow(cond, -double(i) / double(l - 1));
    const Eigen::MatrixXd Y = U * c.asDiagonal() * W.transpose();
    Eigen::MatrixXd Q, R;
    const bool ok = choleskyQr2(Y, Q, R);
    if (cond > 1e9) {
      EXPECT_FALSE(ok) << "cond " << cond;
      continue;
    }
    ASSERT_TRUE(ok) << "cond " << cond;
    EXPECT_LE(orthoError(Q), 1e-13) << "cond " << cond;
    EXPECT_LE((Y - Q * R).norm(), 1e-13 * Y.norm()) << "cond " << cond;
    EXPECT_TRUE(R.isUpperTriangular(0.0)) << "cond " << cond;
    EXPECT_TRUE((R.diagonal().array() > 0).all()) << "cond " << cond;
    // The singular values of R are those of Y (designed) to O(u σ_1).
    const Eigen::VectorXd sr = Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues();
    EXPECT_LE((sr - c).cwiseAbs().maxCoeff(), 1e-13) << "cond " << cond;
  }
  Eigen::MatrixXd Yd = Eigen::MatrixXd::Random(500, 10), Q, R;
  Yd.col(7) = Yd.col(2) - 3.0 * Yd.col(5);  // exactly rank deficient
  EXPECT_FALSE(choleskyQr2(Yd, Q, R));
}

// The orthonormalisation changes round-off only: CholeskyQR2 and Householder give the same
// approximation up to round-off amplified by the gap σ_k/σ_{k+1} ≈ 1.05 (tolerances as across BLAS
// thread counts above).
TEST(RandomizedSvd, CholeskyQr2AndHouseholderAgree) {
  const Eigen::MatrixXd A = harmonicMatrix(29);
  RandomizedSvdOptions o;
  o.rank = 20;
  const SvdResult c = randomizedSvd(A, o);
  o.orthonormalisation = RandomizedSvdOptions::Orthonormalisation::kHouseholder;
  const SvdResult h = randomizedSvd(A, o);
  EXPECT_TRUE(test::matricesNear(c.S, h.S, 1e-12, "S, CholeskyQR2 vs Householder"));
  EXPECT_TRUE(test::matricesNear(c.U * c.S.asDiagonal() * c.V.transpose(),
                                 h.U * h.S.asDiagonal() * h.V.transpose(), 1e-10,
                                 "U S V^T, CholeskyQR2 vs Householder"));
  EXPECT_LE(orthoError(c.U), kOrthoTol);
  EXPECT_LE(orthoError(c.V), kOrthoTol);
}

// Mixed precision: the range is found with float32 products, the projection is double, so the
// HMT bound (1 + ε)σ_{k+1} with ε = 0.1 still holds; singular values differ from the double run by
// float round-off relative to σ_1 (≈ 6e-8·√n amplified by the gap ≈ 1.05: 1e-5 relative to σ_1 is
// generous and still 1e3× below the σ_k spacing the test can resolve). A spectrum spanning more
// than single_precision_min_ratio over the sketch switches back to double with a warning.
TEST(RandomizedSvd, SinglePrecisionIterationsKeepTheBound) {
  const Eigen::MatrixXd A = harmonicMatrix(31);  // σ_i = 1/(1 + i)
  RandomizedSvdOptions o;
  o.rank = 20;
  const SvdResult d = randomizedSvd(A, o);
  o.single_precision_iterations = true;
  const SvdResult f = randomizedSvd(A, o);
  EXPECT_TRUE(f.warnings.empty()) << f.warnings.front().message;
  EXPECT_EQ(f.passes, 2 * o.power_iterations + 3);  // + the float conversion
  const double sk1 = 1.0 / 21.0;
  EXPECT_LE(spectralNorm(A - f.U * f.S.asDiagonal() * f.V.transpose()), kErrorFactor * sk1);
  EXPECT_LE((f.S - d.S).cwiseAbs().maxCoeff(), 1e-5 * d.S(0));
  EXPECT_LE(orthoError(f.U), kOrthoTol);
  EXPECT_LE(orthoError(f.V), kOrthoTol);
  // The same on 1 and 2 OpenMP threads, bit for bit.
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const SvdResult f1 = randomizedSvd(A, o);
  omp_set_num_threads(2);
  const SvdResult f2 = randomizedSvd(A, o);
  omp_set_num_threads(saved);
  EXPECT_TRUE((f1.U.array() == f2.U.array()).all());
  EXPECT_TRUE((f1.S.array() == f2.S.array()).all());

  std::mt19937_64 g(test::testSeed() + 37);
  Eigen::VectorXd s;
  const Eigen::MatrixXd B = build(spectra()[0], s, g);  // σ_i = e^{−i/2}: σ_20/σ_1 ≈ 7e-5
  o.rank = 10;
  const SvdResult b = randomizedSvd(B, o);
  ASSERT_FALSE(b.warnings.empty());
  EXPECT_EQ(b.warnings.front().code, "single_precision_off");
  EXPECT_LE(spectralNorm(B - b.U * b.S.asDiagonal() * b.V.transpose()), kErrorFactor * s(10));
  const DenseOperator op(B);
  EXPECT_EQ(randomizedSvd(op, o).warnings.back().code, "single_precision_off");
  o.single_precision_min_ratio = 0.0;
  EXPECT_THROW(randomizedSvd(B, o), OptionError);
}

TEST(ExactSvd, MethodsAgreeWithDesignedSpectrum) {
  std::mt19937_64 g(test::testSeed() + 17);
  for (const Designed& d : {spectra()[1], spectra()[5], spectra()[6]}) {
    Eigen::VectorXd s;
    const Eigen::MatrixXd A = build(d, s, g);
    for (auto method : {ExactSvdOptions::Method::kAuto, ExactSvdOptions::Method::kBdcSvd,
                        ExactSvdOptions::Method::kJacobi}) {
      ExactSvdOptions o;
      o.method = method;
      const SvdResult r = exactSvd(A, o);
      EXPECT_TRUE(test::matricesNear(r.S, s, 1e-13, d.name + " singular values (" + r.method + ")"));
      EXPECT_TRUE(
          test::matricesNear(r.U * r.S.asDiagonal() * r.V.transpose(), A, 1e-13, d.name + " U S V^T"));
      EXPECT_LE(orthoError(r.U), kOrthoTol);
      EXPECT_LE(orthoError(r.V), kOrthoTol);
    }
  }
  if (lapackAvailable()) {
    EXPECT_EQ(exactSvd(Eigen::MatrixXd::Identity(3, 3)).method, "gesdd");
  }
  ExactSvdOptions o;
  o.rank = 2;
  const SvdResult r = exactSvd(Eigen::MatrixXd::Random(7, 5), o);
  EXPECT_EQ(r.U.cols(), 2);
  EXPECT_EQ(r.V.cols(), 2);
  o.rank = 6;
  EXPECT_THROW(exactSvd(Eigen::MatrixXd::Random(7, 5), o), InputError);
}

TEST(SvdFrontEnd, ChoosesMethodBySizeAndMaterialisesOperators) {
  SvdOptions o;
  o.rank = 10;
  EXPECT_EQ(chooseSvdMethod(1000, 150, o), SvdOptions::Method::kExact);  // min ≤ exact_below
  EXPECT_EQ(chooseSvdMethod(20000, 2000, o), SvdOptions::Method::kRandomized);
  EXPECT_EQ(chooseSvdMethod(20000, 60, o), SvdOptions::Method::kExact);
  o.rank = 0;
  EXPECT_EQ(chooseSvdMethod(20000, 2000, o), SvdOptions::Method::kExact);  // all triplets
  std::mt19937_64 g(test::testSeed() + 19);
  Eigen::VectorXd s;
  const Eigen::MatrixXd A = build(spectra()[0], s, g);
  const DenseOperator op(A);
  o.rank = 6;
  const SvdResult ro = svd(op, o), rm = svd(A, o);
  EXPECT_NE(ro.method, "randomized");
  EXPECT_TRUE(test::matricesNear(ro.S, s.head(6), 1e-13, "operator exact S"));
  EXPECT_TRUE(test::matricesNear(rm.S, s.head(6), 1e-13, "matrix exact S"));
  o.method = SvdOptions::Method::kRandomized;
  EXPECT_EQ(svd(op, o).method, "randomized");
  o.method = SvdOptions::Method::kExact;
  o.max_dense_entries = 100;
  EXPECT_THROW(svd(op, o), InputError);
}

// Fused power steps (one orthonormalisation per application of AᵀA, fused_power_steps): on
// σ_i = e^{−i/2} with l = 20, cond(AᵀA W) ≈ (σ_1/σ_20)² ≈ 2e8 exceeds fused_condition_limit = 1e6,
// so the guard switches to per-product orthonormalisation (warning) and with q = 0 recomputes
// Bᵀ = AᵀQ by one more pass (cond(R_y)² ≈ 2e8 too). The fit is then as accurate as the per-product
// scheme (HMT Alg. 4.4): same error ratio to the round-off of the first fused step, u·cond(Z) ≈
// 2e-8 relative to σ_1 (σ_1/σ_11 = e^5 ≈ 150 times that relative to σ_{k+1}: 1e-5 bounds it).
TEST(RandomizedSvd, FusedPowerStepsGuardKeepsTheAccuracy) {
  std::mt19937_64 g(test::testSeed() + 41);
  Eigen::VectorXd s;
  const Eigen::MatrixXd A = build(spectra()[0], s, g);  // fast_decay, 400 × 200
  RandomizedSvdOptions o;
  o.rank = 10;
  const SvdResult fused = randomizedSvd(A, o);
  o.fused_power_steps = false;
  const SvdResult per_product = randomizedSvd(A, o);
  ASSERT_FALSE(fused.warnings.empty());
  EXPECT_EQ(fused.warnings.back().code, "power_steps_unfused");
  EXPECT_TRUE(per_product.warnings.empty());
  EXPECT_EQ(fused.passes, 6);
  const double ef = spectralNorm(A - fused.U * fused.S.asDiagonal() * fused.V.transpose()) / s(10);
  const double ep =
      spectralNorm(A - per_product.U * per_product.S.asDiagonal() * per_product.V.transpose()) / s(10);
  std::printf("  fast_decay k = 10: error ratio guarded fused %.9f, per product %.9f\n", ef, ep);
  EXPECT_LE(ef, kErrorFactor);
  EXPECT_NEAR(ef, ep, 1e-5);
  EXPECT_TRUE(test::matricesNear(fused.S, per_product.S, 1e-10, "S, guarded fused vs per product"));
  o.fused_power_steps = true;
  o.power_iterations = 0;
  const SvdResult q0 = randomizedSvd(A, o);
  EXPECT_EQ(q0.passes, 3);  // AΩ and AᵀAΩ fused, then Bᵀ = AᵀQ again: cond(R_y)² > limit
  o.fused_power_steps = false;
  const SvdResult q0p = randomizedSvd(A, o);
  EXPECT_EQ(q0p.passes, 2);
  EXPECT_TRUE(test::matricesNear(q0.S, q0p.S, 1e-10, "S, q = 0, guarded fused vs per product"));
}

// On σ_i = 1/(1 + i) (cond(AᵀA W) ≈ 30² ≪ 1e6) the steps stay fused and agree with the per-product
// scheme, and the AVX-512 kernel with the BLAS products, to round-off amplified by the gap
// σ_20/σ_21 ≈ 1.05 (the tolerances of CholeskyQr2AndHouseholderAgree).
TEST(RandomizedSvd, FusedStepsAndKernelAgreeWithPerProductBlas) {
  const Eigen::MatrixXd A = harmonicMatrix(43);
  RandomizedSvdOptions o;
  o.rank = 20;
  const SvdResult fused = randomizedSvd(A, o);
  EXPECT_TRUE(fused.warnings.empty()) << fused.warnings.front().message;
  EXPECT_EQ(fused.passes, 6);
  o.native_kernel = false;
  const SvdResult blas = randomizedSvd(A, o);
  o.fused_power_steps = false;
  const SvdResult per_product = randomizedSvd(A, o);
  const Eigen::MatrixXd F = fused.U * fused.S.asDiagonal() * fused.V.transpose();
  for (const SvdResult* r : {&blas, &per_product}) {
    EXPECT_EQ(r->passes, 6);
    EXPECT_TRUE(test::matricesNear(fused.S, r->S, 1e-12, "S"));
    EXPECT_TRUE(test::matricesNear(F, r->U * r->S.asDiagonal() * r->V.transpose(), 1e-10, "U S V^T"));
  }
  EXPECT_LE(orthoError(fused.U), kOrthoTol);
  EXPECT_LE(orthoError(fused.V), kOrthoTol);
  o.power_iterations = 0;
  o.fused_power_steps = true;
  EXPECT_EQ(randomizedSvd(A, o).passes, 2);  // cond(R_y)² ≈ 1e3: Bᵀ from the fused pass
}

}  // namespace
}  // namespace snaprom
