#include "signals/impulse_sequence.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "signals/detail/random.h"

namespace snaprom::signals {

void ImpulseSequenceOptions::validate() const {
  if (amplitudes.empty()) throw OptionError("amplitudes", "[]", "need one amplitude per channel");
  for (std::size_t c = 0; c < amplitudes.size(); ++c)
    if (!(amplitudes[c] > 0.0) || !std::isfinite(amplitudes[c]))
      throw OptionError("amplitudes[" + std::to_string(c) + "]", std::to_string(amplitudes[c]),
                        "must be finite and > 0");
  if (spacing < 1) throw OptionError("spacing", std::to_string(spacing), "must be >= 1");
  if (first < 0) throw OptionError("first", std::to_string(first), "must be >= 0");
  const int count = static_cast<int>(amplitudes.size()) * (both_signs ? 2 : 1);
  const int last = first + (count - 1) * spacing;
  if (samples <= last)
    throw OptionError("samples", std::to_string(samples),
                      "must exceed the last impulse index " + std::to_string(last) + " (" +
                          std::to_string(count) + " impulses every " + std::to_string(spacing) +
                          " samples from " + std::to_string(first) + ")");
}

Eigen::MatrixXd impulseSequence(const ImpulseSequenceOptions& o, std::vector<ImpulseEvent>* events) {
  o.validate();
  const int nu = static_cast<int>(o.amplitudes.size());
  std::vector<ImpulseEvent> list;
  for (int c = 0; c < nu; ++c) {
    list.push_back({0, c, o.amplitudes[c]});
    if (o.both_signs) list.push_back({0, c, -o.amplitudes[c]});
  }
  internal::SeededRng rng(o.seed);
  for (int i = static_cast<int>(list.size()) - 1; i > 0; --i)  // Fisher–Yates
    std::swap(list[i], list[static_cast<std::size_t>(rng.integer(0, i))]);
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(nu, o.samples);
  for (std::size_t i = 0; i < list.size(); ++i) {
    list[i].sample = o.first + static_cast<int>(i) * o.spacing;
    u(list[i].channel, list[i].sample) = list[i].value;
  }
  if (events) *events = list;
  return u;
}

Eigen::MatrixXd singleImpulse(int channels, int samples, int channel, double amplitude, int at) {
  if (channels < 1) throw OptionError("channels", std::to_string(channels), "must be >= 1");
  if (channel < 0 || channel >= channels)
    throw OptionError("channel", std::to_string(channel), "must be in [0, " + std::to_string(channels) + ")");
  if (at < 0 || at >= samples)
    throw OptionError("at", std::to_string(at), "must be in [0, samples = " + std::to_string(samples) + ")");
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(channels, samples);
  u(channel, at) = amplitude;
  return u;
}

}  // namespace snaprom::signals
