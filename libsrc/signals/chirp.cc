#include "signals/chirp.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace snaprom::signals {

void ChirpOptions::validate() const {
  if (samples < 2) throw OptionError("samples", std::to_string(samples), "must be >= 2");
  if (!(dt > 0.0)) throw OptionError("dt", std::to_string(dt), "must be > 0");
  if (!(f0 >= 0.0)) throw OptionError("f0", std::to_string(f0), "must be >= 0");
  if (!(f1 >= 0.0)) throw OptionError("f1", std::to_string(f1), "must be >= 0");
  if (amplitudes.empty()) throw OptionError("amplitudes", "[]", "need one amplitude per channel");
}

Eigen::MatrixXd chirp(const ChirpOptions& o) {
  o.validate();
  const double T = (o.samples - 1) * o.dt;
  const auto nu = static_cast<Eigen::Index>(o.amplitudes.size());
  Eigen::MatrixXd u(nu, o.samples);
  for (int k = 0; k < o.samples; ++k) {
    const double t = k * o.dt;
    const double s = std::sin(2.0 * M_PI * (o.f0 * t + 0.5 * (o.f1 - o.f0) * t * t / T) + o.phase);
    for (Eigen::Index c = 0; c < nu; ++c) u(c, k) = o.amplitudes[c] * s;
  }
  return u;
}

}  // namespace snaprom::signals
