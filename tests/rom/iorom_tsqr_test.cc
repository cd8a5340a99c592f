// IOROM's POD basis from the two-level TSQR of the stacked X0ᵀ (rom/iorom.cc: groups of consecutive
// points, one QR each, then the SVD of the stacked R factors) against the SVD of the stacked X0
// itself by Eigen's own two-sided JacobiSVD, on data with a designed spectrum: nine points of uneven
// length (4 TSQR groups, group boundaries inside the point list), n_x = 30.
//
// Reference nobody here wrote: X0_stack = U₀ diag(σ) V₀ᵀ with σ_i = 0.7^i, so the POD modes are U₀'s
// columns and the basis singular values σ. A backward-stable SVD (both routes) is within
// ‖ΔA‖₂ ≤ 100 ε σ₁ of A (Householder QR and bidiagonalization, n ≤ 30 columns), hence by Weyl
// |σ̂_i − σ_i| ≤ 100 ε σ₁ and by Wedin sin∠(Q̂_k, U₀_k) ≤ 100 ε σ₁ / (σ_k − σ_{k+1}).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "linalg/gaussian_sketch.h"
#include "rom/iorom.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Eigen::MatrixXd orthonormal(Eigen::Index m, Eigen::Index k, std::uint64_t seed) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(gaussianMatrix(m, k, seed));
  return qr.householderQ() * Eigen::MatrixXd::Identity(m, k);
}

TEST(IoromTsqr, StackedBasisEqualsTheSvdOfTheStackedSnapshots) {
  const Eigen::Index nx = 30, nu = 1, ny = 1;
  const std::vector<Eigen::Index> pairs = {40, 120, 55, 90, 70, 130, 45, 100, 60};  // N = 710 ≥ 16 n_x
  Eigen::Index N = 0;
  for (auto p : pairs) N += p;
  Eigen::VectorXd s(nx);
  for (Eigen::Index i = 0; i < nx; ++i) s(i) = std::pow(0.7, static_cast<double>(i));
  const std::uint64_t seed = test::testSeed(47);
  const Eigen::MatrixXd U0 = orthonormal(nx, nx, seed), V0 = orthonormal(N, nx, seed + 1);
  const Eigen::MatrixXd X = U0 * s.asDiagonal() * V0.transpose();
  RomData data;
  std::vector<double> rho;
  Eigen::Index c = 0;
  for (std::size_t j = 0; j < pairs.size(); ++j) {
    SnapshotSet set;
    const Eigen::Index np = pairs[j];
    set.X0 = X.middleCols(c, np);
    set.X1 = gaussianMatrix(nx, np, seed + 10 + j);
    set.U0 = gaussianMatrix(nu, np, seed + 30 + j);
    set.U1 = gaussianMatrix(nu, np, seed + 50 + j);
    set.Y0 = gaussianMatrix(ny, np, seed + 70 + j);
    set.trim.x = Eigen::VectorXd::Zero(nx);
    set.trim.u = Eigen::VectorXd::Zero(nu);
    set.trim.y = Eigen::VectorXd::Zero(ny);
    data.points.push_back(set);
    rho.push_back(20.0 + static_cast<double>(j));
    c += np;
  }
  data.grid = Grid::fromValues(rho, "V");
  const Eigen::JacobiSVD<Eigen::MatrixXd, Eigen::HouseholderQRPreconditioner> jac(X.transpose(),
                                                                                  Eigen::ComputeThinV);
  const double tol = 100 * kEps * s(0);
  for (int nz : {3, 10, 25}) {
    SCOPED_TRACE(nz);
    IoromOptions o;
    o.order = nz;
    const RomFit fit = fitIorom(data, o);
    const Eigen::VectorXd& sv = fit.result.basis_singular_values;
    ASSERT_EQ(sv.size(), nx);
    EXPECT_LT((sv - s).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((sv - jac.singularValues()).cwiseAbs().maxCoeff(), 2 * tol);
    const Eigen::MatrixXd& Q = fit.model.V;
    ASSERT_EQ(Q.cols(), nz);
    EXPECT_LT((Q.transpose() * Q - Eigen::MatrixXd::Identity(nz, nz)).cwiseAbs().maxCoeff(), 50 * kEps);
    // sin∠ of span Q and span U₀_k; gap σ_k − σ_{k+1} = 0.3 σ_k.
    const double gap = 0.3 * s(nz - 1);
    const Eigen::MatrixXd P = Q - U0.leftCols(nz) * (U0.leftCols(nz).transpose() * Q);
    EXPECT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()(0), tol / gap);
    const Eigen::MatrixXd Pj = Q - jac.matrixV().leftCols(nz) * (jac.matrixV().leftCols(nz).transpose() * Q);
    EXPECT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(Pj).singularValues()(0), 2 * tol / gap);
  }
}

}  // namespace
}  // namespace snaprom
