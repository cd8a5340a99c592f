#pragma once
// Schur stability of a discrete-time LPV model along its grid (issue 16 item 2): the frozen local
// models F_j, and the interpolated F(ρ) at the midpoints and on a fine sweep of every interval
// (linear interpolation of stable F_j need not be stable). Optional correction of unstable local
// models:
//   * eigenvalues of F_j outside the disc of radius `max_radius` are moved radially onto it, in the
//     real Schur form F_j = U T Uᵀ (a 1×1 block or a 2×2 block of a conjugate pair is scaled; U is
//     orthogonal, so the correction is well conditioned even for non-normal F_j);
//   * G_j and L_j are then refitted by least squares with F_j fixed, Z1 − F_j Z0 = [G L][U0; U1]
//     (Z = W_jᵀX for BMD, VᵀX for IOROM), so the input terms absorb part of the change; H, D, P
//     are unchanged.
// An interval whose sweep is unstable although both ends are stable gets its ends' radius bound
// lowered (at most `max_rounds` times); where that does not make the sweep stable, the result
// carries the warning "interpolated_unstable". Stable local models are never changed.
#include <string>
#include <vector>

#include "rom/rom_common.h"

namespace snaprom {

struct LpvStabilityOptions {
  bool enforce = true;        // false: check and warn only
  double max_radius = 0.999;  // bound for corrected eigenvalues (< 1: a margin against round-off)
  int sweep_steps = 20;       // F(ρ) at sweep_steps + 1 points per grid interval (1-D grids)
  int max_rounds = 5;         // rounds of lowering the ends' bound of an unstable interval
  void validate() const;
};

struct LpvStabilityReport {
  double max_point_radius_before = 0.0;  // max_j ρ(F_j) of the fitted model
  double max_point_radius = 0.0;         // after the correction
  double max_sweep_radius = 0.0;         // max over the sweep (grid points and interior steps)
  double worst_rho = 0.0;                // where the sweep maximum is
  std::vector<int> corrected_points;
  bool stable = true;  // max_sweep_radius < 1
  Warnings warnings;
  std::string summary() const;  // one line
};

// Check only (no change).
LpvStabilityReport checkLpvStability(const LpvModel& model, const LpvStabilityOptions& options = {});

// Check and, when options.enforce, correct `model` in place; `data` are the training sets the
// model was regressed on (for refitting G, L), in grid order.
LpvStabilityReport enforceLpvStability(LpvModel& model, const RomData& data,
                                       const LpvStabilityOptions& options = {});

// max |λ(F)|.
double lpvSpectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& F);

namespace internal {
// F with every eigenvalue of modulus > radius scaled onto the circle of that radius (real Schur form).
Eigen::MatrixXd clipSpectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& F, double radius);
}  // namespace internal

}  // namespace snaprom
