// Lyapunov / Stein solvers (docs/design.md §3): residuals on random stable systems with complex eigenvalues,
// an independent Kronecker-form reference, error handling, and the PSD factor.
#include "linalg/lyapunov.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "core/error.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::MatrixXd gaussian(Eigen::Index r, Eigen::Index c, std::mt19937_64& g) {
  std::normal_distribution<double> d;
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = d(g);
  return M;
}

// Non-normal A = V T Vᵀ (V random orthogonal) with T quasi-triangular: 2×2 blocks [[a, b], [−c, a]]
// (b, c > 0: eigenvalues a ± i√(bc), so complex pairs are guaranteed) and a random strictly upper
// part of size ~1. Continuous: Re λ = a ∈ [−margin − 1, −margin]; discrete: |λ| ≤ radius.
Eigen::MatrixXd quasiTriangular(Eigen::Index n, std::mt19937_64& g, bool discrete, double m) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd T = gaussian(n, n, g).triangularView<Eigen::StrictlyUpper>();
  T /= std::sqrt(double(n));
  for (Eigen::Index i = 0; i < n; i += 2) {
    if (i + 1 < n) {
      const double b = 0.2 + u(g), c = 0.2 + u(g);
      double a = discrete ? 0.0 : -m - u(g);
      double s = 1.0;
      if (discrete) {  // scale the block so that |λ| = m·(0.5 + 0.5 u)
        const double mod = m * (0.5 + 0.5 * u(g));
        a = mod * (2 * u(g) - 1) * 0.7;
        s = std::sqrt(std::max(mod * mod - a * a, 1e-4) / (b * c));
      }
      T(i, i) = T(i + 1, i + 1) = a;
      T(i, i + 1) = s * b;
      T(i + 1, i) = -s * c;
    } else {
      T(i, i) = discrete ? m * (2 * u(g) - 1) : -m - u(g);
    }
  }
  const Eigen::MatrixXd V = Eigen::HouseholderQR<Eigen::MatrixXd>(gaussian(n, n, g)).householderQ();
  return V * T * V.transpose();
}
Eigen::MatrixXd stableContinuous(Eigen::Index n, std::mt19937_64& g, double margin = 0.5) {
  return quasiTriangular(n, g, false, margin);
}
Eigen::MatrixXd stableDiscrete(Eigen::Index n, std::mt19937_64& g, double radius = 0.9) {
  return quasiTriangular(n, g, true, radius);
}

int complexCount(const Eigen::MatrixXd& A) {
  return int((A.eigenvalues().imag().array().abs() > 1e-10).count());
}

// Backward-stable solvers give ‖R‖ ≈ c·n·ε·‖A‖‖X‖; for these well-separated spectra ‖X‖ ≲ ‖Q‖/margin,
// so 1e-12 relative to ‖Q‖ leaves a factor ≳ 10 above n·ε·‖A‖ at n = 300.
constexpr double kResidualTol = 1e-12;

class LyapunovRandom : public ::testing::TestWithParam<int> {};

TEST_P(LyapunovRandom, ContinuousResidual) {
  const int n = GetParam();
  std::mt19937_64 g(test::testSeed() + n);
  const Eigen::MatrixXd A = stableContinuous(n, g);
  ASSERT_GT(complexCount(A), 0) << "test system should have complex eigenvalues";
  const Eigen::MatrixXd B = gaussian(n, 3, g);
  const Eigen::MatrixXd Q = B * B.transpose();
  const LyapunovResult r = solveContinuousLyapunov(A, Q, LyapunovOptions{});
  const double res = (A * r.X + r.X * A.transpose() + Q).norm() / Q.norm();
  EXPECT_LE(res, kResidualTol) << r.summary();
  EXPECT_NEAR(r.relative_residual, res, 1e-3 * res + 1e-300);
  EXPECT_TRUE(r.warnings.empty()) << r.summary();
  EXPECT_LT(r.spectral_abscissa_or_radius, -0.49);
  // Controllability Gramian of a stable system is PSD.
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.X).eigenvalues().minCoeff(),
            -1e-10 * r.X.norm());
  // The MatrixXd entry point gives the same solution.
  EXPECT_TRUE(test::matricesNear(solveContinuousLyapunov(A, Q), r.X, 0.0, "X"));
}

TEST_P(LyapunovRandom, DiscreteResidual) {
  const int n = GetParam();
  std::mt19937_64 g(test::testSeed() + 1000 + n);
  const Eigen::MatrixXd A = stableDiscrete(n, g);
  ASSERT_GT(complexCount(A), 0);
  const Eigen::MatrixXd B = gaussian(n, 2, g);
  const Eigen::MatrixXd Q = B * B.transpose();
  const LyapunovResult r = solveDiscreteLyapunov(A, Q, LyapunovOptions{});
  const double res = (A * r.X * A.transpose() - r.X + Q).norm() / Q.norm();
  EXPECT_LE(res, kResidualTol) << r.summary();
  EXPECT_LT(r.spectral_abscissa_or_radius, 0.9 + 1e-10);
  EXPECT_TRUE(r.warnings.empty()) << r.summary();
}

TEST_P(LyapunovRandom, NonsymmetricRightHandSide) {
  // With symmetrize = false any Q is solved as given (Sylvester form of the same operator).
  const int n = GetParam();
  std::mt19937_64 g(test::testSeed() + 2000 + n);
  const Eigen::MatrixXd A = stableContinuous(n, g), Q = gaussian(n, n, g);
  LyapunovOptions o;
  o.symmetrize = false;
  const LyapunovResult r = solveContinuousLyapunov(A, Q, o);
  EXPECT_LE(r.relative_residual, kResidualTol) << r.summary();
  const Eigen::MatrixXd Ad = stableDiscrete(n, g);
  const LyapunovResult rd = solveDiscreteLyapunov(Ad, Q, o);
  EXPECT_LE(rd.relative_residual, kResidualTol) << rd.summary();
}

TEST_P(LyapunovRandom, SharedSchurFormBothGramians) {
  // One Schur form of A serves A X Aᵀ − X + BBᵀ = 0 and Aᵀ Y A − Y + CᵀC = 0 (flipped form J Tᵀ J),
  // and the continuous pair likewise; each is checked by its own residual.
  const int n = GetParam();
  std::mt19937_64 g(test::testSeed() + 3000 + n);
  const Eigen::MatrixXd Ad = stableDiscrete(n, g), Ac = stableContinuous(n, g);
  const Eigen::MatrixXd B = gaussian(n, 2, g), C = gaussian(3, n, g);
  const Eigen::MatrixXd Qc = B * B.transpose(), Qo = C.transpose() * C;
  const RealSchurForm sd = realSchurForm(Ad), sc = realSchurForm(Ac);
  EXPECT_LE((sd.U * sd.T * sd.U.transpose() - Ad).norm(), 1e-12 * Ad.norm());
  const LyapunovOptions o;
  const LyapunovResult xd = solveDiscreteLyapunov(sd, Ad, Qc, false, o);
  const LyapunovResult yd = solveDiscreteLyapunov(sd, Ad, Qo, true, o);
  EXPECT_LE((Ad * xd.X * Ad.transpose() - xd.X + Qc).norm() / Qc.norm(), kResidualTol) << xd.summary();
  EXPECT_LE((Ad.transpose() * yd.X * Ad - yd.X + Qo).norm() / Qo.norm(), kResidualTol) << yd.summary();
  const LyapunovResult xc = solveContinuousLyapunov(sc, Ac, Qc, false, o);
  const LyapunovResult yc = solveContinuousLyapunov(sc, Ac, Qo, true, o);
  EXPECT_LE((Ac * xc.X + xc.X * Ac.transpose() + Qc).norm() / Qc.norm(), kResidualTol) << xc.summary();
  EXPECT_LE((Ac.transpose() * yc.X + yc.X * Ac + Qo).norm() / Qo.norm(), kResidualTol) << yc.summary();
  for (const LyapunovResult* r : {&xd, &yd, &xc, &yc}) {
    EXPECT_LE(r->relative_residual, kResidualTol);
    EXPECT_TRUE(r->warnings.empty()) << r->summary();
  }
  // The eigenvalues of the Schur form are those of A (continuous: every Re λ < −margin).
  EXPECT_LT(sc.eigenvalues().real().maxCoeff(), -0.49);
  EXPECT_LT(sd.eigenvalues().cwiseAbs().maxCoeff(), 0.9 + 1e-10);
  EXPECT_THROW(
      solveDiscreteLyapunov(sd, Ad.topLeftCorner(n - 1, n - 1), Qc.topLeftCorner(n - 1, n - 1), true, o),
      InputError);
}

TEST_P(LyapunovRandom, FactoredRightHandSideSolvesTheSameEquation) {
  // Q = F Fᵀ given as its factor (B, or Cᵀ for the observability form): each solution is checked by
  // its own residual against A and Q = F Fᵀ, and equals the solution from Q itself to round-off.
  const int n = GetParam();
  std::mt19937_64 g(test::testSeed() + 4000 + n);
  const Eigen::MatrixXd Ad = stableDiscrete(n, g), Ac = stableContinuous(n, g);
  const Eigen::MatrixXd B = gaussian(n, 2, g), Ct = gaussian(n, 3, g);
  const Eigen::MatrixXd Qc = B * B.transpose(), Qo = Ct * Ct.transpose();
  const RealSchurForm sd = realSchurForm(Ad), sc = realSchurForm(Ac);
  const LyapunovOptions o;
  const LyapunovResult xd = solveDiscreteLyapunovFactored(sd, Ad, B, false, o);
  const LyapunovResult yd = solveDiscreteLyapunovFactored(sd, Ad, Ct, true, o);
  const LyapunovResult xc = solveContinuousLyapunovFactored(sc, Ac, B, false, o);
  const LyapunovResult yc = solveContinuousLyapunovFactored(sc, Ac, Ct, true, o);
  EXPECT_LE((Ad * xd.X * Ad.transpose() - xd.X + Qc).norm() / Qc.norm(), kResidualTol) << xd.summary();
  EXPECT_LE((Ad.transpose() * yd.X * Ad - yd.X + Qo).norm() / Qo.norm(), kResidualTol) << yd.summary();
  EXPECT_LE((Ac * xc.X + xc.X * Ac.transpose() + Qc).norm() / Qc.norm(), kResidualTol) << xc.summary();
  EXPECT_LE((Ac.transpose() * yc.X + yc.X * Ac + Qo).norm() / Qo.norm(), kResidualTol) << yc.summary();
  // Same solution as the unfactored call: both solve one well-conditioned equation, so they agree to
  // the residual level times the condition number's scale (≤ 1/(1 − ρ²) here).
  const LyapunovResult xd0 = solveDiscreteLyapunov(sd, Ad, Qc, false, o);
  const LyapunovResult yc0 = solveContinuousLyapunov(sc, Ac, Qo, true, o);
  EXPECT_LE((xd.X - xd0.X).norm(), 1e3 * kResidualTol * xd0.X.norm());
  EXPECT_LE((yc.X - yc0.X).norm(), 1e3 * kResidualTol * yc0.X.norm());
  for (const LyapunovResult* r : {&xd, &yd, &xc, &yc}) {
    EXPECT_LE(r->relative_residual, kResidualTol);
    EXPECT_TRUE(r->warnings.empty()) << r->summary();
  }
  EXPECT_THROW(solveDiscreteLyapunovFactored(sd, Ad, B.topRows(n - 1), false, o), InputError);
}

INSTANTIATE_TEST_SUITE_P(Sizes, LyapunovRandom, ::testing::Values(5, 50, 300));

// Independent reference: the n² × n² Kronecker form (I⊗A + A⊗I) vec X = −vec Q solved by LU.
TEST(Lyapunov, MatchesKroneckerForm) {
  std::mt19937_64 g(test::testSeed() + 7);
  const int n = 6;
  const Eigen::MatrixXd A = stableContinuous(n, g, 0.2), Ad = stableDiscrete(n, g, 0.95);
  const Eigen::MatrixXd B = gaussian(n, n, g), Q = B * B.transpose();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Kc(n * n, n * n), Kd(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Kc.block(i * n, j * n, n, n) = I(i, j) * A + A(i, j) * I;
      Kd.block(i * n, j * n, n, n) = Ad(i, j) * Ad - I(i, j) * I;
    }
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd xc = Kc.fullPivLu().solve(-q), xd = Kd.fullPivLu().solve(-q);
  // Both are backward stable; the solutions agree to cond·ε (cond ≲ 1e3 here).
  EXPECT_TRUE(test::matricesNear(solveContinuousLyapunov(A, Q),
                                 Eigen::Map<const Eigen::MatrixXd>(xc.data(), n, n), 1e-11, "continuous X"));
  EXPECT_TRUE(test::matricesNear(solveDiscreteLyapunov(Ad, Q),
                                 Eigen::Map<const Eigen::MatrixXd>(xd.data(), n, n), 1e-11, "discrete X"));
}

// The flipped (observability) form on a shared Schur form against the Kronecker form of
// Aᵀ X A − X = −Q, (Aᵀ ⊗ Aᵀ − I) vec X = −vec Q, solved by LU.
TEST(Lyapunov, SharedSchurTransposedMatchesKroneckerForm) {
  std::mt19937_64 g(test::testSeed() + 8);
  const int n = 6;
  const Eigen::MatrixXd Ad = stableDiscrete(n, g, 0.95);
  const Eigen::MatrixXd B = gaussian(n, n, g), Q = B * B.transpose();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n), At = Ad.transpose();
  Eigen::MatrixXd K(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) K.block(i * n, j * n, n, n) = At(i, j) * At - I(i, j) * I;
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  const Eigen::VectorXd x = K.fullPivLu().solve(-q);
  const LyapunovResult r = solveDiscreteLyapunov(realSchurForm(Ad), Ad, Q, true, LyapunovOptions{});
  EXPECT_TRUE(test::matricesNear(r.X, Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n), 1e-11, "X"));
}

TEST(Lyapunov, ScalarAndRealBlocks) {
  // a x + x a + q = 0 → x = −q / (2a); Stein a² x − x + q = 0 → x = q / (1 − a²).
  Eigen::MatrixXd a(1, 1), q(1, 1);
  a << -2.0;
  q << 3.0;
  EXPECT_DOUBLE_EQ(solveContinuousLyapunov(a, q)(0, 0), 0.75);
  a << 0.5;
  EXPECT_DOUBLE_EQ(solveDiscreteLyapunov(a, q)(0, 0), 4.0);
  // Diagonal A: x_ij = −q_ij / (a_i + a_j).
  Eigen::MatrixXd D = Eigen::Vector3d(-1, -2, -4).asDiagonal(), Q(3, 3);
  Q << 1, 2, 3, 2, 5, 6, 3, 6, 9;
  const Eigen::MatrixXd X = solveContinuousLyapunov(D, Q);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(X(i, j), -Q(i, j) / (D(i, i) + D(j, j)), 1e-15);
  EXPECT_EQ(solveContinuousLyapunov(Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 0)).size(), 0);
}

TEST(Lyapunov, RejectsBadInput) {
  const Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THROW(solveContinuousLyapunov(Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(3, 3)), InputError);
  EXPECT_THROW(solveContinuousLyapunov(A, Eigen::MatrixXd::Zero(2, 2)), InputError);
  EXPECT_THROW(solveDiscreteLyapunov(0.5 * A, Eigen::MatrixXd::Zero(3, 4)), InputError);
  Eigen::MatrixXd Qnan = Eigen::MatrixXd::Identity(3, 3);
  Qnan(1, 2) = std::nan("");
  EXPECT_THROW(solveContinuousLyapunov(A, Qnan), InputError);
  LyapunovOptions bad;
  bad.residual_warning = -1;
  EXPECT_THROW(solveContinuousLyapunov(A, A, bad), OptionError);
}

TEST(Lyapunov, UnstableAndSingular) {
  Eigen::MatrixXd A(2, 2), Q = Eigen::MatrixXd::Identity(2, 2);
  A << -1, 5, 0, 0.1;  // λ = −1, 0.1
  EXPECT_THROW(solveContinuousLyapunov(A, Q), NumericalError);
  Eigen::MatrixXd R(2, 2);
  R << 0, 1, -1, 0;  // λ = ±i: on the imaginary axis, and λ1 + λ2 = 0
  EXPECT_THROW(solveContinuousLyapunov(R, Q), NumericalError);
  LyapunovOptions free;
  free.require_stable = false;
  EXPECT_THROW(solveContinuousLyapunov(R, Q, free), NumericalError);  // singular even when allowed
  // Unstable but uniquely solvable: solved when stability is not required.
  const LyapunovResult r = solveContinuousLyapunov(A, Q, free);
  EXPECT_LE(r.relative_residual, 1e-14);
  EXPECT_DOUBLE_EQ(r.spectral_abscissa_or_radius, 0.1);
  // Discrete: |λ| = 1.2 ≥ 1 rejected; λ = 2, 0.5 (λ1 λ2 = 1) singular.
  Eigen::MatrixXd Ad(2, 2);
  Ad << 1.2, 0, 0, 0.3;
  EXPECT_THROW(solveDiscreteLyapunov(Ad, Q), NumericalError);
  EXPECT_LE(solveDiscreteLyapunov(Ad, Q, free).relative_residual, 1e-14);
  Ad << 2, 1, 0, 0.5;
  EXPECT_THROW(solveDiscreteLyapunov(Ad, Q, free), NumericalError);
}

TEST(PsdFactor, ReconstructsLowRankAndDropsNegative) {
  std::mt19937_64 g(test::testSeed() + 11);
  const Eigen::MatrixXd L0 = gaussian(10, 3, g);
  const Eigen::MatrixXd X = L0 * L0.transpose();
  const Eigen::MatrixXd L = psdFactor(X);
  EXPECT_EQ(L.cols(), 3);
  EXPECT_TRUE(test::matricesNear(L * L.transpose(), X, 1e-14, "L L^T"));
  // A round-off-sized negative part is dropped silently; a large one warns.
  Eigen::MatrixXd Xn = X;
  Xn -= 1e-13 * X.norm() * Eigen::MatrixXd::Identity(10, 10);
  const PsdFactorResult r = psdFactorDetailed(Xn);
  EXPECT_EQ(r.L.cols(), 3);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_LT(r.most_negative, 0.0);
  const PsdFactorResult r2 = psdFactorDetailed(X - 1e-3 * X.norm() * Eigen::MatrixXd::Identity(10, 10));
  ASSERT_EQ(r2.warnings.size(), 1u);
  EXPECT_EQ(r2.warnings[0].code, "indefinite");
  EXPECT_EQ(psdFactor(Eigen::MatrixXd::Zero(4, 4)).cols(), 0);
  EXPECT_THROW(psdFactor(Eigen::MatrixXd::Zero(4, 3)), InputError);
  EXPECT_THROW(psdFactor(X, -1.0), OptionError);
}

}  // namespace
}  // namespace snaprom
