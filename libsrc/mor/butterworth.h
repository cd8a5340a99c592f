#pragma once
// Butterworth low-pass filters as state-space weights for frequency-weighted Gramians (seed 002
// eq. 8; Sec. IV-A uses 5th-order filters at 100 rad/s). Continuous: poles ω_c e^{jπ(2k+N−1)/(2N)},
// unit DC gain. Discrete (dt > 0): the continuous prototype at the prewarped cut-off
// (2/dt) tan(ω_c dt/2), mapped by the Tustin (bilinear) transform, so |H(e^{jω_c dt})| = 1/√2.
#include "mor/state_space.h"

namespace snaprom {

// One filter per channel (block diagonal, `channels` copies): n = order · channels states.
// Throws OptionError for order < 1, cut-off ≤ 0 or (discrete) cut-off ≥ π/dt.
StateSpace butterworth(int order, double cutoff_rad_s, Eigen::Index channels, double dt = 0.0);

}  // namespace snaprom
