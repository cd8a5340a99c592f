// docs/plant.md §5 V6 (Goland 3-D UVLM flutter) and V7 (REF flutter, stability on the V grid, parameter
// sensitivities): dense eigenvalues of the explicit A over V, so these take a minute or more.
#include <gtest/gtest.h>

#include <cmath>

#include "solvers/wing.h"

namespace snaprom {
namespace {

double flutter(const WingConfig& c, double v_min, double v_step, double v_max, double* freq = nullptr) {
  FlutterOptions o;
  o.v_min = v_min;
  o.v_step = v_step;
  o.v_max = v_max;
  o.tolerance = 1e-3;
  const FlutterResult r = flutterSpeed(c, o);
  EXPECT_TRUE(r.found) << r.summary();
  if (freq) *freq = r.frequency;
  return r.speed;
}

TEST(WingFlutterSlow, V7RefFlutterAndStabilityOnTheGrid) {
  FlutterOptions o;
  o.v_min = 20.0;
  o.v_step = 2.0;  // the 16-point grid 20, 22, …, 50 is part of the scan
  o.v_max = 90.0;
  o.tolerance = 1e-3;
  const FlutterResult r = flutterSpeed(WingConfig(), o);  // matrix-free Arnoldi
  ASSERT_TRUE(r.found) << r.summary();
  for (size_t i = 0; i < r.scan_speed.size(); ++i) {
    if (r.scan_speed[i] <= 50.0 + 1e-9) {
      EXPECT_LT(r.scan_growth[i], 0.0) << "V = " << r.scan_speed[i];
    }
  }
  // docs/plant.md V7 [P]: 70.78 m/s at 88.8 rad/s; pass band 70.8 ± 0.3.
  EXPECT_NEAR(r.speed, 70.8, 0.3);
  EXPECT_NEAR(r.speed, 70.78, 0.005 + 1e-4 * 70.78);
  EXPECT_NEAR(r.frequency, 88.8, 0.05 + 1e-3 * 88.8);
  // All eigenvalues of the dense explicit A give the same crossing.
  o.dense = true;
  o.v_min = 66.0;
  const FlutterResult a = flutterSpeed(WingConfig(), o);
  EXPECT_NEAR(a.speed, r.speed, 2e-3);
  EXPECT_NEAR(a.frequency, r.frequency, 1e-3);
}

TEST(WingFlutterSlow, V7Sensitivities) {
  // docs/plant.md V7 [P] (2 decimals; bisection to 1e-3 m/s): wake length and shed offset.
  struct Case {
    const char* what;
    WingConfig cfg;
    double ref;
  };
  std::vector<Case> cases;
  WingConfig c;
  c.wake_rows = 15;
  cases.push_back({"M_w = 15", c, 70.80});
  c = WingConfig();
  c.wake_rows = 60;
  cases.push_back({"M_w = 60", c, 70.76});
  c = WingConfig();
  c.shed_offset = 0.2;
  cases.push_back({"eps = 0.2", c, 70.27});
  c = WingConfig();
  c.shed_offset = 0.3;
  cases.push_back({"eps = 0.3", c, 71.12});
  c = WingConfig();
  c.chord_panels = 8;
  cases.push_back({"M = 8", c, 70.21});
  c = WingConfig();
  c.dt = 0.003;
  c.wake_rows = 60;  // M_w dt fixed
  cases.push_back({"dt = 0.003", c, 70.52});
  for (const Case& k : cases)
    EXPECT_NEAR(flutter(k.cfg, 66.0, 2.0, 80.0), k.ref, 0.005 + 1e-4 * k.ref) << k.what;
}

TEST(WingFlutterSlow, V6GolandUvlmFlutter) {
  // CFL = 1, 10-chord wake, ρ = 1.02, 4 modes (Ritz 6+6), full span (the symmetric flutter mode
  // is the half-span-with-image result; the antisymmetric modes are extra, stable roots).
  double w = 0.0;
  const double v48 = flutter(WingConfig::goland(4, 8), 150.0, 10.0, 200.0, &w);
  EXPECT_NEAR(v48, 170.7, 0.05 + 1e-3 * 170.7);  // [P] M = 4, N = 8
  EXPECT_NEAR(v48 / 166.0, 1.0, 0.04);           // SHARPy regression value ±4 %
  const double v88 = flutter(WingConfig::goland(8, 8), 160.0, 5.0, 190.0, &w);
  EXPECT_NEAR(v88, 168.1, 0.05 + 1e-3 * 168.1);  // [P] M = 8, N = 8: 168.1 m/s, 68.4 rad/s
  EXPECT_NEAR(w, 68.4, 0.05 + 2e-3 * 68.4);
  EXPECT_NEAR(v88 / 166.0, 1.0, 0.04);
}

}  // namespace
}  // namespace snaprom
