#pragma once
// Additive stable / unstable decomposition G = G_s + G_u: a real basis T = [T_s T_u] of the two
// complementary A-invariant subspaces with T⁻¹ A T = blkdiag(A_s, A_u). The spectral projector comes
// from the Newton iteration for the matrix sign function with determinant scaling [Roberts 1980;
// Byers 1987] applied to A + αI (continuous) or to the Cayley transform (A + rI)⁻¹(A − rI), r = 1 − α
// (discrete), so that marginal modes (rigid-body poles at 0, or on the unit circle) are put in the
// unstable part with the truly unstable ones. Used to keep unstable/marginal modes exactly while the
// stable part is balanced and truncated (seed 002 needs Gramians, which exist for the stable part only).
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"
#include "mor/state_space.h"

namespace snaprom {

struct StableSplitOptions {
  // Continuous: modes with Re λ < −margin are stable. Discrete: |λ| < 1 − margin.
  double margin = 1e-8;
  // Newton sign iteration: stop when ‖Z_{k+1} − Z_k‖₁ ≤ tol ‖Z_{k+1}‖₁ (then two more steps).
  double tol = 1e-13;
  int max_iterations = 100;
  void validate() const;
};

struct StableSplitResult {
  Eigen::MatrixXd T, Tinv;  // n × n, T⁻¹ A T = blkdiag(A_s, A_u)
  Eigen::Index n_stable = 0, n_unstable = 0;
  StateSpace stable, unstable;  // (T⁻¹AT)_ss, (T⁻¹B)_s, (CT)_s, D in the stable part; D = 0 in unstable
  double decoupling_residual = 0;  // ‖off-diagonal blocks of T⁻¹AT‖_F / ‖A‖_F before they are dropped
  double cond_T = 1;               // 2-norm condition number of T
  int iterations = 0;
  Warnings warnings;
  std::string summary() const;
};

// Throws InputError for invalid systems or options.
StableSplitResult stableSplit(const StateSpace& g, const StableSplitOptions& options = {});

}  // namespace snaprom
