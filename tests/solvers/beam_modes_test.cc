// docs/plant.md §5 V4: Ritz bending–torsion beam (solvers/modal_structure.h) against exact cantilever
// values and the [P] Goland and REF frequencies.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "solvers/modal_structure.h"

namespace snaprom {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(BeamModes, CantileverRootsSolveFrequencyEquation) {
  // docs/plant.md §2.2 quotes β_n s = 1.87510, 4.69409, 7.85476, 10.99554 (5 decimals).
  const double quoted[] = {1.87510, 4.69409, 7.85476, 10.99554};
  for (int n = 0; n < 4; ++n) {
    const double x = cantileverRoot(n);
    EXPECT_NEAR(x, quoted[n], 5e-6) << "n = " << n;
    EXPECT_NEAR(std::cos(x) * std::cosh(x), -1.0, 1e-9 * std::cosh(x)) << "n = " << n;
  }
  // Clamped root and free tip: φ(0) = 0, φ(s) = ±2 for the normalised cantilever shape.
  const double s = 2.0;
  for (int n = 0; n < 8; ++n) {
    const double beta = cantileverRoot(n) / s;
    EXPECT_NEAR(cantileverShape(n, beta, s, 0.0), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(cantileverShape(n, beta, s, s)), 2.0, 1e-9) << "n = " << n;
  }
}

TEST(BeamModes, UncoupledGolandMatchesAnalyticTo1e6) {
  // d = 0 decouples bending and torsion; cantilever functions and torsion sines are then exact
  // eigenfunctions, so ω_b1 = (β_1 s)² √(EI/(m s⁴)) and ω_t1 = (π/2s)√(GJ/I_ea) hold to round-off.
  WingConfig c = WingConfig::goland();
  c.x_cg = c.x_ea;
  const ModalStructure st = buildModalStructure(c);
  const double s = c.semi_span;
  const double wb1 = std::pow(cantileverRoot(0), 2) * std::sqrt(c.EI / (c.mass * std::pow(s, 4)));
  const double wt1 = kPi / (2.0 * s) * std::sqrt(c.GJ / c.pitch_inertia);
  EXPECT_NEAR(wb1, 49.49, 0.005);  // docs/plant.md V4 quoted values (2 decimals)
  EXPECT_NEAR(wt1, 87.09, 0.005);
  EXPECT_NEAR(st.omega[0] / wb1, 1.0, 1e-6);
  EXPECT_NEAR(st.omega[1] / wt1, 1.0, 1e-6);
}

TEST(BeamModes, GolandCoupledRitz6Plus6) {
  // docs/plant.md V4 [P]: 48.15, 95.70, 243.73 rad/s (2 decimals → ±0.005 + 1e-6 relative).
  const ModalStructure st = buildModalStructure(WingConfig::goland());
  const double ref[] = {48.15, 95.70, 243.73};
  for (int m = 0; m < 3; ++m) EXPECT_NEAR(st.omega[m], ref[m], 0.005 + 1e-6 * ref[m]) << "mode " << m;
  // Ritz values are upper bounds that decrease as the basis grows.
  WingConfig big = WingConfig::goland();
  big.ritz_bending = 10;
  big.ritz_torsion = 10;
  const ModalStructure sb = buildModalStructure(big);
  for (int m = 0; m < 3; ++m) EXPECT_LE(sb.omega[m], st.omega[m] * (1.0 + 1e-12)) << "mode " << m;
}

TEST(BeamModes, RefInVacuoFrequenciesAndMassNormalisation) {
  const WingConfig c;  // REF, Ritz 4+4
  const ModalStructure st = buildModalStructure(c);
  ASSERT_EQ(st.modes(), 3);
  const double ref[] = {64.79, 124.46, 321.12};  // docs/plant.md §2.7 [P]
  for (int m = 0; m < 3; ++m) EXPECT_NEAR(st.omega[m], ref[m], 0.005 + 1e-6 * ref[m]) << "mode " << m;
  const Eigen::MatrixXd I = st.X.transpose() * st.Mr * st.X;
  EXPECT_LT((I - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-12);
  const Eigen::MatrixXd W = st.X.transpose() * st.Kr * st.X;
  EXPECT_LT((W - Eigen::MatrixXd(st.omega.cwiseAbs2().asDiagonal())).norm(), 1e-9 * W.norm());
  // Modal shapes vanish at the clamp.
  for (int m = 0; m < 3; ++m) {
    EXPECT_NEAR(st.bending(m, 0.0), 0.0, 1e-12);
    EXPECT_NEAR(st.twist(m, 0.0), 0.0, 1e-12);
  }
}

TEST(BeamModes, RejectsTooManyModes) {
  WingConfig c;
  c.modes = 9;
  EXPECT_THROW(buildModalStructure(c), OptionError);
}

}  // namespace
}  // namespace snaprom
