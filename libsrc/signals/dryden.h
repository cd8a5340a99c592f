#pragma once
// Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797 form), one velocity component along the flight
// path at airspeed V. One-sided PSDs in rad/s (∫₀^∞ Φ dω = σ²):
//   longitudinal u:      Φ_u(ω) = σ² (2L/(πV)) / (1 + (Lω/V)²)
//   lateral v, vertical w: Φ(ω) = σ² (L/(πV)) (1 + 3(Lω/V)²) / (1 + (Lω/V)²)²
// realised as white noise through the shaping filters σ√(2L/(πV))/(1 + τs) and
// σ√(L/(πV))(1 + √3 τ s)/(1 + τ s)², τ = L/V, discretised exactly (Van Loan: the discrete process
// has the continuous autocorrelation at the sample times) and started from the stationary state,
// so the sample variance is σ² from k = 0. Seeded.
#include <Eigen/Dense>
#include <cstdint>
#include <string>

namespace snaprom::signals {

enum class DrydenComponent { longitudinal, lateral, vertical };
DrydenComponent drydenComponentFromString(const std::string& s);  // "u"/"v"/"w" or full names

struct DrydenOptions {
  int samples = 501;
  double dt = 0.006;     // s
  double speed = 30.0;   // V (m/s)
  double sigma = 1.0;    // RMS gust velocity σ (m/s)
  double length = 10.0;  // scale length L (m)
  DrydenComponent component = DrydenComponent::vertical;
  std::uint64_t seed = 1;

  void validate() const;
};

// The exactly discretised shaping filter of the chosen component (samples and seed unused):
//   x_{k+1} = Φ x_k + w_k,  w_k ~ N(0, Qd),  y_k = C x_k,  stationary covariance P (C P Cᵀ = σ²).
struct DrydenFilter {
  Eigen::MatrixXd Phi, Qd, P;
  Eigen::RowVectorXd C;
};
DrydenFilter drydenFilter(const DrydenOptions& options);

// 1 × samples gust velocity (m/s); divide by V for a gust angle of attack.
Eigen::RowVectorXd dryden(const DrydenOptions& options);

// The one-sided Dryden PSD above at angular frequency ω (rad/s).
double drydenPsd(DrydenComponent component, double sigma, double length, double speed, double omega);

}  // namespace snaprom::signals
