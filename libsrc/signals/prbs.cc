#include "signals/prbs.h"

#include <string>

#include "core/error.h"

namespace snaprom::signals {
namespace {

// Maximal-length Fibonacci taps (bit positions counted from 1), orders 2..20.
const std::vector<std::vector<int>>& tapTable() {
  static const std::vector<std::vector<int>> t = {{},
                                                  {},
                                                  {2, 1},
                                                  {3, 2},
                                                  {4, 3},
                                                  {5, 3},
                                                  {6, 5},
                                                  {7, 6},
                                                  {8, 6, 5, 4},
                                                  {9, 5},
                                                  {10, 7},
                                                  {11, 9},
                                                  {12, 11, 10, 4},
                                                  {13, 12, 11, 8},
                                                  {14, 13, 12, 2},
                                                  {15, 14},
                                                  {16, 15, 13, 4},
                                                  {17, 14},
                                                  {18, 11},
                                                  {19, 18, 17, 14},
                                                  {20, 17}};
  return t;
}

}  // namespace

void PrbsOptions::validate() const {
  if (samples < 1) throw OptionError("samples", std::to_string(samples), "must be >= 1");
  if (order < 2 || order > 20) throw OptionError("order", std::to_string(order), "must be in [2, 20]");
  if (clock < 1) throw OptionError("clock", std::to_string(clock), "must be >= 1");
  if (amplitudes.empty()) throw OptionError("amplitudes", "[]", "need one amplitude per channel");
}

std::vector<int> prbsBits(int order, std::uint32_t state, int count) {
  if (order < 2 || order > 20) throw OptionError("order", std::to_string(order), "must be in [2, 20]");
  const std::uint32_t mask = (1u << order) - 1u;
  state &= mask;
  if (state == 0) throw OptionError("state", "0", "LFSR register must be non-zero");
  const auto& taps = tapTable()[static_cast<std::size_t>(order)];
  std::vector<int> bits(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    bits[static_cast<std::size_t>(i)] = static_cast<int>(state & 1u);
    std::uint32_t fb = 0;
    for (int t : taps) fb ^= state >> (order - t);
    state = (state >> 1) | ((fb & 1u) << (order - 1));
  }
  return bits;
}

Eigen::MatrixXd prbs(const PrbsOptions& o) {
  o.validate();
  const std::uint64_t period = (1ull << o.order) - 1ull;
  const auto nu = static_cast<Eigen::Index>(o.amplitudes.size());
  const int nbits = (o.samples + o.clock - 1) / o.clock;
  Eigen::MatrixXd u(nu, o.samples);
  std::vector<int> bits;
  for (Eigen::Index c = 0; c < nu; ++c) {
    if (c == 0 || !o.same_for_all_channels) {
      const std::uint64_t s = o.seed + (o.same_for_all_channels ? 0u : static_cast<std::uint64_t>(c));
      bits = prbsBits(o.order, static_cast<std::uint32_t>(1u + s % period), nbits);
    }
    for (int k = 0; k < o.samples; ++k)
      u(c, k) = bits[static_cast<std::size_t>(k / o.clock)] ? o.amplitudes[c] : -o.amplitudes[c];
  }
  return u;
}

}  // namespace snaprom::signals
