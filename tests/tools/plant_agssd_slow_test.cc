// Slow label: about 2 min on the shared 2-core machine (AGSSD's Stein-based H2 distances dominate).
// AGSSD (seed 001 Algorithm 2, criterion "interpolation") on the built-in plant's exact linear operators
// over a dense speed grid (issue 7): the 3-D wing on a coarse lattice (n_x = 117) at 31 speeds,
// 20, 21, …, 50 m/s. Its states are the same panels and modes at every speed, so the operators are
// interpolated entry-wise (as the dataset generator schedules the plant between grid speeds).
// Checks, with the H2 norm recomputed independently by Parseval on the unit circle (trapezoidal rule,
// error ~ ρ(A)^N) rather than by the Stein equation AGSSD uses:
//  * larger δ keeps fewer points (non-increasing, and strictly fewer over the range of δ);
//  * every dropped point is reproduced by interpolation between its kept neighbours within δ;
//  * the grid is maximal: extending any segment by one grid point violates δ (Algorithm 2 is greedy).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <vector>

#include "mor/agssd.h"
#include "mor/norms.h"
#include "solvers/wing.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// H2 of a stable discrete system by Parseval: ‖G‖²_H2 = Σ_k ‖h_k‖²_F (h_0 = D, h_k = C A^{k−1} B)
// = (1/N) Σ_k ‖G(e^{2πik/N})‖²_F up to the aliased tail. The wing's wake makes A far from normal and
// the Markov parameters decay much slower than ρ(A)^k at first: N = 829 was 1e-3 off, N = 4096 agrees
// with the Stein solution and with the summed Markov parameters (6000 terms) to 6 digits here.
constexpr int kParsevalN = 4096;

// G at the points e^{2πik/N}, k = 0 … N/2 (conjugate symmetry gives the other half).
std::vector<Eigen::MatrixXcd> circleResponse(const StateSpace& g) {
  const FrequencyResponse f(g);
  std::vector<Eigen::MatrixXcd> r;
  for (int k = 0; k <= kParsevalN / 2; ++k)
    r.push_back(f.atPoint(std::polar(1.0, 2.0 * M_PI * k / kParsevalN)));
  return r;
}

double h2Distance(const std::vector<Eigen::MatrixXcd>& a, const std::vector<Eigen::MatrixXcd>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    s += (k == 0 || k + 1 == a.size() ? 1.0 : 2.0) * (a[k] - b[k]).squaredNorm();
  return std::sqrt(s / kParsevalN);
}

StateSpace interpolate(const StateSpace& a, const StateSpace& b, double t) {
  return StateSpace{(1 - t) * a.A + t * b.A, (1 - t) * a.B + t * b.B, (1 - t) * a.C + t * b.C,
                    (1 - t) * a.D + t * b.D, a.dt};
}

TEST(PlantAgssd, LargerDeltaFewerPointsDroppedPointsWithinDelta) {
  WingConfig cfg;
  cfg.chord_panels = 2;
  cfg.span_panels = 4;
  cfg.wake_rows = 10;
  std::vector<double> speeds;
  for (int v = 20; v <= 50; ++v) speeds.push_back(v);
  const int p = static_cast<int>(speeds.size());
  auto t0 = std::chrono::steady_clock::now();
  std::vector<StateSpace> G(speeds.size());
#pragma omp parallel for schedule(dynamic)
  for (int k = 0; k < p; ++k) {
    const WingPlant plant(cfg, speeds[k]);
    G[k] = fromLinearModel(plant.explicitOperators(), plant.dt());
  }
  ASSERT_EQ(G[0].nx(), cfg.stateSize());
  double rho = 0, h2min = INFINITY;
  for (const auto& g : G) {
    rho = std::max(rho, spectralAbscissaOrRadius(g));
    h2min = std::min(h2min, h2Norm(g));
  }
  ASSERT_LT(rho, 1.0) << "plant unstable on the grid";
  std::vector<std::vector<Eigen::MatrixXcd>> R(speeds.size());
#pragma omp parallel for schedule(dynamic)
  for (int k = 0; k < p; ++k) R[k] = circleResponse(G[k]);
  const Grid grid = Grid::fromValues(speeds);
  std::cout << "operators n_x = " << G[0].nx() << " at " << p << " speeds in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s; max spectral radius " << rho << ", min ‖G‖_H2 " << h2min << "\n";
  std::vector<std::size_t> kept;
  std::cout << "  δ/min‖G‖   kept  max interp. error/δ  evaluations  time [s]\n";
  for (double f : {0.005, 0.01, 0.02, 0.05, 0.1}) {
    AgssdOptions o;
    o.delta = f * h2min;
    o.criterion = AgssdCriterion::interpolation;
    t0 = std::chrono::steady_clock::now();
    const AgssdResult r = agssd(G, grid, 0.0, o);
    const double ts = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "  " << f << "  " << r.kept.size() << "  " << r.max_interpolation_error / o.delta << "  "
              << r.distance_evaluations << "  " << ts << "\n    kept:";
    for (auto k : r.kept) std::cout << " " << speeds[k];
    std::cout << "\n";
    ASSERT_EQ(r.kept.front(), 0);
    ASSERT_EQ(r.kept.back(), p - 1);
    ASSERT_EQ(r.kept.size() + r.dropped.size(), speeds.size());
    // Dropped points: independent H2 of the interpolation error within δ (and equal to AGSSD's own).
    for (std::size_t q = 0; q + 1 < r.kept.size(); ++q) {
      const Eigen::Index a = r.kept[q], b = r.kept[q + 1];
      for (Eigen::Index j = a + 1; j < b; ++j) {
        const double t = (speeds[j] - speeds[a]) / (speeds[b] - speeds[a]);
        const double e = h2Distance(R[j], circleResponse(interpolate(G[a], G[b], t)));
        EXPECT_LE(e, o.delta * (1 + 1e-6)) << "dropped V = " << speeds[j];
        const auto it = std::find(r.dropped.begin(), r.dropped.end(), j);
        ASSERT_NE(it, r.dropped.end());
        EXPECT_NEAR(r.interpolation_error[it - r.dropped.begin()], e, 1e-6 * o.delta);
      }
      // Maximality: one grid point further violates δ at some interior point.
      if (q + 2 < r.kept.size() || b < p - 1) {
        const Eigen::Index b1 = b + 1;
        if (b1 > p - 1) continue;
        double worst = 0;
        for (Eigen::Index j = a + 1; j < b1; ++j) {
          const double t = (speeds[j] - speeds[a]) / (speeds[b1] - speeds[a]);
          worst = std::max(worst, h2Distance(R[j], circleResponse(interpolate(G[a], G[b1], t))));
        }
        EXPECT_GT(worst, o.delta * (1 - 1e-6))
            << "segment " << speeds[a] << "–" << speeds[b] << " extendable";
      }
    }
    if (!kept.empty()) {
      EXPECT_LE(r.kept.size(), kept.back()) << "δ = " << o.delta;
    }
    kept.push_back(r.kept.size());
  }
  EXPECT_LT(kept.back(), kept.front());
  EXPECT_LT(kept.back(), speeds.size());  // the largest δ drops points
}

}  // namespace
}  // namespace snaprom
