// mAEWing2 flexible flying wing (4 speeds, 21 states, continuous time, a zero rigid-body pole):
// modal matching pairs every mode across the speeds, oblique projection to n_z = 10 with a stability
// report, and the reduced LPV models interpolate continuously (entry continuity, ν-gap at grid points
// and midpoints).
#include <gtest/gtest.h>

#include <iostream>

#include "mor/modal_alignment.h"
#include "mor/modal_matching.h"
#include "mor/norms.h"
#include "mor/oblique_projection.h"
#include "mor/reduction_check.h"
#include "mor_test_data.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

struct Wing {
  std::vector<StateSpace> points;
  Grid grid;
};

Wing loadWing(const std::filesystem::path& dir) {
  Wing w;
  for (int v : {18, 23, 28, 33}) w.points.push_back(test::maewing2(dir, v));
  w.grid = Grid::fromValues({18.0, 23.0, 28.0, 33.0}, "V");
  return w;
}

TEST(Maewing2Realdata, ModalMatchingPairsEveryMode) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = loadWing(dir);
  ASSERT_EQ(w.points[0].nx(), 21);
  ModalMatchingOptions o;
  o.band_high = 100.0;   // keep rigid-body, short-period and the first flexible modes (< 100 rad/s)
  o.residualize = true;  // eq. (32): the truncated 110–170 rad/s modes keep their static contribution
  const ModalMatchingResult r = modalMatching(w.points, w.grid, o);
  std::cout << r.summary() << "\n";
  for (const auto& s : r.subsets)
    std::cout << "  subset rank " << s.rank << " " << toString(s.kind) << " " << s.reason << " |λ| ≈ "
              << s.mean_frequency << (s.kept ? " kept" : "") << "\n";
  EXPECT_TRUE(r.consistent);
  Eigen::Index total = 0;
  for (const auto& s : r.subsets) {
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(static_cast<Eigen::Index>(s.members[k].size()), s.rank);
    total += s.rank;
  }
  EXPECT_EQ(total, 21);
  EXPECT_LT(r.max_biorthogonality_error, 1e-8);
  // Kept subsets: the exact spectral truncation at each grid point (basis invariant): compare with
  // Σ_kept c b/(s − λ) + D at a few frequencies away from the zero pole.
  const ReductionCheck chk = checkReduction(w.points, w.grid, r.reduced, logspace(0.1, 60, 60));
  std::cout << chk.summary() << "\n  ν-gap grid:";
  for (Eigen::Index k = 0; k < 4; ++k) std::cout << " " << chk.max_nu_gap_grid(k);
  std::cout << "\n  ν-gap mid:";
  for (Eigen::Index k = 0; k < 3; ++k) std::cout << " " << chk.max_nu_gap_mid(k);
  std::cout << "\n  entry jumps:";
  for (Eigen::Index k = 0; k < 3; ++k) std::cout << " " << chk.entry_jump(k);
  std::cout << "\n";
  // Continuity: the interpolated reduced models are as close to the interpolated full model as the
  // grid models are to theirs (a state inconsistency would make the midpoints far worse, seed 000 Fig. 12).
  EXPECT_LE(chk.max_nu_gap_mid.maxCoeff(), 2.0 * chk.max_nu_gap_grid.maxCoeff() + 0.05);
}

TEST(Maewing2Realdata, ObliqueProjectionToTenStatesWithStabilityReport) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = loadWing(dir);
  ObliqueProjectionOptions o;
  o.order = 10;
  const ObliqueProjectionResult r = obliqueProjection(w.points, w.grid, o);
  std::cout << r.summary() << "\n";
  EXPECT_EQ(r.order, 10);
  EXPECT_EQ(r.n_unstable, 1);  // the zero rigid-body pole is kept exactly
  EXPECT_LT(r.max_biorthogonality_error, 1e-8);
  for (std::size_t k = 0; k < 4; ++k) {
    // The kept marginal mode stays at the origin (it lies in span V and is kept exactly).
    bool zero_pole = false;
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(r.reduced.points[k].F).eigenvalues();
    for (Eigen::Index i = 0; i < ev.size(); ++i) zero_pole |= std::abs(ev(i)) < 1e-6;
    EXPECT_TRUE(zero_pole) << "point " << k;
    EXPECT_GE(r.points[k].n_unstable_full, 1);
  }
  const ReductionCheck chk = checkReduction(w.points, w.grid, r.reduced, logspace(0.1, 60, 60));
  std::cout << chk.summary() << "\n";
  EXPECT_LE(chk.max_nu_gap_mid.maxCoeff(), 2.0 * chk.max_nu_gap_grid.maxCoeff() + 0.05);
  // One point alone = balanced truncation of the stable part + the kept zero pole: the H∞ error of the
  // stable part respects the BT bound.
  ObliqueProjectionOptions o1 = o;
  const ObliqueProjectionResult r1 = balancedTruncation(w.points[0], o1);
  StableSplitOptions so;
  const StableSplitResult full = stableSplit(w.points[0], so);
  const StableSplitResult red = stableSplit(fromLocalModel(r1.reduced.points[0], 0.0), so);
  ASSERT_EQ(red.n_unstable, 1);
  const double err = hinfNorm(difference(full.stable, red.stable)).value;
  EXPECT_LE(err, r1.points[0].bt_error_bound * (1 + 1e-6)) << r1.summary();
}

TEST(Maewing2Realdata, ModalAlignmentAcrossSpeeds) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = loadWing(dir);
  const ModalAlignmentResult al = alignModes(w.points, w.grid);
  std::cout << al.summary() << "\n";
  // Aligned modes follow continuous eigenvalue trajectories: each aligned mode's eigenvalue moves less
  // between neighbours than the distance to any other mode of the next point.
  for (std::size_t j = 0; j < al.order[0].size(); ++j)
    for (std::size_t i = 0; i + 1 < 4; ++i) {
      const auto l0 = al.mode(i, j).lambda, l1 = al.mode(i + 1, j).lambda;
      for (std::size_t q = 0; q < al.order[0].size(); ++q)
        if (q != j && al.mode(i + 1, q).isPair() == al.mode(i, j).isPair()) {
          EXPECT_LE(std::abs(l1 - l0), std::abs(al.mode(i + 1, q).lambda - l0) + 1e-9)
              << "mode " << j << " step " << i;
        }
    }
}

}  // namespace
}  // namespace snaprom
