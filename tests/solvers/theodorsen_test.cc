// Theodorsen k-method: C(k) values, typical-section flutter (docs/plant.md V3) and Goland strip theory
// on the Ritz 6+6 modes (V4 coupled frequencies, V5 flutter).
#include "solvers/theodorsen.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace snaprom {
namespace {

TEST(Theodorsen, FunctionValues) {
  // Tabulated C(k) (e.g. Bisplinghoff, Ashley & Halfman Table 5-1): k = 0.1: 0.8319 − 0.1723i;
  // k = 0.5: 0.5979 − 0.1507i; k = 1.0: 0.5394 − 0.1003i. Limits C(0) = 1, C(∞) = ½.
  const std::complex<double> c1 = theodorsenFunction(0.1), c5 = theodorsenFunction(0.5),
                             c10 = theodorsenFunction(1.0);
  EXPECT_NEAR(c1.real(), 0.8319, 2e-4);
  EXPECT_NEAR(c1.imag(), -0.1723, 2e-4);
  EXPECT_NEAR(c5.real(), 0.5979, 2e-4);
  EXPECT_NEAR(c5.imag(), -0.1507, 2e-4);
  EXPECT_NEAR(c10.real(), 0.5394, 2e-4);
  EXPECT_NEAR(c10.imag(), -0.1003, 2e-4);
  EXPECT_NEAR(theodorsenFunction(1e-4).real(), 1.0, 2e-3);
  EXPECT_NEAR(theodorsenFunction(200.0).real(), 0.5, 1e-3);
  EXPECT_THROW(theodorsenFunction(0.0), OptionError);
}

TEST(Theodorsen, TypicalSectionFlutterHodgesPierce) {
  TypicalSectionConfig cfg;  // Hodges & Pierce set a = −1/5, x_θ = 0.1, μ = 20, r² = 6/25, σ = 2/5
  const auto r = theodorsenTypicalSectionFlutter(cfg);
  ASSERT_TRUE(r.found) << r.summary();
  std::cout << r.summary() << "\n";
  // docs/plant.md V3 [P]: U_F/(bω_θ) = 2.184, ω_F/ω_θ = 0.649, k_F = 0.297 (3 digits).
  EXPECT_NEAR(r.speed, 2.184, 6e-4);
  EXPECT_NEAR(r.frequency, 0.649, 6e-4);
  EXPECT_NEAR(r.k, 0.297, 6e-4);
}

TEST(Theodorsen, GolandRitzFrequencies) {
  const StripTheoryModel m = cantileverRitzModel(CantileverRitzBeam{});
  const Eigen::VectorXd w = naturalFrequencies(m);
  std::cout << "Goland Ritz 6+6: " << w.head(3).transpose() << " rad/s\n";
  // docs/plant.md V4 [P] (Ritz values, 2 decimals).
  EXPECT_NEAR(w(0), 48.15, 6e-3);
  EXPECT_NEAR(w(1), 95.70, 6e-3);
  EXPECT_NEAR(w(2), 243.73, 6e-3);
  // Uncoupled (d = 0): exact 1.87510²√(EI/(m s⁴)) and (π/2s)√(GJ/I_ea) = 49.49, 87.09 rad/s to 1e-6.
  CantileverRitzBeam b;
  b.x_cg = b.x_ea;
  const Eigen::VectorXd w0 = naturalFrequencies(cantileverRitzModel(b));
  const double wb =
      1.875104068711961 * 1.875104068711961 * std::sqrt(b.EI / (b.mass * std::pow(b.semi_span, 4)));
  const double wt = M_PI / (2 * b.semi_span) * std::sqrt(b.GJ / b.pitch_inertia);
  EXPECT_NEAR(w0(0) / wb, 1.0, 1e-6);
  EXPECT_NEAR(w0(1) / wt, 1.0, 1e-6);
}

TEST(Theodorsen, GolandStripTheoryFlutter) {
  const StripTheoryModel m = cantileverRitzModel(CantileverRitzBeam{});
  const auto r = stripTheoryFlutter(m, 1.225);
  ASSERT_TRUE(r.found) << r.summary();
  std::cout << "Goland strip theory: " << r.summary() << "\n";
  // docs/plant.md V5: 137.0 m/s and 70.0 rad/s [P]; Goland & Luke 137.2 m/s, 70.7 rad/s [L].
  EXPECT_NEAR(r.speed, 137.0, 0.01 * 137.0);
  EXPECT_NEAR(r.frequency, 70.0, 0.02 * 70.0);
  EXPECT_NEAR(r.speed, 137.2, 0.01 * 137.2);
  EXPECT_NEAR(r.frequency, 70.7, 0.02 * 70.7);
}

}  // namespace
}  // namespace snaprom
