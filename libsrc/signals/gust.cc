#include "signals/gust.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace snaprom::signals {

void OneMinusCosineGustOptions::validate() const {
  if (samples < 1) throw OptionError("samples", std::to_string(samples), "must be >= 1");
  if (!(dt > 0.0)) throw OptionError("dt", std::to_string(dt), "must be > 0");
  if (!(duration > 0.0)) throw OptionError("duration", std::to_string(duration), "must be > 0");
  if (!(start >= 0.0)) throw OptionError("start", std::to_string(start), "must be >= 0");
  if (!std::isfinite(amplitude)) throw OptionError("amplitude", std::to_string(amplitude), "must be finite");
}

Eigen::RowVectorXd oneMinusCosineGust(const OneMinusCosineGustOptions& o) {
  o.validate();
  Eigen::RowVectorXd w = Eigen::RowVectorXd::Zero(o.samples);
  for (int k = 0; k < o.samples; ++k) {
    const double tau = k * o.dt - o.start;
    if (tau >= 0.0 && tau <= o.duration)
      w(k) = 0.5 * o.amplitude * (1.0 - std::cos(2.0 * M_PI * tau / o.duration));
  }
  return w;
}

double gustDuration(double gradient_distance, double speed) {
  if (!(gradient_distance > 0.0))
    throw OptionError("gradient_distance", std::to_string(gradient_distance), "must be > 0");
  if (!(speed > 0.0)) throw OptionError("speed", std::to_string(speed), "must be > 0");
  return 2.0 * gradient_distance / speed;
}

}  // namespace snaprom::signals
