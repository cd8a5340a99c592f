#pragma once
// Modal Alignment Algorithm (seed 001 Sec. 2, Algorithm 1): every grid point in real modal canonical
// form (eq. 3), the modal transfer functions G_j^i(s) = C_j^i (sI − A_j^i)⁻¹ B_j^i (eq. 4) compared
// between neighbouring points by the σ-shifted H2 distance M = ‖G_j^i − G_k^{i+1}‖_{σ−2} (eqs. 8–12;
// or the σ-shifted H∞ distance, eq. 10), and the modes of point i+1 permuted by the optimal assignment
// (Hungarian method) onto those of point i. Modal transfer functions are basis invariant, so the
// distance does not depend on eigenvector scaling; for interpolation the realization of every mode is
// then normalized (‖C_j‖ = ‖B_j‖, the reference entry of b = wᵀB real positive) so that matrix entries
// vary smoothly over the grid.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/lpv_model.h"
#include "mor/modal_decomposition.h"
#include "mor/state_space.h"

namespace snaprom {

enum class ModalDistance { h2, hinf };
const char* toString(ModalDistance d);
ModalDistance modalDistanceFromString(const std::string& s);

struct ModalAlignmentOptions {
  ModalDistance distance = ModalDistance::h2;
  // σ of the shifted norms; negative: automatic, max(0, largest Re λ over the grid) + sigma_margin
  // (continuous) — σ must exceed the largest unstable real part (seed 001 after eq. 7). Discrete: the
  // shift of shifted() in state_space.h with 1 + σ > largest |λ|.
  double sigma = -1.0;
  double sigma_margin = 0.1;
  // Normalize mode realizations for smooth interpolation (see above).
  bool normalize = true;
  ModalDecompositionOptions modal;
  void validate() const;
};

struct ModalAlignmentResult {
  std::vector<ModalDecomposition> decompositions;  // eigenvectors normalized when options.normalize
  // order[i][j]: index into decompositions[i].modes of aligned mode j at point i.
  std::vector<std::vector<Eigen::Index>> order;
  std::vector<Eigen::MatrixXd> costs;  // step i → i+1: aligned modes of i × modes of i+1 (unpermuted)
  std::vector<StateSpace> aligned;     // real modal form per point, modes in aligned order
  std::vector<Eigen::MatrixXd> T;      // x = T x_modal per point
  std::vector<Eigen::Index> offset;    // first modal state of aligned mode j (same at every point)
  double sigma = 0.0;
  double total_cost = 0.0;  // Σ of the assignment costs
  LpvModel model;           // the aligned modal LPV model (method "modal_alignment")
  Warnings warnings;
  Timings timings;
  const Mode& mode(std::size_t i, std::size_t j) const { return decompositions[i].modes[order[i][j]]; }
  std::string summary() const;
};

// Throws InputError when sizes differ or the number/kind of modes changes along the grid (mode veering:
// seed 001 footnote 1 — use modal matching, modal_matching.h, for such grids).
ModalAlignmentResult alignModes(const std::vector<StateSpace>& points, const Grid& grid,
                                const ModalAlignmentOptions& options = {});

// σ for the shifted norms over a set of models (see ModalAlignmentOptions::sigma).
double automaticSigma(const std::vector<ModalDecomposition>& md, double dt, double margin);

// Distance between two pole–residue systems in the chosen σ-shifted norm.
double modalDistance(const PoleResidue& a, const PoleResidue& b, ModalDistance d, double sigma);

}  // namespace snaprom
