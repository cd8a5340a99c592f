// CMCA (seed 001 eqs. 16–22) against an analytic reference. Four real modes ẋ_j = −a_j(ρ) x_j + b_j u_j,
// y_j = c_j x_j, each with its own input and output channel, so the modes' contributions to
// Y = tr(C P Cᵀ) do not mix and the modal cost is the H2 norm² of the one-mode system,
//   v_j = c_j² b_j² / (2 a_j(ρ))   (Lyapunov: −2a P + b² = 0, Y = c² P),
// and the composite cost M_j = Σ_i v_j(ρ_i) gives a ranking known in closed form. The states are mixed
// by a ρ-dependent similarity so the library has to find the modes itself; the alignment may reorder
// them, so each aligned mode is identified by its eigenvalue.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mor/cmca.h"
#include "mor/modal_alignment.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(CmcaReference, ModalCostsAndRankingOfDecoupledModes) {
  const std::vector<double> rho = {0.0, 0.5, 1.0};
  // a_j(ρ) = a0 + a1 ρ, distinct at every point; b, c chosen so the ranking by M_j is 2, 0, 3, 1.
  const double a0[4] = {1.0, 3.0, 0.5, 6.0}, a1[4] = {0.5, 1.0, 0.2, 2.0};
  const double b[4] = {2.0, 0.7, 3.0, 1.5}, c[4] = {1.0, 0.5, 1.2, 1.1};
  std::mt19937_64 gen(test::testSeed() + 77);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd T0(4, 4), T1(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      T0(i, j) = (i == j ? 3.0 : 0.0) + 0.3 * nd(gen);
      T1(i, j) = 0.2 * nd(gen);
    }
  std::vector<StateSpace> pts;
  for (double r : rho) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4), B = Eigen::MatrixXd::Zero(4, 4),
                    C = Eigen::MatrixXd::Zero(4, 4);
    for (int j = 0; j < 4; ++j) {
      A(j, j) = -(a0[j] + a1[j] * r);
      B(j, j) = b[j];
      C(j, j) = c[j];
    }
    const Eigen::MatrixXd T = T0 + r * T1, Ti = T.inverse();
    pts.push_back(StateSpace{T * A * Ti, T * B, C * Ti, Eigen::MatrixXd::Zero(4, 4), 0.0});
  }
  const ModalAlignmentResult al = alignModes(pts, Grid::fromValues(rho));
  const CmcaResult res = cmca(al, pts);
  ASSERT_EQ(res.composite.size(), 4);
  std::vector<double> M(4, 0.0);
  std::vector<int> original(4, -1);  // aligned mode → original mode, by eigenvalue at every point
  for (std::size_t jj = 0; jj < 4; ++jj) {
    for (std::size_t i = 0; i < rho.size(); ++i) {
      const double lam = al.mode(i, jj).lambda.real();
      int found = -1;
      for (int j = 0; j < 4; ++j)
        if (std::abs(lam + a0[j] + a1[j] * rho[i]) < 1e-9) found = j;
      ASSERT_GE(found, 0) << "aligned mode " << jj << " at point " << i << ": λ = " << lam;
      if (i == 0) original[jj] = found;
      EXPECT_EQ(found, original[jj]) << "alignment mixed two modes";
      const double v = c[found] * c[found] * b[found] * b[found] / (2.0 * (a0[found] + a1[found] * rho[i]));
      // 1e-9 relative: a 4 × 4 Lyapunov solution in modal coordinates, round-off only.
      EXPECT_NEAR(res.cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(jj)) / v, 1.0, 1e-9)
          << "v_" << found << " at ρ = " << rho[i];
    }
  }
  for (int j = 0; j < 4; ++j)
    for (double r : rho)
      M[static_cast<std::size_t>(j)] += c[j] * c[j] * b[j] * b[j] / (2.0 * (a0[j] + a1[j] * r));
  std::vector<int> expected = {0, 1, 2, 3};
  std::sort(expected.begin(), expected.end(), [&](int x, int y) { return M[x] > M[y]; });
  ASSERT_EQ(res.ranking.size(), 4u);
  for (std::size_t q = 0; q < 4; ++q)
    EXPECT_EQ(original[static_cast<std::size_t>(res.ranking[q])], expected[q]) << "rank " << q;
  // select(2) keeps the two largest composite costs.
  const auto two = res.select(2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(original[static_cast<std::size_t>(two[0])], expected[0]);
  EXPECT_EQ(original[static_cast<std::size_t>(two[1])], expected[1]);
}

}  // namespace
}  // namespace snaprom
