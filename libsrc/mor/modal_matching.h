#pragma once
// Oblique-projection-based modal matching for gridded LPV models (seed 000 Sec. 3):
//  1. per grid point A_k = Σ λ_{k,i} v_{k,i} w_{k,i}ᵀ, rank-one projections Π_{k,i} = v_{k,i} w_{k,i}ᵀ;
//  2. metric M_ij = ‖Π_{k,i} Π_{k+1,j} Π_{k,i}‖₁ / ‖Π_{k,i}‖₁ (eq. 23) between the subsets at k and the
//     eigenvalues at k+1. Π_I Π_j Π_I = (V_I a)(W_I b)ᵀ with a = W_Iᵀ v_j, b = V_Iᵀ w_j is rank one and
//     ‖p qᵀ‖₁ = ‖p‖₁ ‖q‖_∞, so for a rank-one subset M_ij = |w_iᵀ v_j| |w_jᵀ v_i| exactly; all of them come
//     from the two n × n products W_kᵀ V_{k+1} and V_kᵀ W_{k+1}. Only merged subsets (rank r > 1) need
//     ‖V_I W_Iᵀ‖₁ once per point; nothing n × n is formed for rank-one terms;
//  3. classification with tolerance tol (eq. 24/25): |M − 1| < tol paired, M < tol unpaired, else
//     special; subsets and eigenvalues linked by non-unpaired entries form connected groups, and a group
//     with more than one subset is merged into one (repeated roots, crossings, complex–real
//     transitions; Sec. 3.2, eq. 26); afterwards subsets holding complex-conjugate trajectories merge;
//  4. kept subsets by natural-frequency band or list; Π_r = Σ kept Π (eq. 27), V_0 from the SVD of Π_r
//     at a reference point (eq. 31), V_r = Π_r V_0, W_r = Π_rᵀ V_r (V_rᵀ V_r)⁻¹ (eq. 29), so W_rᵀ V_r = I;
//     optional modal residualization of the truncated subsets (eq. 32).
// Frozen-point models are A_r = W_rᵀ A V_r etc. (the rate term −W_rᵀ V̇_r of eq. 5 is not modelled).
#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/lpv_model.h"
#include "mor/modal_decomposition.h"
#include "mor/state_space.h"

namespace snaprom {

struct ModalMatchingOptions {
  // Decision tolerance of eq. (24) (seed 000 Sec. 4 uses 0.1).
  double tol = 0.1;
  // Eigenvalues closer than repeat_tol · max(1, |λ|) at one point are repeated roots: their eigenvectors
  // are not unique (eq. 13), so their subsets are merged regardless of the metric.
  double repeat_tol = 1e-8;
  // Kept subsets: those whose mean natural frequency |λ| over the grid lies in [band_low, band_high]
  // rad/s, unless `keep` lists subset indices explicitly.
  double band_low = 0.0;
  double band_high = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Index> keep;
  // Grid point whose Π_r defines V_0 (eq. 31); −1: the middle point.
  Eigen::Index reference_point = -1;
  // Modal residualization of the truncated subsets (eq. 32): keeps their static contribution.
  bool residualize = false;
  // Compute only the matching (no reduced model), e.g. to inspect the subsets first.
  bool match_only = false;
  ModalDecompositionOptions modal;
  void validate() const;
};

enum class SubsetKind { single, conjugate_pair, special };
const char* toString(SubsetKind k);

struct MatchedSubset {
  // members[k]: eigenvalue indices (into decompositions[k]) of this subset at grid point k.
  std::vector<std::vector<Eigen::Index>> members;
  SubsetKind kind = SubsetKind::single;
  // For special subsets: the events, "+"-separated in order of detection: "repeated", "crossing",
  // "complex_real" (e.g. "crossing+complex_real": merged near the exceptional point, then turned real).
  std::string reason;
  Eigen::Index rank = 0;        // number of eigenvalues (constant over the grid when consistent)
  double mean_frequency = 0.0;  // mean |λ| over members and grid points [rad/s]
  bool kept = false;
  Eigen::VectorXcd eigenvaluesAt(const std::vector<ModalDecomposition>& md, std::size_t k) const;
};

struct ModalMatchingResult {
  std::vector<ModalDecomposition> decompositions;  // one per grid point
  std::vector<MatchedSubset> subsets;
  // Metric of eq. (23) per step k → k+1: rows = subsets at k (in the order they had then), columns =
  // eigenvalues at k+1.
  std::vector<Eigen::MatrixXd> metrics;
  // Steps k (k → k+1) where "most" metric entries fall outside the tolerance (warning coarse_grid) or a
  // group changes rank (rank_change): seed 000 Sec. 3.4 step 2 says refine the grid there and restart.
  std::vector<Eigen::Index> coarse_steps;
  Eigen::Index merges = 0;                 // special merges performed (not counting conjugate pairs)
  bool consistent = true;                  // every subset has the same rank at every point
  std::vector<Eigen::MatrixXd> Vr, Wr;     // per point, n_x × n_r, W_rᵀ V_r = I
  LpvModel reduced;                        // method "modal_matching" (empty with match_only)
  double max_biorthogonality_error = 0.0;  // max_k ‖W_rᵀV_r − I‖_max
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

// `points` are the frozen models at the grid points (same n_x, n_u, n_y, dt), in grid order.
ModalMatchingResult modalMatching(const std::vector<StateSpace>& points, const Grid& grid,
                                  const ModalMatchingOptions& options = {});

// The same matching on given decompositions: n pairs (λ, v, w) per point with Wᵀ V = I, not necessarily
// eigenpairs of A_k, e.g. the balancing ones of seed 000 Remark 3 (mor/balanced_matching.h); the
// reduced model is still W_rᵀ A_k V_r etc. of `points`. Throws InputError when a decomposition does not fit
// its point.
ModalMatchingResult modalMatching(const std::vector<StateSpace>& points, const Grid& grid,
                                  const ModalMatchingOptions& options,
                                  std::vector<ModalDecomposition> decompositions);

// Seed 000 Sec. 3.4 step 2: where the metric says two neighbouring points do not match (coarse_steps),
// the grid is refined and the matching restarted. Midpoints of the flagged steps are inserted (1-D
// grids only), their models taken from `model_at`, until no step is flagged or a limit is reached.
struct GridRefinementOptions {
  // Rounds of midpoint insertion; each round halves the flagged steps.
  int max_rounds = 4;
  // Bound on the refined grid's size (a flagged step that would exceed it stops the refinement).
  Eigen::Index max_points = 200;
  void validate() const;
};

// The frozen model at a parameter value (same n_x, n_u, n_y, dt and state coordinates as the grid's).
using ModelAtParameter = std::function<StateSpace(const Eigen::VectorXd& rho)>;

struct RefinedModalMatching {
  ModalMatchingResult matching;    // on the refined grid
  Grid grid;                       // the refined grid
  std::vector<StateSpace> points;  // its models
  std::vector<double> added;       // inserted parameter values, in order of insertion
  int rounds = 0;                  // rounds that inserted points
  bool converged = true;           // no step flagged on the final grid
  std::string summary() const;
};

RefinedModalMatching modalMatchingWithRefinement(const std::vector<StateSpace>& points, const Grid& grid,
                                                 const ModelAtParameter& model_at,
                                                 const ModalMatchingOptions& options = {},
                                                 const GridRefinementOptions& refinement = {});

// The matching metric of step 2 for rank-one subsets: M_ij = |w_{k,i}ᵀ v_{k+1,j}| |w_{k+1,j}ᵀ v_{k,i}|.
Eigen::MatrixXd rankOneMatchingMetric(const ModalDecomposition& k, const ModalDecomposition& k1);

}  // namespace snaprom
