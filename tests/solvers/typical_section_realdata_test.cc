// A2D and the Theodorsen k-method against the Hodges & Pierce typical-section V-g-f curves
// (../shared/data/typical-section: p-method with Peters finite-state inflow, AeroBeams.jl test data):
// flutter U_F/(bω_θ) = 2.166 (ω_F/ω_θ = 0.655), divergence √(μr²/(1+2a)) = √8 = 2.828.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "solvers/theodorsen.h"
#include "solvers/typical_section.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

std::vector<std::vector<double>> readRows(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::vector<double> r;
    double v;
    while (s >> v) r.push_back(v);
    if (!r.empty()) rows.push_back(r);
  }
  return rows;
}

struct Crossing {
  double U = 0.0, w = 0.0;
};
// First upward zero crossing of the damping row `mode` (linear interpolation), U in U/(bω_θ).
Crossing dataFlutter(const std::filesystem::path& dir, int mode) {
  const auto f = readRows(dir / "freqs.txt"), d = readRows(dir / "damps.txt");
  const double bw = 25.0;  // b ω_θ = 0.5 m · 50 rad/s (README)
  for (std::size_t i = 1; i < d[0].size(); ++i) {
    const double g0 = d[static_cast<std::size_t>(mode)][i - 1], g1 = d[static_cast<std::size_t>(mode)][i];
    if (g0 < 0.0 && g1 >= 0.0) {
      const double t = -g0 / (g1 - g0);
      return {(d[0][i - 1] + t * (d[0][i] - d[0][i - 1])) / bw,
              f[static_cast<std::size_t>(mode)][i - 1] +
                  t * (f[static_cast<std::size_t>(mode)][i] - f[static_cast<std::size_t>(mode)][i - 1])};
    }
  }
  return {};
}

TEST(TypicalSectionRealData, FlutterAgainstHodgesPierce) {
  SNAPROM_REQUIRE_DATA(dir, "typical-section");
  const Crossing ref = dataFlutter(dir, 1);
  std::cout << "data: flutter U/(b w) = " << ref.U << ", w/w_theta = " << ref.w << "\n";
  ASSERT_NEAR(ref.U, 2.166, 2e-3);  // the README's value, so we read the files right
  const auto th = theodorsenTypicalSectionFlutter(TypicalSectionConfig{});
  // Theodorsen (exact C(k)) vs the Peters finite-state approximation: 1.5% on speed, 2% on frequency.
  EXPECT_NEAR(th.speed, ref.U, 0.015 * ref.U);
  EXPECT_NEAR(th.frequency, ref.w, 0.02 * ref.w);
  TypicalSectionConfig cfg;
  cfg.panels = 16;
  cfg.wake_panels = 160;
  cfg.far_last = false;
  TypicalSectionFlutterOptions opt;
  opt.v_min = 1.8;
  opt.v_max = 2.6;
  const auto a2d = typicalSectionFlutter(cfg, opt);
  std::cout << "Theodorsen " << th.speed << " / " << th.frequency << "; A2D M=16 " << a2d.speed << " / "
            << a2d.frequency << "\n";
  // A2D M = 16 sits 0.9% above Theodorsen (docs/plant.md V3); against the data allow 2.5% and 2.5%.
  EXPECT_NEAR(a2d.speed, ref.U, 0.025 * ref.U);
  EXPECT_NEAR(a2d.frequency, ref.w, 0.025 * ref.w);
}

TEST(TypicalSectionRealData, FrequenciesBelowFlutter) {
  SNAPROM_REQUIRE_DATA(dir, "typical-section");
  const auto f = readRows(dir / "freqs.txt");
  TypicalSectionConfig cfg;
  cfg.panels = 16;
  cfg.wake_panels = 160;
  cfg.far_last = false;
  for (std::size_t i = 7; i < f[0].size() && f[0][i] / 25.0 < 2.1; i += 8) {
    const double U = f[0][i] / 25.0;
    TypicalSection p(cfg, U);
    const Eigen::VectorXcd lam = p.eigenvalues();
    // The two structural roots are the oscillatory ones closest to the unit circle.
    std::vector<std::pair<double, double>> roots;  // (|log λ| real part, ω)
    for (Eigen::Index j = 0; j < lam.size(); ++j) {
      const double ang = std::abs(std::arg(lam(j)));
      if (ang < 1e-9 || ang > M_PI - 0.05 || lam(j).imag() < 0) continue;
      roots.push_back({-std::log(std::abs(lam(j))), ang / p.dt()});
    }
    std::sort(roots.begin(), roots.end());
    ASSERT_GE(roots.size(), 2u);
    double w1 = roots[0].second, w2 = roots[1].second;
    if (w1 > w2) std::swap(w1, w2);
    std::cout << "U/(b w) = " << U << ": A2D " << w1 << ", " << w2 << "; data " << f[1][i] << ", " << f[2][i]
              << "\n";
    // Frequencies of the coalescing pair: 3% (Peters inflow vs UVLM M = 16; the p-method data carry no
    // discretisation error, A2D's flutter frequency is 1.7% off).
    EXPECT_NEAR(w1, std::min(f[1][i], f[2][i]), 0.03 * std::min(f[1][i], f[2][i])) << "U = " << U;
    EXPECT_NEAR(w2, std::max(f[1][i], f[2][i]), 0.03 * std::max(f[1][i], f[2][i])) << "U = " << U;
  }
}

TEST(TypicalSectionRealData, StaticDivergence) {
  SNAPROM_REQUIRE_DATA(dir, "typical-section");
  // Zero crossing of the third (aerodynamic / divergence) row of the data.
  const auto d = readRows(dir / "damps.txt");
  double Ud = 0.0;
  for (std::size_t i = 1; i < d[0].size(); ++i)
    if (d[3][i - 1] < 0.0 && d[3][i] >= 0.0)
      Ud = (d[0][i - 1] + (d[0][i] - d[0][i - 1]) * (-d[3][i - 1]) / (d[3][i] - d[3][i - 1])) / 25.0;
  std::cout << "data divergence " << Ud << "\n";
  ASSERT_NEAR(Ud, 2.828, 5e-3);
  // A2D: the static system (E − F) x = 0 becomes singular: sign change of det(E − F).
  TypicalSectionConfig cfg;
  cfg.panels = 8;
  cfg.wake_panels = 80;
  auto sign = [&](double U) {
    TypicalSection p(cfg, U);
    const Eigen::MatrixXd EF = p.descriptor().E - p.descriptor().F;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(EF);
    double s = lu.permutationP().determinant();
    for (Eigen::Index i = 0; i < EF.rows(); ++i) s *= lu.matrixLU()(i, i) > 0 ? 1.0 : -1.0;
    return s;
  };
  double a = 2.5, b = 3.2;
  ASSERT_NE(sign(a), sign(b));
  while (b - a > 1e-6) {
    const double m = 0.5 * (a + b);
    (sign(m) == sign(a) ? a : b) = m;
  }
  std::cout << "A2D divergence " << a << " (exact sqrt(8) = " << std::sqrt(8.0) << ")\n";
  // The lumped-vortex steady lift is exactly 2π at c/4 with the semi-infinite last ring, so the
  // static divergence is √8 up to round-off and bisection.
  EXPECT_NEAR(a, std::sqrt(8.0), 1e-5);
  EXPECT_NEAR(a, Ud, 0.005 * Ud);
}

}  // namespace
}  // namespace snaprom
