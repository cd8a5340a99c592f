#pragma once
// Random-order impulse sequence: the seed authors' training protocol (seed 003 Sec. 4.1, and
// ../shared/data/flexwing-naca6418/README.md): every channel receives one impulse of +a_c and one
// of −a_c (a_c = amplitude of channel c), the 2·n_u impulses are placed one every `spacing`
// samples starting at sample `first`, in a seeded random order; the signal is zero elsewhere.
// The authors' files have n_u = 6, spacing 30 and the first impulse at sample 29 (0-based).
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace snaprom::signals {

struct ImpulseSequenceOptions {
  int samples = 501;               // number of samples (columns) of the signal
  std::vector<double> amplitudes;  // one per channel (n_u = size); all > 0
  int spacing = 30;                // samples between consecutive impulses (authors: 30)
  int first = 29;                  // index of the first impulse (authors' files: 29)
  bool both_signs = true;          // +a and −a per channel (authors); false: +a only
  std::uint64_t seed = 3;          // order of the impulses

  // Throws OptionError naming the field (also when the impulses do not fit in `samples`).
  void validate() const;
};

struct ImpulseEvent {
  int sample;
  int channel;
  double value;
};

// n_u × samples signal. `events` (optional) receives the impulses in time order.
Eigen::MatrixXd impulseSequence(const ImpulseSequenceOptions& options,
                                std::vector<ImpulseEvent>* events = nullptr);

// A single impulse of `amplitude` at sample `at` in `channel` (the per-channel impulse runs of
// the empirical controllability Gramian, docs/design.md §4.1).
Eigen::MatrixXd singleImpulse(int channels, int samples, int channel, double amplitude, int at = 0);

}  // namespace snaprom::signals
