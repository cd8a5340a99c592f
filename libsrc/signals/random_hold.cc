#include "signals/random_hold.h"

#include <string>

#include "core/error.h"
#include "signals/detail/random.h"

namespace snaprom::signals {

void RandomHoldOptions::validate() const {
  if (samples < 1) throw OptionError("samples", std::to_string(samples), "must be >= 1");
  if (amplitudes.empty()) throw OptionError("amplitudes", "[]", "need one amplitude per channel");
  if (min_hold < 1) throw OptionError("min_hold", std::to_string(min_hold), "must be >= 1");
  if (max_hold < min_hold)
    throw OptionError("max_hold", std::to_string(max_hold),
                      "must be >= min_hold = " + std::to_string(min_hold));
}

Eigen::MatrixXd randomHold(const RandomHoldOptions& o) {
  o.validate();
  internal::SeededRng rng(o.seed);
  const auto nu = static_cast<Eigen::Index>(o.amplitudes.size());
  Eigen::MatrixXd u(nu, o.samples);
  for (Eigen::Index c = 0; c < nu; ++c) {
    int k = 0;
    if (o.start_at_zero) u(c, k++) = 0.0;
    while (k < o.samples) {
      const int hold = static_cast<int>(rng.integer(o.min_hold, o.max_hold));
      const double v = rng.uniform(-o.amplitudes[c], o.amplitudes[c]);
      for (int i = 0; i < hold && k < o.samples; ++i) u(c, k++) = v;
    }
  }
  return u;
}

}  // namespace snaprom::signals
