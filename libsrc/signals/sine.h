#pragma once
// Multi-channel sines u_c(t_k) = a_c sin(2π f_c t_k + φ_c), t_k = k·dt, and the reduced frequency
// f_r = V / c̄ of seed 003 Sec. 4.2, in which the seed states its test frequencies (in Hz):
// α at f_r/(5π), q at f_r/(10π), F_s at f_r/(20π).
#include <Eigen/Dense>
#include <vector>

namespace snaprom::signals {

struct SineOptions {
  int samples = 501;
  double dt = 0.006;                // s
  std::vector<double> frequencies;  // Hz, one per channel
  std::vector<double> amplitudes;   // one per channel (0 switches a channel off)
  std::vector<double> phases;       // rad; empty = all 0

  void validate() const;  // throws OptionError naming the field
};

Eigen::MatrixXd sine(const SineOptions& options);

// f_r = V / c̄ (1/s), seed 003 Sec. 4.2. Throws OptionError for c̄ ≤ 0.
double reducedFrequency(double speed, double mean_chord);

}  // namespace snaprom::signals
