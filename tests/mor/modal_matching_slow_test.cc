// Performance of the modal-matching metric at the seed's size (n_x = 600, 16 grid points) on random
// stable modal systems with slowly varying modes hidden by a varying similarity transform. Checks the
// matching (every mode paired, 300 conjugate-pair subsets) and prints the timings (not asserted).
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <random>

#include "mor/modal_alignment.h"
#include "mor/modal_matching.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(ModalMatchingSlow, SixHundredStatesSixteenPoints) {
  std::mt19937_64 gen(test::testSeed() + 7);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(0, 1);
  const int n = 600, m = n / 2, p = 16, nu = 2, ny = 3;
  std::vector<double> w0(m), dw(m), z(m);
  for (int j = 0; j < m; ++j) {
    w0[j] = 1.0 + 299.0 * (j + 0.5 * ud(gen)) / m;
    dw[j] = 0.02 * w0[j] * (ud(gen) - 0.5);
    z[j] = 0.01 + 0.1 * ud(gen);
  }
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = nd(gen);
    return M;
  };
  const Eigen::MatrixXd B0 = randn(n, nu), C0 = randn(ny, n);
  const Eigen::MatrixXd T0 = Eigen::MatrixXd::Identity(n, n) + 0.2 * randn(n, n) / std::sqrt(double(n));
  const Eigen::MatrixXd T1 = 0.05 * randn(n, n) / std::sqrt(double(n));
  std::vector<StateSpace> pts;
  std::vector<double> rho;
  for (int k = 0; k < p; ++k) {
    const double r = double(k) / (p - 1);
    rho.push_back(r);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (int j = 0; j < m; ++j) {
      const double w = w0[j] + dw[j] * r;
      A.block(2 * j, 2 * j, 2, 2) << -z[j] * w, w, -w, -z[j] * w;
    }
    const Eigen::MatrixXd T = T0 + r * T1;
    const Eigen::MatrixXd Ti = T.inverse();
    pts.push_back(StateSpace{T * A * Ti, T * B0, C0 * Ti, Eigen::MatrixXd::Zero(ny, nu), 0.0});
  }
  const Grid grid = Grid::fromValues(rho);
  ModalMatchingOptions o;
  o.band_high = 50.0;
  const auto t0 = std::chrono::steady_clock::now();
  const ModalMatchingResult r = modalMatching(pts, grid, o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << r.summary() << "\n  wall " << total << " s:";
  for (const auto& [name, s] : r.timings) std::cout << " " << name << " " << s << " s;";
  std::cout << "\n";
  EXPECT_TRUE(r.consistent);
  EXPECT_EQ(r.subsets.size(), static_cast<std::size_t>(m));
  for (const auto& s : r.subsets) EXPECT_EQ(s.kind, SubsetKind::conjugate_pair);
  EXPECT_EQ(r.merges, 0);
  // The metric of one step alone (two n × n complex products + elementwise magnitudes).
  const auto t1 = std::chrono::steady_clock::now();
  const Eigen::MatrixXd M = rankOneMatchingMetric(r.decompositions[0], r.decompositions[1]);
  const double tm = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::cout << "  rank-one metric for one step (600 × 600 entries): " << tm * 1e3 << " ms\n";
  EXPECT_NEAR(M.rowwise().sum().minCoeff(), 1.0, 0.5);  // Σ_j M_ij ≥ |Σ_j (w_iᵀv_j)(w_jᵀv_i)| = 1
  // Modal alignment on the same grid.
  const auto t2 = std::chrono::steady_clock::now();
  const ModalAlignmentResult al = alignModes(pts, grid);
  const double ta = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  std::cout << "  modal alignment (300 modes, 15 Hungarian steps): " << ta << " s\n";
  for (std::size_t j = 0; j < al.order[0].size(); ++j)
    for (int k = 1; k < p; ++k)
      EXPECT_LT(std::abs(al.mode(k, j).lambda - al.mode(k - 1, j).lambda),
                0.05 * std::abs(al.mode(k - 1, j).lambda));
}

}  // namespace
}  // namespace snaprom
