// The Dryden generator against an independent reference: scipy.signal.welch (Hann, 1024-sample
// segments) of the generated series, band-averaged, against the MIL-HDBK-1797 Dryden spectra written
// out in the script (not drydenPsd), aliased at the sample rate:
//   Φ_u(ω) = σ² 2L/(πV) / (1 + (Lω/V)²),   Φ_w(ω) = σ² L/(πV) (1 + 3(Lω/V)²) / (1 + (Lω/V)²)²,
// one-sided in rad/s (∫₀^∞ Φ dω = σ²). Also the corner shape: Φ_w has its (1 + 3x²)/(1 + x²)² form, so
// the ratio of band means below and above the corner V/L is checked on its own.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "signals/dryden.h"
#include "support/test_support.h"

namespace snaprom::signals {
namespace {

TEST(DrydenScipy, WelchPsdMatchesTheHandbookSpectrum) {
  for (auto c : {DrydenComponent::vertical, DrydenComponent::longitudinal}) {
    DrydenOptions o;
    o.samples = 1 << 18;
    o.dt = 0.006;
    o.speed = 20.0;
    o.length = 2.0;  // corner V/L = 10 rad/s, Nyquist 524 rad/s
    o.sigma = 1.5;
    o.component = c;
    o.seed = 777;
    const Eigen::RowVectorXd w = dryden(o);
    test::TempDir tmp;
    {
      std::ofstream f(tmp / "w.bin", std::ios::binary);
      f.write(reinterpret_cast<const char*>(w.data()),
              static_cast<std::streamsize>(w.size() * sizeof(double)));
    }
    std::ofstream(tmp / "psd.py") << R"(import sys, numpy as np, scipy.signal
x = np.fromfile(sys.argv[1], dtype='<f8'); dt, V, L, s, comp = 0.006, 20.0, 2.0, 1.5, sys.argv[2]
f, P = scipy.signal.welch(x, fs=1/dt, window='hann', nperseg=1024, detrend=False)
om, Phi = 2*np.pi*f, P/(2*np.pi)                      # per Hz -> per rad/s
def dry(w):
    a = (L*w/V)**2
    return s*s*2*L/(np.pi*V)/(1+a) if comp == 'u' else s*s*L/(np.pi*V)*(1+3*a)/(1+a)**2
ws = 2*np.pi/dt
ref = sum(dry(np.abs(om + m*ws)) for m in range(-200, 201))
worst, bands = 0.0, 0
for j0 in range(2, len(om) - 8, 8):
    if om[j0+8] >= 150: break
    r = Phi[j0:j0+8].mean()/ref[j0:j0+8].mean(); worst = max(worst, abs(r-1)); bands += 1
lo = (om > 1) & (om < 6); hi = (om > 40) & (om < 80)
print(worst, bands, Phi[lo].mean()/Phi[hi].mean(), ref[lo].mean()/ref[hi].mean())
)";
    const std::string cmd = "/usr/bin/python3 '" + (tmp / "psd.py").string() + "' '" +
                            (tmp / "w.bin").string() + "' " + (c == DrydenComponent::vertical ? "w" : "u") +
                            " > '" + (tmp / "out.txt").string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::istringstream in(test::readText(tmp / "out.txt"));
    double worst = 0, ratio = 0, ratio_ref = 0;
    int bands = 0;
    in >> worst >> bands >> ratio >> ratio_ref;
    ASSERT_GT(bands, 10) << test::readText(tmp / "out.txt");
    // 256 segments × 8 bins: relative sd of a band mean ≈ 2.5%; 12% ≈ 5 sd (the u-form for w is > 30% off).
    EXPECT_LT(worst, 0.12) << (c == DrydenComponent::vertical ? "w" : "u");
    // Low (1–6 rad/s, 5 bins) over high (40–80 rad/s, 39 bins) band mean: the shape across the corner.
    // ~340 independent segments: sd ≈ 2.5% (low band) and 1% (high band), so 12% is > 4 sd, while the
    // u-form for w (or a corner off by 2x) moves the ratio by > 40%.
    EXPECT_NEAR(ratio / ratio_ref, 1.0, 0.12)
        << "shape across the corner, ratio " << ratio << " vs " << ratio_ref;
  }
}

}  // namespace
}  // namespace snaprom::signals
