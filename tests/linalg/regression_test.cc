// Least-squares regression X = argmin ‖Y − X Z‖ (docs/design.md §3): exact systems, the normal equations as
// an independent reference, rank deficiency (minimum-norm solution) and the Tikhonov closed form.
#include "linalg/regression.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/error.h"
#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

using Method = RegressionOptions::Method;

TEST(LeastSquares, ExactSystemRecoversCoefficients) {
  const std::uint64_t seed = test::testSeed();
  const Eigen::MatrixXd X0 = gaussianMatrix(7, 12, seed), Z = gaussianMatrix(12, 300, seed + 1);
  const Eigen::MatrixXd Y = X0 * Z;
  for (Method m : {Method::kSvd, Method::kCompleteOrthogonal}) {
    RegressionOptions o;
    o.method = m;
    const RegressionResult r = leastSquares(Y, Z, o);
    EXPECT_EQ(r.rank, 12);
    EXPECT_EQ(r.full_rank, 12);
    // Gaussian 12 × 300 Z has condition ≈ (√300+√12)/(√300−√12) ≈ 1.5: errors of a few ε.
    EXPECT_TRUE(test::matricesNear(r.X, X0, 1e-13, "X"));
    EXPECT_LE(r.relative_residual, 1e-14);
    EXPECT_TRUE(r.warnings.empty()) << r.summary();
  }
}

TEST(LeastSquares, MatchesNormalEquations) {
  const std::uint64_t seed = test::testSeed() + 1;
  const Eigen::MatrixXd Z = gaussianMatrix(9, 200, seed), Y = gaussianMatrix(4, 200, seed + 1);
  // X Z Zᵀ = Y Zᵀ, solved by Cholesky of the (well-conditioned, κ ≈ 2) Gram matrix.
  const Eigen::MatrixXd Xn = (Z * Z.transpose()).llt().solve(Z * Y.transpose()).transpose();
  for (Method m : {Method::kSvd, Method::kCompleteOrthogonal}) {
    RegressionOptions o;
    o.method = m;
    const RegressionResult r = leastSquares(Y, Z, o);
    EXPECT_TRUE(test::matricesNear(r.X, Xn, 1e-12, "X vs normal equations"));
    // Optimality: the residual is orthogonal to the regressors.
    EXPECT_LE(((Y - r.X * Z) * Z.transpose()).norm(), 1e-11 * Y.norm() * Z.norm());
    EXPECT_GT(r.relative_residual, 0.5);  // random Y is mostly unexplained
  }
  RegressionOptions o;
  const RegressionResult r = leastSquares(Y, Z, o);
  EXPECT_TRUE(
      test::matricesNear(r.singular_values, Eigen::BDCSVD<Eigen::MatrixXd>(Z).singularValues(), 1e-13, "sv"));
}

TEST(LeastSquares, RankDeficientGivesMinimumNormAndWarns) {
  const std::uint64_t seed = test::testSeed() + 2;
  Eigen::MatrixXd Z = gaussianMatrix(6, 100, seed);
  Z.row(4) = 2.0 * Z.row(1) - Z.row(0);  // rank 5
  const Eigen::MatrixXd Y = gaussianMatrix(3, 100, seed + 1);
  // Minimum-norm reference X = Y Z⁺, with Z⁺ from Eigen's COD of Z itself (leastSquares factors Zᵀ).
  const Eigen::MatrixXd pinv = Z.completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::MatrixXd Xref = Y * pinv;
  for (Method m : {Method::kSvd, Method::kCompleteOrthogonal}) {
    RegressionOptions o;
    o.method = m;
    const RegressionResult r = leastSquares(Y, Z, o);
    EXPECT_EQ(r.rank, 5) << r.summary();
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_EQ(r.warnings[0].code, "rank_deficient");
    EXPECT_TRUE(test::matricesNear(r.X, Xref, 1e-10, "min-norm X"));
    EXPECT_LE(((Y - r.X * Z) * Z.transpose()).norm(), 1e-10 * Y.norm() * Z.norm());
  }
  // An explicit tolerance above a genuine singular value drops it.
  RegressionOptions o;
  const Eigen::VectorXd sv = leastSquares(Y, Z, o).singular_values;
  o.rank_tolerance = 1.01 * sv(3) / sv(0);
  EXPECT_EQ(leastSquares(Y, Z, o).rank, 3);
}

TEST(LeastSquares, TikhonovClosedForm) {
  const std::uint64_t seed = test::testSeed() + 3;
  const Eigen::MatrixXd Z = gaussianMatrix(8, 60, seed), Y = gaussianMatrix(5, 60, seed + 1);
  RegressionOptions o;
  o.tikhonov = 3.0;
  const RegressionResult r = leastSquares(Y, Z, o);
  const Eigen::MatrixXd G = Z * Z.transpose() + 3.0 * Eigen::MatrixXd::Identity(8, 8);
  const Eigen::MatrixXd Xref = G.llt().solve(Z * Y.transpose()).transpose();
  EXPECT_TRUE(test::matricesNear(r.X, Xref, 1e-12, "Tikhonov X"));
  o.method = Method::kCompleteOrthogonal;
  EXPECT_THROW(leastSquares(Y, Z, o), OptionError);
}

TEST(LeastSquares, MatlabPinvToleranceAndErrors) {
  EXPECT_EQ(matlabEps(1.0), std::ldexp(1.0, -52));
  EXPECT_EQ(matlabEps(1.5), std::ldexp(1.0, -52));
  EXPECT_EQ(matlabEps(2.0), std::ldexp(1.0, -51));
  EXPECT_EQ(matlabEps(0.75), std::ldexp(1.0, -53));
  const Eigen::MatrixXd Z = gaussianMatrix(3, 10, 1), Y = gaussianMatrix(2, 10, 2);
  const RegressionResult r = leastSquares(Y, Z);
  EXPECT_DOUBLE_EQ(r.tolerance, 10.0 * matlabEps(r.singular_values(0)));
  EXPECT_THROW(leastSquares(Y, gaussianMatrix(3, 9, 1)), InputError);
  Eigen::MatrixXd Yn = Y;
  Yn(1, 3) = std::nan("");
  EXPECT_THROW(leastSquares(Yn, Z), InputError);
  RegressionOptions o;
  o.tikhonov = -1;
  EXPECT_THROW(leastSquares(Y, Z, o), OptionError);
  o.tikhonov = 0;
  o.rank_tolerance = 2;
  EXPECT_THROW(leastSquares(Y, Z, o), OptionError);
}

}  // namespace
}  // namespace snaprom
