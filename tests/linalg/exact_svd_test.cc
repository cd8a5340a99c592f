// exactSvd's kLeading path (QR/LQ + dgebrd, every σ by dqds, the leading vectors by dbdsvdx) against
// two references nobody here wrote: the designed spectrum of A = U₀ diag(σ) V₀ᵀ (random orthogonal
// U₀, V₀) and Eigen's own two-sided JacobiSVD (HouseholderQR preconditioner, which Eigen does
// not map to LAPACK). Tall, wide, near-square and rank-deficient shapes; values only; options.
//
// Tolerances. A backward-stable SVD returns the exact SVD of A + ΔA with ‖ΔA‖₂ ≤ c(m, n)·ε·‖A‖₂;
// Weyl gives |σ̂_i − σ_i| ≤ ‖ΔA‖₂ and Wedin sin∠(span Û_k, span U_k) ≤ ‖ΔA‖₂ / (σ_k − σ_{k+1}).
// Forming A in floating point adds another O(√n ε ‖A‖) to the distance from the designed factors.
// With n ≤ 400 we bound ‖ΔA‖₂ by kBackward = 100·ε·σ₁ per factorization (c(m, n) for Householder
// QR + bidiagonalization is O(n) with small constants).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "core/error.h"
#include "linalg/exact_svd.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kBackward = 100 * kEps;  // ‖ΔA‖₂ / σ₁ of one factorization, see above

Eigen::MatrixXd randomOrthonormal(Eigen::Index m, Eigen::Index k, std::mt19937_64& g) {
  std::normal_distribution<double> d;
  Eigen::MatrixXd G(m, k);
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index i = 0; i < m; ++i) G(i, j) = d(g);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(G);
  return qr.householderQ() * Eigen::MatrixXd::Identity(m, k);
}

struct Case {
  std::string name;
  Eigen::Index m, n, rank;  // rank < min(m, n): exact zero singular values
  double decay;             // σ_i = decay^i
};

struct Built {
  Eigen::MatrixXd A, U0, V0;
  Eigen::VectorXd s;  // all min(m, n) designed values (zeros past the rank)
};

Built build(const Case& c, std::mt19937_64& g) {
  Built b;
  const Eigen::Index r = std::min(c.m, c.n);
  b.s = Eigen::VectorXd::Zero(r);
  for (Eigen::Index i = 0; i < c.rank; ++i) b.s(i) = std::pow(c.decay, static_cast<double>(i));
  b.U0 = randomOrthonormal(c.m, r, g);
  b.V0 = randomOrthonormal(c.n, r, g);
  b.A = b.U0 * b.s.asDiagonal() * b.V0.transpose();
  return b;
}

// sin of the largest principal angle between span(X) and span(Y) (orthonormal columns).
double sinAngle(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  const Eigen::MatrixXd P = X - Y * (Y.transpose() * X);
  return Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::FullPivHouseholderQRPreconditioner>(P).singularValues()(0);
}

double orthoError(const Eigen::MatrixXd& U) {
  return (U.transpose() * U - Eigen::MatrixXd::Identity(U.cols(), U.cols())).cwiseAbs().maxCoeff();
}

ExactSvdOptions leading(Eigen::Index k) {
  ExactSvdOptions o;
  o.method = ExactSvdOptions::Method::kLeading;
  o.vectors = k;
  return o;
}

// QR path (m ≥ 1.6 n, and the transposed wide case), plain bidiagonalization (near-square), and
// rank-deficient inputs. σ_i = 0.8^i: gap σ_k − σ_{k+1} = 0.2 σ_k.
std::vector<Case> cases() {
  return {{"tall 400x60", 400, 60, 60, 0.8},           {"wide 60x400", 60, 400, 60, 0.8},
          {"near-square 120x100", 120, 100, 100, 0.8}, {"wide near-square 100x120", 100, 120, 100, 0.8},
          {"square 90x90", 90, 90, 90, 0.8},           {"tall rank 20 of 300x50", 300, 50, 20, 0.8},
          {"wide rank 20 of 50x300", 50, 300, 20, 0.8}};
}

TEST(ExactSvdLeading, ValuesAndLeadingVectorsMatchDesignAndJacobi) {
  if (!lapackAvailable()) GTEST_SKIP() << "kLeading falls back to BDCSVD without LAPACKE";
  std::mt19937_64 g(test::testSeed() + 31);
  const Eigen::Index k = 8;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Built b = build(c, g);
    const SvdResult r = exactSvd(b.A, leading(k));
    EXPECT_EQ(r.method, "leading");
    const Eigen::Index p = std::min(c.m, c.n);
    ASSERT_EQ(r.S.size(), p);
    ASSERT_EQ(r.U.rows(), c.m);
    ASSERT_EQ(r.U.cols(), k);
    ASSERT_EQ(r.V.rows(), c.n);
    ASSERT_EQ(r.V.cols(), k);
    const Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::HouseholderQRPreconditioner> jac(
        b.A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    // Weyl: every σ within the backward error of the factorization (+ forming A) of the design,
    // and within two backward errors of Jacobi's.
    const double sigma1 = b.s(0);
    EXPECT_LT((r.S - b.s).cwiseAbs().maxCoeff(), 2 * kBackward * sigma1);
    EXPECT_LT((r.S - jac.singularValues()).cwiseAbs().maxCoeff(), 2 * kBackward * sigma1);
    for (Eigen::Index i = 1; i < p; ++i) EXPECT_GE(r.S(i - 1), r.S(i));
    // Wedin: leading k subspaces with gap 0.2 σ_k; every single vector with gap 0.2 σ_i (min. of
    // the gaps on both sides is 0.2·0.8 σ_{i−1}·… ≥ 0.16 σ_i) compared up to sign.
    const double gapk = b.s(k - 1) - b.s(k);
    EXPECT_LT(sinAngle(r.U, b.U0.leftCols(k)), 2 * kBackward * sigma1 / gapk);
    EXPECT_LT(sinAngle(r.V, b.V0.leftCols(k)), 2 * kBackward * sigma1 / gapk);
    for (Eigen::Index i = 0; i < k; ++i) {
      const double gap = 0.16 * b.s(i);
      const double su = r.U.col(i).dot(jac.matrixU().col(i)) < 0 ? -1.0 : 1.0;
      const double sv = r.V.col(i).dot(jac.matrixV().col(i)) < 0 ? -1.0 : 1.0;
      EXPECT_LT((r.U.col(i) - su * jac.matrixU().col(i)).norm(), 4 * kBackward * sigma1 / gap) << "u_" << i;
      EXPECT_LT((r.V.col(i) - sv * jac.matrixV().col(i)).norm(), 4 * kBackward * sigma1 / gap) << "v_" << i;
      EXPECT_DOUBLE_EQ(su, sv) << "u_i and v_i pair with the same sign (A v_i = σ_i u_i)";
    }
    // Orthonormal (Householder back-transformation of orthonormal bidiagonal vectors) and a
    // residual at the backward-error level: ‖A V_k − U_k S_k‖ ≤ ‖ΔA‖.
    EXPECT_LT(orthoError(r.U), 50 * kEps);
    EXPECT_LT(orthoError(r.V), 50 * kEps);
    const Eigen::MatrixXd res = b.A * r.V - r.U * r.S.head(k).asDiagonal();
    EXPECT_LT(res.norm(), 2 * kBackward * sigma1 * std::sqrt(static_cast<double>(k)));
  }
}

TEST(ExactSvdLeading, RankDeficientTrailingValuesAreAtRoundOffLevel) {
  if (!lapackAvailable()) GTEST_SKIP();
  std::mt19937_64 g(test::testSeed() + 32);
  for (const Case& c : {Case{"tall", 300, 50, 20, 0.8}, Case{"wide", 50, 300, 20, 0.8}}) {
    SCOPED_TRACE(c.name);
    const Built b = build(c, g);
    const SvdResult r = exactSvd(b.A, leading(c.rank));
    // The numerical rank rule of the fits (max(m, n)·ε·σ₁) sees exactly the designed rank.
    const double tol = static_cast<double>(std::max(c.m, c.n)) * kEps * r.S(0);
    Eigen::Index rank = 0;
    while (rank < r.S.size() && r.S(rank) > tol) ++rank;
    EXPECT_EQ(rank, c.rank);
    EXPECT_LT(r.S.tail(r.S.size() - c.rank).maxCoeff(), 2 * kBackward * b.s(0));
    // σ_20 = 0.8^19 ≈ 0.014 σ₁ against a zero σ_21: the whole range is resolved.
    EXPECT_LT(sinAngle(r.U, b.U0.leftCols(c.rank)), 2 * kBackward * b.s(0) / b.s(c.rank - 1));
    EXPECT_LT(sinAngle(r.V, b.V0.leftCols(c.rank)), 2 * kBackward * b.s(0) / b.s(c.rank - 1));
  }
}

// Asking for more vectors than the rank reaches into the cluster of zero singular values (dbdsdc
// path): the range part is still exact, every vector orthonormal and A v_i = σ_i u_i.
TEST(ExactSvdLeading, VectorsPastTheRankAndRepeatedValues) {
  if (!lapackAvailable()) GTEST_SKIP();
  std::mt19937_64 g(test::testSeed() + 34);
  for (const Case& c : {Case{"tall", 300, 50, 6, 0.5}, Case{"wide", 40, 300, 6, 0.5}}) {
    SCOPED_TRACE(c.name);
    const Built b = build(c, g);
    const SvdResult r = exactSvd(b.A, leading(c.rank + 3));
    ASSERT_EQ(r.U.cols(), c.rank + 3);
    EXPECT_LT(sinAngle(r.U.leftCols(c.rank), b.U0.leftCols(c.rank)),
              2 * kBackward * b.s(0) / b.s(c.rank - 1));
    EXPECT_LT(orthoError(r.U), 50 * kEps);
    EXPECT_LT(orthoError(r.V), 50 * kEps);
    EXPECT_LT((b.A * r.V - r.U * r.S.head(c.rank + 3).asDiagonal()).norm(), 4 * kBackward * b.s(0));
  }
  // σ = (1, 1, 1, 0.5, 0.25, …): the three leading vectors are any basis of one subspace (gap 0.5).
  Built b;
  const Eigen::Index m = 200, n = 60;
  b.s.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) b.s(i) = i < 3 ? 1.0 : std::pow(0.5, static_cast<double>(i - 2));
  b.U0 = randomOrthonormal(m, n, g);
  b.V0 = randomOrthonormal(n, n, g);
  b.A = b.U0 * b.s.asDiagonal() * b.V0.transpose();
  const SvdResult r = exactSvd(b.A, leading(3));
  EXPECT_LT((r.S - b.s).cwiseAbs().maxCoeff(), 2 * kBackward);
  EXPECT_LT(sinAngle(r.U, b.U0.leftCols(3)), 2 * kBackward / 0.5);
  EXPECT_LT(sinAngle(r.V, b.V0.leftCols(3)), 2 * kBackward / 0.5);
  EXPECT_LT(orthoError(r.U), 50 * kEps);
}

TEST(ExactSvdLeading, OneSideValuesOnlyAndRankOptions) {
  std::mt19937_64 g(test::testSeed() + 33);
  const Built b = build(Case{"wide", 40, 200, 40, 0.7}, g);
  ExactSvdOptions o = leading(5);
  o.compute_v = false;
  const SvdResult u_only = exactSvd(b.A, o);
  EXPECT_EQ(u_only.U.cols(), 5);
  EXPECT_EQ(u_only.V.size(), 0);
  EXPECT_EQ(u_only.S.size(), 40);
  o.compute_u = false;
  o.compute_v = true;
  const SvdResult v_only = exactSvd(b.A, o);
  EXPECT_EQ(v_only.U.size(), 0);
  EXPECT_EQ(v_only.V.cols(), 5);
  // The same σ whatever vectors are asked for (the values never depend on the vector stage).
  EXPECT_TRUE((u_only.S.array() == v_only.S.array()).all());
  o.compute_u = o.compute_v = false;
  const SvdResult none = exactSvd(b.A, o);
  EXPECT_TRUE((none.S.array() == u_only.S.array()).all());
  EXPECT_EQ(none.U.size() + none.V.size(), 0);
  ExactSvdOptions z = leading(0);
  const SvdResult zero = exactSvd(b.A, z);
  EXPECT_EQ(zero.U.rows(), 40);
  EXPECT_EQ(zero.U.cols(), 0);
  EXPECT_TRUE((zero.S.array() == u_only.S.array()).all());
  // rank truncates the values, vectors the vectors; any method honours `vectors`.
  for (auto m : {ExactSvdOptions::Method::kLeading, ExactSvdOptions::Method::kBdcSvd,
                 ExactSvdOptions::Method::kGesdd}) {
    if (m == ExactSvdOptions::Method::kGesdd && !lapackAvailable()) continue;
    ExactSvdOptions t;
    t.method = m;
    t.rank = 10;
    t.vectors = 3;
    const SvdResult r = exactSvd(b.A, t);
    EXPECT_EQ(r.S.size(), 10);
    EXPECT_EQ(r.U.cols(), 3);
    EXPECT_EQ(r.V.cols(), 3);
    EXPECT_LT((r.S - b.s.head(10)).cwiseAbs().maxCoeff(), 2 * kBackward * b.s(0));
  }
  ExactSvdOptions bad;
  bad.vectors = -2;
  EXPECT_THROW(exactSvd(b.A, bad), OptionError);
  bad.vectors = 11;
  bad.rank = 10;
  EXPECT_THROW(exactSvd(b.A, bad), InputError);
  // 1 × n and n × 1.
  const Eigen::MatrixXd row = b.A.topRows(1), col = b.A.topRows(1).transpose();
  for (const Eigen::MatrixXd* M : {&row, &col}) {
    const SvdResult r = exactSvd(*M, leading(1));
    ASSERT_EQ(r.S.size(), 1);
    EXPECT_NEAR(r.S(0), M->norm(), 4 * kEps * M->norm());
    EXPECT_LT((r.U * r.S.asDiagonal() * r.V.transpose() - *M).norm(), 4 * kEps * M->norm());
  }
}

}  // namespace
}  // namespace snaprom
