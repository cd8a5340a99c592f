// A2D (docs/plant.md §3): Wagner indicial lift (V2), typical-section flutter (V3), steady flap and
// morphing derivatives (V11), and the descriptor/explicit consistency of the plant.
#include "solvers/typical_section.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Exact Wagner function φ(s) = 1 − ∫₀^∞ e^{−xs} dx / (x² [(K₁ − K₀)² + π²(I₁ + I₀)²]) (Garrick's
// Laplace form; reproduces docs/plant.md V2's "exact φ" row to 1e-4). Composite Gauss–Legendre on x =
// t/(1−t).
double wagnerExact(double s) {
  static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  const int cells = 400;
  double sum = 0.0;
  for (int c = 0; c < cells; ++c) {
    for (int q = 0; q < 5; ++q) {
      const double t = (c + 0.5 + 0.5 * gx[q]) / cells;
      const double x = t / (1.0 - t), jac = 1.0 / ((1.0 - t) * (1.0 - t));
      if (x * s > 700.0 || x > 300.0) continue;
      const double k = std::cyl_bessel_k(1.0, x) - std::cyl_bessel_k(0.0, x);
      const double i = std::cyl_bessel_i(1.0, x) + std::cyl_bessel_i(0.0, x);
      sum += gw[q] * 0.5 / cells * jac * std::exp(-x * s) / (x * x * (k * k + M_PI * M_PI * i * i));
    }
  }
  return 1.0 - sum;
}

TEST(TypicalSection, WagnerReferenceFunction) {
  // docs/plant.md V2 table, exact φ row (4 digits).
  const double s[] = {1, 2, 4, 6, 10, 20, 30};
  const double phi[] = {0.6006, 0.6693, 0.7580, 0.8126, 0.8750, 0.9366, 0.9592};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(wagnerExact(s[i]), phi[i], 6e-5) << "s = " << s[i];
}

// C_L(s)/C_L∞ of the rigid A2D after a step in α at k = 1 (u_0 = 0), C_L∞ = 2π (the lumped-vortex
// steady value with the semi-infinite last ring).
struct WagnerRun {
  std::vector<double> s, ratio;
};
WagnerRun wagner(TypicalSectionConfig cfg, double V, int steps) {
  cfg.rigid = true;
  TypicalSection p(cfg, V);
  const double alpha = 1e-2;
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(2, steps + 1);
  U.row(0).tail(steps).setConstant(alpha);
  const Trajectory t = p.simulate(U);
  WagnerRun r;
  for (int k = 1; k <= steps; ++k) {
    r.s.push_back(V * k * p.dt() / cfg.semi_chord);  // x_1 is the first state after the step
    r.ratio.push_back(t.y(2, k) / (2.0 * M_PI * alpha));
  }
  return r;
}

TEST(TypicalSection, WagnerCflOneM16) {
  TypicalSectionConfig cfg;
  cfg.panels = 16;
  cfg.wake_panels = 30 * 16;  // 30 chords at CFL = 1
  const auto w = wagner(cfg, 1.0, 300);
  double worst = 0.0;
  for (std::size_t i = 0; i < w.s.size(); ++i) {
    if (w.s[i] < 2.0 - 1e-9 || w.s[i] > 30.0 + 1e-9) continue;
    worst = std::max(worst, std::abs(w.ratio[i] - wagnerExact(w.s[i])));
  }
  RecordProperty("max_err_s2_30", std::to_string(worst));
  std::cout << "Wagner M=16 CFL=1: max |err| on s in [2,30] = " << worst << "\n";
  for (double s : {1.0, 2.0, 4.0, 10.0, 30.0}) {
    const auto k = static_cast<std::size_t>(std::lround(s / 0.125)) - 1;
    std::cout << "  s=" << w.s[k] << " UVLM " << w.ratio[k] << " exact " << wagnerExact(w.s[k]) << "\n";
  }
  EXPECT_LE(worst, 0.005);  // docs/plant.md V2 pass criterion
}

TEST(TypicalSection, WagnerMatchesPlantRegressionTable) {
  // docs/plant.md V2 "UVLM (M=16)" row [P] (independent implementation of the same equations), 4 digits.
  TypicalSectionConfig cfg;
  cfg.panels = 16;
  cfg.wake_panels = 30 * 16;
  const auto w = wagner(cfg, 1.0, 241);
  const double s[] = {1, 2, 4, 6, 10, 20, 30};
  const double ref[] = {0.6081, 0.6719, 0.7585, 0.8127, 0.8750, 0.9366, 0.9591};
  for (int i = 0; i < 7; ++i) {
    const auto k = static_cast<std::size_t>(std::lround(s[i] / 0.125)) - 1;
    ASSERT_NEAR(w.s[k], s[i], 1e-12);
    EXPECT_NEAR(w.ratio[k], ref[i], 6e-5) << "s = " << s[i];
  }
}

// Fixed dt = 0.006 s, c = 0.3 m: V dt / Δx = 3.2 … 16 (docs/plant.md V2).
double fixedDtError(int M, double V, bool katz_plotkin) {
  TypicalSectionConfig cfg;
  cfg.semi_chord = 0.15;
  cfg.panels = M;
  cfg.cfl_one = false;
  cfg.dt = 0.006;
  cfg.katz_plotkin_shedding = katz_plotkin;
  cfg.wake_panels = static_cast<int>(std::ceil(30 * 0.3 / (V * 0.006)));  // 30 chords
  const int steps = static_cast<int>(std::ceil(30.0 * 0.15 / (V * 0.006)));
  const auto w = wagner(cfg, V, steps);
  double worst = 0.0;
  for (std::size_t i = 0; i < w.s.size(); ++i)
    if (w.s[i] >= 4.0 && w.s[i] <= 30.0) worst = std::max(worst, std::abs(w.ratio[i] - wagnerExact(w.s[i])));
  return worst;
}

TEST(TypicalSection, WagnerFixedDtWithEpsilon) {
  for (double V : {20.0, 35.0, 50.0}) {
    const double e = fixedDtError(8, V, true);
    std::cout << "Wagner fixed dt, M=8, V=" << V << " (ratio " << V * 0.006 / 0.0375 << "): max err s>=4 "
              << e << "\n";
    EXPECT_LE(e, 0.022) << "V = " << V;  // docs/plant.md V2
  }
  const double e16 = fixedDtError(16, 50.0, true);
  std::cout << "Wagner fixed dt, M=16, V=50 (ratio 16): " << e16 << "\n";
  EXPECT_LE(e16, 0.025);
}

TEST(TypicalSection, WagnerWithoutEpsilonIsWrong) {
  // Regression that the Katz–Plotkin placement is what makes fixed dt work: without it the errors are
  // 0.12–0.45 (docs/plant.md V2); require > 0.1 at every speed.
  for (double V : {20.0, 35.0, 50.0}) {
    const double e = fixedDtError(8, V, false);
    std::cout << "Wagner fixed dt without epsilon, V=" << V << ": " << e << "\n";
    EXPECT_GT(e, 0.1) << "V = " << V;
  }
}

TEST(TypicalSection, FlutterConvergesTowardsTheodorsen) {
  // docs/plant.md V3: Hodges & Pierce set, CFL = 1, 10-chord truncated wake (far_last off: a semi-infinite
  // last ring holds an oscillating far vortex that does not convect, which makes the flutter speed
  // depend on the wake length; with truncation 10, 30, 60 chords agree to 3e-4 at M = 8).
  // Theodorsen k-method 2.184.
  const double ref[] = {2.249, 2.220, 2.203};
  double prev_err = 1e9;
  int i = 0;
  for (int M : {4, 8, 16}) {
    TypicalSectionConfig cfg;
    cfg.panels = M;
    cfg.wake_panels = 10 * M;
    cfg.far_last = false;
    TypicalSectionFlutterOptions opt;
    opt.v_min = 1.8;
    opt.v_max = 2.6;
    opt.v_step = 0.1;
    const auto f = typicalSectionFlutter(cfg, opt);
    ASSERT_TRUE(f.found) << "M = " << M;
    std::cout << "A2D flutter M=" << M << ": U/(b w_theta) = " << f.speed << ", w/w_theta = " << f.frequency
              << "\n";
    const double err = std::abs(f.speed - 2.184) / 2.184;
    EXPECT_LT(err, prev_err) << "error must fall with M";
    prev_err = err;
    EXPECT_NEAR(f.speed, ref[i], 1e-3 * ref[i]) << "docs/plant.md V3 [P] regression (3 digits), M = " << M;
    if (M == 16) {
      EXPECT_LE(err, 0.015);                   // docs/plant.md V3 pass criterion
      EXPECT_NEAR(f.frequency, 0.642, 0.004);  // [P] 0.642 (30-chord wake); 10 chords: 0.644
    }
    ++i;
  }
}

TEST(TypicalSection, FlutterFixedDt) {
  // docs/plant.md V3: fixed dt with V dt/Δx ≈ 4 at flutter: M = 16 gives 2.219, M = 8 gives 2.247 [P].
  const double ref[] = {2.247, 2.219};
  int i = 0;
  for (int M : {8, 16}) {
    TypicalSectionConfig cfg;
    cfg.panels = M;
    cfg.cfl_one = false;
    cfg.dt = 4.0 * (2.0 / M) / 2.2;
    cfg.wake_panels = 10 * M;  // 40 (M = 16) or 20 (M = 8) chords of V dt rings
    cfg.far_last = false;
    TypicalSectionFlutterOptions opt;
    opt.v_min = 1.8;
    opt.v_max = 2.6;
    const auto f = typicalSectionFlutter(cfg, opt);
    ASSERT_TRUE(f.found);
    std::cout << "A2D flutter fixed dt, M=" << M << ": " << f.speed << "\n";
    EXPECT_NEAR(f.speed, ref[i], 1e-3 * ref[i]) << "M = " << M;
    ++i;
  }
}

TEST(TypicalSection, SteadyMorphAndFlap) {
  // docs/plant.md V11: thin-airfoil values, parabolic morph Cl = 3√3, Cm_c/4 = −π/3; plain 25% flap
  // Cl = 2(π − θ_h + sin θ_h) = 3.826, Cm = −½ sin θ_h (1 − cos θ_h) = −0.6495 (cos θ_h = −1/2).
  TypicalSectionConfig cfg;
  cfg.rigid = true;
  cfg.panels = 8;
  cfg.wake_panels = 80;
  cfg.flap = FlapShape::morph;
  Eigen::MatrixXd g = TypicalSection(cfg, 1.0).staticGain();
  std::cout << "morph M=8: Cl_F " << g(2, 1) << " Cm_F " << g(3, 1) << "; alpha: Cl " << g(2, 0) << " Cm "
            << g(3, 0) << "\n";
  EXPECT_NEAR(g(2, 1), 5.182, 1e-3 * 5.182);   // [P] regression
  EXPECT_NEAR(g(3, 1), -1.026, 1e-3 * 1.026);  // [P] regression
  EXPECT_NEAR(g(2, 1), 3.0 * std::sqrt(3.0), 0.01 * 5.196);
  EXPECT_NEAR(g(3, 1), -M_PI / 3.0, 0.025 * 1.047);
  EXPECT_NEAR(g(2, 0), 2.0 * M_PI, 1e-9);  // lumped vortex: exact 2π for the flat plate, Cm_c/4 = 0
  EXPECT_NEAR(g(3, 0), 0.0, 1e-9);
  cfg.flap = FlapShape::plain;
  cfg.panels = 64;
  cfg.wake_panels = 640;
  g = TypicalSection(cfg, 1.0).staticGain();
  std::cout << "plain flap M=64: Cl_b " << g(2, 1) << " Cm_b " << g(3, 1) << "\n";
  EXPECT_NEAR(g(2, 1), 3.800, 1e-3 * 3.8);  // [P] regression
  EXPECT_NEAR(g(2, 1), 3.826, 0.01 * 3.826);
  EXPECT_NEAR(g(3, 1), -0.6495, 0.02 * 0.6495);
}

TEST(TypicalSection, ExplicitOperatorsSatisfyDescriptor) {
  TypicalSectionConfig cfg;
  cfg.panels = 6;
  cfg.wake_panels = 40;
  cfg.cfl_one = false;
  cfg.dt = 0.05;
  cfg.flap = FlapShape::morph;
  TypicalSection p(cfg, 1.7);
  const auto& d = p.descriptor();
  const auto& m = p.explicitOperators();
  EXPECT_TRUE(test::matricesNear(d.E * m.A, d.F, 1e-12, "E A = F"));
  EXPECT_TRUE(test::matricesNear(d.E * m.B, d.G, 1e-12, "E B = G"));
  EXPECT_TRUE(test::matricesNear(d.E * m.R, d.H, 1e-12, "E R = H"));
  EXPECT_EQ(m.B.col(0).cwiseAbs().maxCoeff(), 0.0);  // α enters only at k+1 (no rate term)
  EXPECT_GT(m.B.col(1).cwiseAbs().maxCoeff(), 0.0);  // β̇ term
  EXPECT_EQ(p.nx(), 6 + 40 + 8);
  EXPECT_THROW(TypicalSection(cfg, -1.0), OptionError);
  cfg.panels = 0;
  EXPECT_THROW(TypicalSection(cfg, 1.0), OptionError);
}

}  // namespace
}  // namespace snaprom
