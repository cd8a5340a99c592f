// The fused skinny-product kernel Y = A W, Z = Aᵀ Y (linalg/skinny_products.h) against the
// rigorous forward error bound of a floating-point inner product (Higham, Accuracy and Stability
// of Numerical Algorithms, 2nd ed., §3.5, eq. (3.13)): |fl(A W) − A W| ≤ γ_n |A| |W| entrywise,
// γ_n = n u / (1 − n u), with the exact products accumulated in long double. Awkward sizes (tails of
// the 6-row tiles, of the 8-column vectors and of the 32-column panels, a strided block of a larger
// matrix) and bit-identity across OpenMP thread counts.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "linalg/gaussian_sketch.h"
#include "linalg/skinny_products.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// max over entries of |C − X Y| / (γ_k |X| |Y|), the exact X Y in long double (k = inner size).
double boundRatio(const Eigen::Ref<const MatrixXd>& X, const Eigen::Ref<const MatrixXd>& Y,
                  const Eigen::Ref<const MatrixXd>& C) {
  const double u = std::numeric_limits<double>::epsilon() / 2;
  const double k = double(X.cols());
  const double gamma = k * u / (1 - k * u);
  double worst = 0;
  for (Index i = 0; i < X.rows(); ++i)
    for (Index j = 0; j < Y.cols(); ++j) {
      long double exact = 0, absolute = 0;
      for (Index t = 0; t < X.cols(); ++t) {
        exact += static_cast<long double>(X(i, t)) * Y(t, j);
        absolute += std::abs(static_cast<long double>(X(i, t)) * Y(t, j));
      }
      const double err = double(std::abs(static_cast<long double>(C(i, j)) - exact));
      const double bound = gamma * double(absolute);
      worst = std::max(worst, bound > 0 ? err / bound : (err > 0 ? 1e300 : 0.0));
    }
  return worst;
}

TEST(SkinnyProducts, WithinTheInnerProductErrorBoundForAwkwardSizes) {
  if (!skinnyProductsAvailable()) GTEST_SKIP() << "no AVX-512F on this CPU: randomizedSvd uses BLAS";
  const std::uint64_t seed = test::testSeed();
  struct Size {
    Index m, n, l;
  };
  // m: below, at and past a row block (≥ 48 rows) with 6-row tails; n: 6-column tails and a
  // column block (128) tail; l: 1 vector, 8-column tails, exactly one panel, two panels.
  for (const Size& s : {Size{7, 5, 1}, Size{50, 13, 8}, Size{203, 131, 30}, Size{1001, 257, 33},
                        Size{397, 64, 64}, Size{1200, 30, 50}}) {
    const MatrixXd A = gaussianMatrix(s.m, s.n, seed), W = gaussianMatrix(s.n, s.l, seed + 1);
    MatrixXd Y, Z;
    skinnyProducts(A, W, Y, &Z);
    ASSERT_EQ(Y.rows(), s.m);
    ASSERT_EQ(Y.cols(), s.l);
    ASSERT_EQ(Z.rows(), s.n);
    ASSERT_EQ(Z.cols(), s.l);
    const std::string at = std::to_string(s.m) + " x " + std::to_string(s.n) + ", l = " + std::to_string(s.l);
    EXPECT_LE(boundRatio(A, W, Y), 1.0) << "Y = A W, " << at;
    EXPECT_LE(boundRatio(A.transpose(), Y, Z), 1.0) << "Z = A^T Y, " << at;
    MatrixXd Y2;
    skinnyProducts(A, W, Y2, nullptr);  // Y alone: the same bits
    EXPECT_TRUE((Y2.array() == Y.array()).all()) << at;
  }
}

TEST(SkinnyProducts, StridedBlockAndBitIdenticalAcrossThreadCounts) {
  if (!skinnyProductsAvailable()) GTEST_SKIP() << "no AVX-512F on this CPU: randomizedSvd uses BLAS";
  const MatrixXd big = gaussianMatrix(5000, 300, 11), W = gaussianMatrix(250, 30, 12);
  const Eigen::Ref<const MatrixXd> A = big.block(3, 20, 4990, 250);  // outer stride 5000
  const int saved = omp_get_max_threads();
  MatrixXd Y1, Z1, Y2, Z2;
  omp_set_num_threads(1);
  skinnyProducts(A, W, Y1, &Z1);
  omp_set_num_threads(2);
  skinnyProducts(A, W, Y2, &Z2);
  omp_set_num_threads(saved);
  EXPECT_TRUE((Y1.array() == Y2.array()).all());
  EXPECT_TRUE((Z1.array() == Z2.array()).all());
  EXPECT_LE(boundRatio(A, W, Y1), 1.0);
  EXPECT_LE(boundRatio(A.transpose(), Y1, Z1), 1.0);
}

TEST(SkinnyProducts, RejectsMismatchedSizes) {
  const MatrixXd A = MatrixXd::Ones(10, 4), W = MatrixXd::Ones(5, 2);
  MatrixXd Y;
  EXPECT_THROW(skinnyProducts(A, W, Y, nullptr), InputError);
}

}  // namespace
}  // namespace snaprom
