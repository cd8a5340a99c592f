#include "signals/sine.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace snaprom::signals {

void SineOptions::validate() const {
  if (samples < 1) throw OptionError("samples", std::to_string(samples), "must be >= 1");
  if (!(dt > 0.0)) throw OptionError("dt", std::to_string(dt), "must be > 0");
  if (frequencies.empty()) throw OptionError("frequencies", "[]", "need one frequency per channel");
  if (amplitudes.size() != frequencies.size())
    throw OptionError("amplitudes", std::to_string(amplitudes.size()) + " entries",
                      "need " + std::to_string(frequencies.size()) + " (one per frequency)");
  if (!phases.empty() && phases.size() != frequencies.size())
    throw OptionError("phases", std::to_string(phases.size()) + " entries",
                      "need 0 or " + std::to_string(frequencies.size()));
  for (std::size_t c = 0; c < frequencies.size(); ++c)
    if (!(frequencies[c] >= 0.0) || !std::isfinite(frequencies[c]))
      throw OptionError("frequencies[" + std::to_string(c) + "]", std::to_string(frequencies[c]),
                        "must be finite and >= 0");
}

Eigen::MatrixXd sine(const SineOptions& o) {
  o.validate();
  const auto nu = static_cast<Eigen::Index>(o.frequencies.size());
  Eigen::MatrixXd u(nu, o.samples);
  for (Eigen::Index c = 0; c < nu; ++c) {
    const double w = 2.0 * M_PI * o.frequencies[c];
    const double phi = o.phases.empty() ? 0.0 : o.phases[c];
    for (int k = 0; k < o.samples; ++k) u(c, k) = o.amplitudes[c] * std::sin(w * k * o.dt + phi);
  }
  return u;
}

double reducedFrequency(double speed, double mean_chord) {
  if (!(mean_chord > 0.0)) throw OptionError("mean_chord", std::to_string(mean_chord), "must be > 0");
  return speed / mean_chord;
}

}  // namespace snaprom::signals
