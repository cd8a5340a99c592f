#pragma once
// Composite Modal Cost Analysis (seed 001 Sec. 4.1, eqs. 16–22): at every aligned grid point the output
// covariance Y^i = tr(C P Cᵀ) (P the controllability Gramian for the disturbance input, eq. 18) splits
// into modal costs v_j^i (eq. 19, here in complex modal coordinates, exact for diagonalizable A);
// the composite cost M_j = Σ_i v_j^i (eq. 21) ranks the modes (eq. 22). Unstable or marginal modes
// have no Gramian: with `sigma` (or automatically when any mode is unstable) the costs are those of the
// σ-shifted system G(s + σ); such modes are flagged and retained by default (seed 001 after eq. 20).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "mor/modal_alignment.h"

namespace snaprom {

struct CmcaOptions {
  // Shift of the costs; negative: 0 when every mode is stable, else the alignment's σ.
  double sigma = -1.0;
  // Disturbance input matrix (n_x × n_w) per point in the original coordinates with intensity
  // `intensity` (n_w × n_w); empty: the control input B with identity intensity.
  std::vector<Eigen::MatrixXd> disturbance_input;
  Eigen::MatrixXd intensity;
  // Stability margin used to flag modes as unstable/marginal (continuous: Re λ ≥ −margin).
  double margin = 1e-8;
  // Seed 001 Table 2: unshifted costs (σ = 0) of the modal subsystem without the modes that are
  // unstable or marginal at some grid point; those get cost 0 and stay retained (`select`). With
  // false the costs of all modes are σ-shifted when needed (Table 3).
  bool omit_unstable = false;
  void validate() const;
};

struct CmcaResult {
  Eigen::MatrixXd cost;               // p × m, v_j^i (aligned mode j at point i)
  Eigen::VectorXd composite;          // M_j = Σ_i v_j^i
  std::vector<Eigen::Index> ranking;  // aligned mode indices by decreasing |M_j|, unstable modes first
  std::vector<bool> unstable;         // mode j unstable or marginal at some grid point (retain)
  double sigma = 0.0;
  bool omitted_unstable = false;  // Table 2 variant: unstable modes left out of the costs
  Warnings warnings;
  std::string summary() const;
  // The first `count` modes of the ranking (unstable ones always included).
  std::vector<Eigen::Index> select(Eigen::Index count) const;
};

CmcaResult cmca(const ModalAlignmentResult& aligned, const std::vector<StateSpace>& points,
                const CmcaOptions& options = {});

}  // namespace snaprom
