// One grid point = square-root balanced truncation (seed 002 Prop. 1): HSVs and reduced transfer
// function of the SLICOT AB09AD example (published results), NICONET benchmark HSVs (CD player,
// building: computed_reference_values.txt; heat-cont: the hsv vector shipped in heat-cont.mat), and the
// BT error bound σ_{r+1} ≤ ‖G − G_r‖∞ ≤ 2 Σ_{i>r} σ_i.
#include <gtest/gtest.h>

#include <fstream>

#include "mor/norms.h"
#include "mor/oblique_projection.h"
#include "mor_test_data.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

StateSpace reducedAt(const ObliqueProjectionResult& r, std::size_t k = 0) {
  return fromLocalModel(r.reduced.points[k], r.reduced.dt);
}

TEST(ObliqueProjectionRealdata, Ab09adHsvAndReducedTransferFunction) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  const StateSpace g = test::slicotSystem(dir / "data/AB09AD.dat", 7, 2, 3, false);
  ObliqueProjectionOptions o;
  o.order = 5;  // AB09AD: TOL = 0.1 → 5 HSVs above it
  const ObliqueProjectionResult r = balancedTruncation(g, o);
  const Eigen::VectorXd hsv_pub =
      (Eigen::VectorXd(7) << 2.5139, 2.0846, 1.9178, 0.7666, 0.5473, 0.0253, 0.0246).finished();
  ASSERT_EQ(r.points[0].hsv.size(), 7);
  // Published with 4 decimals: half a unit of the last digit.
  EXPECT_TRUE(test::matricesNearAbs(r.points[0].hsv, hsv_pub, 5e-5, "AB09AD HSV"));
  EXPECT_EQ(r.order, 5);
  // Published Ar, Br, Cr (4 decimals, D = 0). Transfer functions are basis invariant.
  Eigen::MatrixXd Ar(5, 5), Br(5, 2), Cr(3, 5);
  Ar << 1.3451, 5.0399, 0.0000, 0.0000, 4.5315, -4.0214, -3.6604, 0.0000, 0.0000, -0.9056, 0.0000, 0.0000,
      0.5124, 1.7910, 0.0000, 0.0000, 0.0000, -4.2167, -2.9900, 0.0000, 1.2402, 1.6416, 0.0000, 0.0000,
      -0.0586;
  Br << -0.3857, 0.3857, -3.1753, 3.1753, -0.7447, -0.7447, -3.6872, -3.6872, 1.8197, -1.8197;
  Cr << -0.6704, 0.1828, -0.6582, 0.2222, -0.0104, 0.1089, 0.4867, 0.0000, 0.0000, 0.8651, 0.6704, -0.1828,
      -0.6582, 0.2222, 0.0104;
  const StateSpace pub{Ar, Br, Cr, Eigen::MatrixXd::Zero(3, 2), 0.0};
  FrequencyResponse fp(pub), fm(reducedAt(r));
  for (double w : {0.0, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0}) {
    const Eigen::MatrixXcd Gp = fp.at(w), Gm = fm.at(w);
    // 4-digit rounding of the published matrices perturbs G_r by ~1e-4 relative; allow 2e-3.
    EXPECT_LE((Gp - Gm).norm(), 2e-3 * Gp.norm()) << "ω = " << w << "\npublished\n" << Gp << "\nours\n" << Gm;
  }
  // Error bound of balanced truncation.
  const double err = hinfNorm(difference(g, reducedAt(r))).value;
  EXPECT_LE(err, 2 * (0.0253 + 0.0246) * 1.001);
  EXPECT_GE(err, 0.0253 * 0.999);
}

TEST(ObliqueProjectionRealdata, NiconetHsvAndErrorBound) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-benchmarks");
  struct Case {
    const char* file;
    double h[4];
    Eigen::Index r;
  };
  // computed_reference_values.txt (SciPy cross-check, ~1e-4 relative tolerance stated there).
  for (const Case& c : {Case{"build.mat", {2.503500e-03, 2.428492e-03, 1.931513e-03, 1.928314e-03}, 10},
                        Case{"CDplayer.mat", {1.171502e+06, 1.148304e+06, 1.738605e+03, 1.601627e+03}, 12}}) {
    const StateSpace g = test::niconet(dir / c.file);
    ObliqueProjectionOptions o;
    o.order = c.r;
    const ObliqueProjectionResult r = balancedTruncation(g, o);
    const Eigen::VectorXd& s = r.points[0].hsv;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(s(i) / c.h[i], 1.0, 1e-4) << c.file << " HSV " << i + 1;
    const double err = hinfNorm(difference(g, reducedAt(r))).value;
    EXPECT_LE(err, r.points[0].bt_error_bound * (1 + 1e-6)) << c.file;
    EXPECT_GE(err, s(c.r) * (1 - 1e-6)) << c.file << ": ‖G − G_r‖∞ ≥ σ_{r+1}";
    EXPECT_LT(r.max_biorthogonality_error, 1e-8) << c.file;
    EXPECT_EQ(r.points[0].n_unstable_reduced, 0) << c.file << ": BT preserves stability";
  }
}

TEST(ObliqueProjectionRealdata, HeatContMatchesShippedHsv) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-benchmarks");
  const StateSpace g = test::niconet(dir / "heat-cont.mat");
  const Eigen::MatrixXd stored = test::readMatVariable(dir / "heat-cont.mat", "hsv");
  ASSERT_EQ(stored.size(), 200);
  ObliqueProjectionOptions o;
  o.order = 6;
  const ObliqueProjectionResult r = balancedTruncation(g, o);
  const Eigen::VectorXd& s = r.points[0].hsv;
  // Square-root HSVs carry an absolute error of order n·ε·σ₁ (Gramian backward error), so each value is
  // compared with 1e-6 relative plus 1e-13·σ₁ absolute (n·ε ≈ 2e-14 for n = 200).
  // Gramian factors drop eigenvalues below 1e-14 λ_max, so fewer than 200 values come back. Every value
  // must agree to 1e-6 relative plus an absolute 1e-12 σ₁: the round-off floor of HSVs from
  // double-precision Gramians (≈ ε·κ·σ₁; the two computations differ by ≈ 5e-13 σ₁ on HSVs 14–16, which
  // are themselves ≈ 1e-11 σ₁). Values we do not return must be below that floor.
  ASSERT_GE(s.size(), 10);
  for (Eigen::Index i = 0; i < 200; ++i) {
    const double mine = i < s.size() ? s(i) : 0.0;
    EXPECT_NEAR(mine, stored(i), 1e-6 * stored(i) + 1e-12 * stored(0)) << "HSV " << i + 1;
  }
  // The leading HSVs (well above the floor) agree far better than that: 1e-8 relative.
  for (Eigen::Index i = 0; i < 5; ++i) EXPECT_NEAR(s(i) / stored(i), 1.0, 1e-8) << "HSV " << i + 1;
  const double err = hinfNorm(difference(g, reducedAt(r))).value;
  EXPECT_LE(err, r.points[0].bt_error_bound * (1 + 1e-6));
}

}  // namespace
}  // namespace snaprom
