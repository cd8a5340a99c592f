#pragma once
// Pseudo-random binary sequence from a maximal-length Fibonacci LFSR (seed 003 Sec. 4.3.2 uses
// PRBS-9: feedback polynomial x⁹ + x⁵ + 1, period 2⁹ − 1 = 511, 256 "+a" and 255 "−a" values per
// period). Orders 2–20 are tabulated (maximal-length taps, e.g. Xilinx XAPP052); the seed picks the
// non-zero initial register, i.e. a cyclic shift of the same m-sequence.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace snaprom::signals {

struct PrbsOptions {
  int samples = 501;
  int order = 9;                      // register length n; period 2^n − 1
  int clock = 1;                      // samples per bit (hold each bit this long)
  std::vector<double> amplitudes;     // one per channel: values ±a_c
  std::uint64_t seed = 1;             // initial register = 1 + seed mod (2^n − 1)
  bool same_for_all_channels = true;  // seed 003: the same PRBS in all channels; false: channel c
                                      // uses seed + c (a shifted copy)

  void validate() const;
};

Eigen::MatrixXd prbs(const PrbsOptions& options);

// One period (2^order − 1 bits, values 0/1) from the given non-zero register state.
std::vector<int> prbsBits(int order, std::uint32_t state, int count);

}  // namespace snaprom::signals
