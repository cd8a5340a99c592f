#pragma once
// Parameter-varying oblique projection for gridded LPV models (seed 002 Sec. III, Props. 1–3,
// implementation of Sec. III-D):
//   per point: Gramian factors L_c, L_o (Lyapunov/Stein, optionally frequency weighted by Butterworth
//   input/output filters, eq. 8, or given empirical factors), (U, Σ) = svd(L_cᵀ L_o), per-point basis
//   Ū = orth(L_c U₁) optionally weighted by Λ = Σ₁ (eq. 25);
//   fixed basis V = first n_z left singular vectors of [Ū_1Λ_1 … Ū_gΛ_g] (Prop. 3, eq. 23);
//   test spaces W_k = L_o Q R⁻ᵀ from the thin QR of L_oᵀV, so W_kᵀV = I (Prop. 2, eq. 21);
//   reduced models W_kᵀA_kV, W_kᵀB_k, C_kV, D_k (eq. 22).
// Unstable or marginal modes (rigid-body poles) have no Gramians: each point is split additively into
// stable and unstable parts (stable_split.h); the unstable invariant subspaces take the first columns
// of V (SVD of their stacked bases) and enter the test-space factor with weight `unstable_weight`·‖L_o‖,
// so that for a single point the projection is exactly "keep G_u, balance and truncate G_s".
// For one grid point the method is square-root balanced truncation (Prop. 1).
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "core/progress.h"
#include "lpv/lpv_model.h"
#include "mor/stable_split.h"
#include "mor/state_space.h"

namespace snaprom {

struct ObliqueProjectionOptions {
  // Reduced order n_z (including the kept unstable/marginal modes); 0: choose by `epsilon`.
  Eigen::Index order = 0;
  // Without `order`: the smallest r with trace(Σ₂²) = Σ_{i>r} σ_i² < epsilon at every point (seed 002
  // Sec. III-D), relative to trace(Σ²) when `relative_epsilon`.
  double epsilon = 1e-6;
  bool relative_epsilon = true;
  // Weight the per-point bases by their Hankel singular values (eq. 25).
  bool hsv_weighting = true;
  // Butterworth input / output weights (eq. 8): order 0 = no weight.
  int input_filter_order = 0;
  double input_filter_cutoff = 100.0;  // rad/s
  int output_filter_order = 0;
  double output_filter_cutoff = 100.0;  // rad/s
  // Relative weight of the unstable left invariant subspace in the test-space factor.
  double unstable_weight = 1e3;
  StableSplitOptions split;
  // Frozen-point reduced models with max Re λ ≥ −stability_margin (continuous) or |λ| ≥ 1 − margin
  // count as unstable in the report.
  double stability_margin = 1e-8;
  void validate() const;
};

// Optional user-supplied Gramian factors per point (e.g. empirical impulse/adjoint snapshots,
// seed 002 eq. 7): W_c ≈ L_c L_cᵀ, W_o ≈ L_o L_oᵀ, n_x rows each. No stable/unstable split is done.
struct ObliqueGramianFactors {
  std::vector<Eigen::MatrixXd> Lc, Lo;
};

struct ObliquePointReport {
  Eigen::VectorXd hsv;               // Hankel singular values of the stable part
  Eigen::Index n_unstable_full = 0;  // unstable/marginal modes of the full model (kept)
  Eigen::Index order_needed = 0;     // stable order meeting epsilon at this point
  double tail_energy = 0;            // trace(Σ₂²) for the chosen stable order
  double bt_error_bound = 0;         // 2 Σ_{i>r} σ_i (valid for the single-point BT)
  double max_real_reduced = 0;       // max Re λ (continuous) or max |λ| (discrete) of the reduced model
  double max_real_full = 0;
  Eigen::VectorXcd poles_full;  // eigenvalues of the full model (the reports reuse them)
  Eigen::Index n_unstable_reduced = 0;
  double lyapunov_residual = 0;  // worst relative residual of the two Lyapunov equations
};

struct ObliqueProjectionResult {
  LpvModel reduced;                // method "oblique_projection", V = fixed basis, W per point
  Eigen::MatrixXd V;               // n_x × n_z
  std::vector<Eigen::MatrixXd> W;  // per point, W_kᵀ V = I
  Eigen::Index order = 0, n_unstable = 0;
  std::string order_reason;
  Eigen::VectorXd basis_singular_values;  // of the stacked per-point bases (Prop. 3)
  std::vector<ObliquePointReport> points;
  double max_biorthogonality_error = 0;
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

// `points` in grid order, same sizes and dt (0 = continuous). Throws InputError for bad sizes/options.
// Progress reports ("Gramians", done, n_g) count the points whose Gramian factors are done.
ObliqueProjectionResult obliqueProjection(const std::vector<StateSpace>& points, const Grid& grid,
                                          const ObliqueProjectionOptions& options = {},
                                          const ObliqueGramianFactors* factors = nullptr,
                                          const Progress& progress = {});

// Square-root balanced truncation of one LTI system (the one-point case), convenience wrapper.
ObliqueProjectionResult balancedTruncation(const StateSpace& g, const ObliqueProjectionOptions& options = {});

}  // namespace snaprom
