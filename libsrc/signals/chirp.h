#pragma once
// Linear chirp: instantaneous frequency f(t) = f0 + (f1 − f0) t / T rising from f0 at t = 0 to
// f1 at t = T = (samples − 1)·dt, u(t) = a sin(2π (f0 t + (f1 − f0) t² / (2T)) + φ).
// Seed 003 Sec. 4.3.2 sweeps all channels from f_r/(50π) to 2 f_r/(15π) Hz.
#include <Eigen/Dense>
#include <vector>

namespace snaprom::signals {

struct ChirpOptions {
  int samples = 501;
  double dt = 0.006;               // s
  double f0 = 0.1;                 // Hz at t = 0
  double f1 = 10.0;                // Hz at the last sample
  std::vector<double> amplitudes;  // one per channel
  double phase = 0.0;              // rad (0: starts at zero, sine form)

  void validate() const;
};

Eigen::MatrixXd chirp(const ChirpOptions& options);

}  // namespace snaprom::signals
