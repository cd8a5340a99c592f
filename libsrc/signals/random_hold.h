#pragma once
// Random-hold (random step) sequence, docs/plant.md §2.6 training suggestion: each channel independently
// holds a value drawn uniformly from [−a_c, a_c] for a hold length drawn uniformly from
// [min_hold, max_hold] samples (default 5–50), then draws again. Seeded; channel streams are
// derived from one generator in channel order, so the result does not depend on threads.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace snaprom::signals {

struct RandomHoldOptions {
  int samples = 501;
  std::vector<double> amplitudes;  // one per channel (bound of the uniform draw)
  int min_hold = 5;                // samples
  int max_hold = 50;               // samples
  bool start_at_zero = false;      // true: sample 0 is 0 in every channel (start from trim)
  std::uint64_t seed = 1;

  void validate() const;
};

Eigen::MatrixXd randomHold(const RandomHoldOptions& options);

}  // namespace snaprom::signals
