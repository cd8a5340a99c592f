// rom/distributed_fit.h internal::tallSvd on one process (the MPI cases run in
// tests/tools/fit_distributed_mpi_test.cc): on matrices with designed spectra (tall, wide, rank-
// deficient) the singular values equal the designed ones, U is orthonormal and A Aᵀ U = U Σ²
// (left singular vectors), the properties the distributed POD relies on.
#include "rom/distributed_fit.h"

#include <gtest/gtest.h>

#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::MatrixXd orthonormal(Eigen::Index m, Eigen::Index k, std::uint64_t seed) {
  return Eigen::HouseholderQR<Eigen::MatrixXd>(gaussianMatrix(m, k, seed)).householderQ() *
         Eigen::MatrixXd::Identity(m, k);
}

TEST(TallSvd, DesignedSpectraOnOneProcess) {
  const SerialCommunicator comm;
  const std::uint64_t seed = test::testSeed(1501);
  struct Case {
    Eigen::Index m, n, r;
  };
  for (const Case c : {Case{300, 40, 40}, Case{300, 40, 12}, Case{30, 80, 30}}) {
    Eigen::VectorXd s(c.r);
    for (Eigen::Index i = 0; i < c.r; ++i) s(i) = std::pow(10.0, -6.0 * static_cast<double>(i) / c.r);
    const Eigen::MatrixXd A =
        orthonormal(c.m, c.r, seed) * s.asDiagonal() * orthonormal(c.n, c.r, seed + 1).transpose();
    const Eigen::Index k = std::min<Eigen::Index>(8, c.r);
    const internal::TallSvd t = internal::tallSvd(comm, A, k);
    ASSERT_EQ(t.U.rows(), c.m);
    ASSERT_EQ(t.U.cols(), k);
    // Designed σ to relative round-off (backward stable QR + SVD: ≲ 1e2 ε σ_1).
    for (Eigen::Index i = 0; i < c.r; ++i) EXPECT_NEAR(t.S(i), s(i), 1e-13) << "m = " << c.m << " i = " << i;
    EXPECT_TRUE(test::matricesNearAbs(t.U.transpose() * t.U, Eigen::MatrixXd::Identity(k, k), 1e-13, "UᵀU"));
    const Eigen::MatrixXd AAU = A * (A.transpose() * t.U);
    EXPECT_TRUE(
        test::matricesNearAbs(AAU, t.U * t.S.head(k).cwiseAbs2().asDiagonal(), 1e-13, "A Aᵀ U = U Σ²"));
  }
}

}  // namespace
}  // namespace snaprom
