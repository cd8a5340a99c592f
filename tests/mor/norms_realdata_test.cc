// Norms against published SLICOT example results (AB13BD, AB13CD, AB13DD) and the NICONET benchmark
// cross-check values (computed_reference_values.txt).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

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
    // H2 against SciPy (independent code: scipy.io.loadmat + solve_continuous_lyapunov, LAPACK trsyl):
    // H2² = tr(C P Cᵀ) with A P + P Aᵀ + B Bᵀ = 0. 1e-7 relative: two Bartels–Stewart solvers on
    // these well-separated spectra agree to ~1e-10; the margin covers CD player's 1e6 dynamic range.
    const double h2 = h2Norm(g);
    test::TempDir tmp;
    std::ofstream(tmp / "h2.py") << R"(import sys, numpy as np, scipy.io, scipy.linalg, scipy.sparse
m = scipy.io.loadmat(sys.argv[1])
def get(k):
    v = m[k]
    return (v.toarray() if scipy.sparse.issparse(v) else np.asarray(v)).astype(float)
A, B, C = get('A'), get('B'), get('C')
P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
print(repr(float(np.sqrt(np.trace(C @ P @ C.T)))))
)";
    const std::string cmd = "/usr/bin/python3 '" + (tmp / "h2.py").string() + "' '" +
                            (dir / c.file).string() + "' > '" + (tmp / "h2.txt").string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const double h2_scipy = std::stod(test::readText(tmp / "h2.txt"));
    EXPECT_NEAR(h2 / h2_scipy, 1.0, 1e-7) << c.file << ": snaprom " << h2 << ", scipy " << h2_scipy;
  }
}

}  // namespace
}  // namespace snaprom
