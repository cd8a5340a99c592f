#pragma once
// Seed 000 Remark 3: the matching of Sec. 3 applied to balanced truncation. At each grid point the
// balancing transformation T_k (T⁻¹ P T⁻ᵀ = Tᵀ Q T = Σ) gives P Q = T Σ² T⁻¹, a decomposition
// Σ σ_i t_i s_iᵀ with rank-one projectors t_i s_iᵀ exactly as eigenpairs give (sᵢᵀ t_j = δ_ij). The
// eq. (23) metric on these projectors pairs the Hankel singular values along the grid (they cross and
// change order), subsets are kept by their mean σ over the grid — which minimises the grid average of
// the pointwise bound 2 Σ_truncated σ_i(ρ_k) — and V_r, W_r follow from eqs. (29)–(31) as in
// mor/modal_matching.h, so the reduced states mean the same at every point (pointwise balanced
// truncation sorted by magnitude switches states where two HSVs cross).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/lpv_model.h"
#include "mor/modal_decomposition.h"
#include "mor/modal_matching.h"
#include "mor/state_space.h"

namespace snaprom {

struct BalancedMatchingOptions {
  // Total rank of the kept HSV trajectories (> 0); a kept special (merged) subset can raise it.
  Eigen::Index order = 0;
  // tol, repeat_tol (applied to σ / max σ over the grid) and reference_point of the matching; band,
  // keep and residualize are set here.
  ModalMatchingOptions matching;
  void validate() const;
};

struct BalancedMatchingResult {
  std::vector<Eigen::VectorXd> hsv;  // per point, decreasing
  ModalMatchingResult matching;      // subsets = HSV trajectories (λ = σ / max σ)
  Eigen::Index order = 0;            // states kept
  // Pointwise balanced truncation bound 2 Σ_{truncated} σ_i(ρ_k) (discrete and continuous): max and
  // mean over the grid for the kept set.
  double max_bound = 0.0, mean_bound = 0.0;
  LpvModel reduced;  // method "balanced_matching"
  Warnings warnings;
  std::string summary() const;
};

// The balancing decomposition of one stable, minimal system: λ_i = σ_i / scale, V = T (columns t_i),
// W = T⁻ᵀ, from the square-root method (P = L Lᵀ, Q = R Rᵀ, Rᵀ L = U Σ Yᵀ, T = L Y Σ^{-1/2},
// T⁻¹ = Σ^{-1/2} Uᵀ Rᵀ). Throws InputError for an unstable system, NumericalError for a non-minimal one
// (σ_min ≤ 1e-12 σ_max).
ModalDecomposition balancingDecomposition(const StateSpace& system, double scale = 1.0,
                                          Eigen::VectorXd* hsv = nullptr);

// `points`: stable, minimal frozen models on the grid (same sizes and dt).
BalancedMatchingResult balancedTruncationMatching(const std::vector<StateSpace>& points, const Grid& grid,
                                                  const BalancedMatchingOptions& options);

}  // namespace snaprom
