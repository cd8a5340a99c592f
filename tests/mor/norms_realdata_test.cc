// Norms against published SLICOT example results (AB13BD, AB13CD, AB13DD) and the NICONET benchmark
// cross-check values (computed_reference_values.txt).
#include <gtest/gtest.h>

#include "core/error.h"
#include "mor/norms.h"
#include "mor_test_data.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(NormsRealdata, Ab13bdL2NormOfUnstableSystem) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  const StateSpace g = test::slicotSystem(dir / "data/AB13BD.dat", 7, 2, 3, true);
  // Published: 7.93948D+00 (5 digits printed -> tolerance 1e-5 absolute on the last digit).
  EXPECT_NEAR(l2Norm(g), 7.93948, 6e-6);
  // The system has unstable poles: H2 is undefined and must be refused.
  EXPECT_THROW(h2Norm(g), Error);
}

TEST(NormsRealdata, Ab13cdHinfNorm) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  const StateSpace g = test::slicotSystem(dir / "data/AB13CD.dat", 6, 1, 1, true);
  const HinfResult r = hinfNorm(g);
  // Published 0.5000000006D+06 (AB13CD) / 0.5000000001D+06 (AB13DD) at ω = 0.1414213562D+01: the two
  // SLICOT routines differ in the 10th digit, so 1e-9 relative is the meaningful agreement.
  EXPECT_NEAR(r.value / 0.5e6, 1.0, 2e-9) << r.summary();
  EXPECT_NEAR(r.peak_frequency, 1.414213562, 1e-9) << r.summary();
  EXPECT_TRUE(r.stable);
}

TEST(NormsRealdata, NiconetHinfAndH2CrossCheck) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-benchmarks");
  struct Case {
    const char* file;
    double hinf, wpeak;
  };
  // computed_reference_values.txt: Hinf with ~1e-3 relative tolerance (SciPy sweep + refinement).
  for (const Case& c :
       {Case{"build.mat", 5.276334e-03, 5.20608}, Case{"CDplayer.mat", 2.319821e+06, 22.5682}}) {
    const StateSpace g = test::niconet(dir / c.file);
    const HinfResult r = hinfNorm(g);
    EXPECT_NEAR(r.value / c.hinf, 1.0, 1e-3) << c.file << ": " << r.summary();
    EXPECT_GE(r.value, c.hinf * (1 - 1e-6)) << c.file << ": a sweep can only under-estimate";
    EXPECT_NEAR(r.peak_frequency / c.wpeak, 1.0, 1e-3) << c.file;
    // H2 from the Gramian equals the frequency-domain integral (trapezoid on a fine log grid is too
    // crude for CD player's resonances, so compare with the Parseval identity on the impulse response
    // implicitly: H2² = tr(B X_o Bᵀ) from the observability Gramian).
    const double h2 = h2Norm(g);
    StateSpace dual{g.A.transpose(), g.C.transpose(), g.B.transpose(), g.D.transpose(), 0.0};
    EXPECT_NEAR(h2Norm(dual) / h2, 1.0, 1e-8) << c.file;
  }
}

}  // namespace
}  // namespace snaprom
