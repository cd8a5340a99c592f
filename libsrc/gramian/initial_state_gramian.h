#pragma once
// Empirical observability factor from unforced initial-state perturbation runs (Lall, Marsden,
// Glavaški 2002; docs/design.md §4.3; seed 003 Sec. 3.3): runs from x̄ ± c·d_l along directions
// T_d = [d_1 … d_p] (identity columns, or — to scale — a POD basis of the training data), outputs
// Y_l = [y_0 − ȳ … y_T − ȳ]; Ψ = [vec(Y_1) … vec(Y_p)], L_o = T_d Ψᵀ / c (n_x × n_y(T+1)).
// For a linear system y_k = C A^k x_0 this gives W_o = T_d T_dᵀ O ᵀO T_d T_dᵀ with O the
// observability matrix: exact when the directions span the state space (or the relevant part).
// With ± runs Y_l = (Y_l⁺ − Y_l⁻)/2 cancels even-order nonlinear terms.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/trajectory.h"
#include "gramian/gramian_factors.h"

namespace snaprom {

struct InitialStateGramianOptions {
  // Columns are multiplied by sqrt(sample_weight) (Δt for a continuous-time approximation).
  double sample_weight = 1.0;
  GramianCheckOptions check;
  void validate() const;
};

// `runs`: role initial_state, channel = direction index l (0..p−1), amplitude = ±c (signed).
// `directions` = T_d (n_x × p, columns of unit norm; checked). `ybar` = output trim (empty = zero).
// Throws InputError for a direction without a run, more than one run of the same sign per
// direction, runs of different lengths, non-unit directions, NaN/Inf.
GramianFactorPart observabilityFromInitialStateRuns(const std::vector<const Trajectory*>& runs,
                                                    const Eigen::Ref<const Eigen::MatrixXd>& directions,
                                                    const Eigen::Ref<const Eigen::VectorXd>& ybar,
                                                    const InitialStateGramianOptions& options = {},
                                                    const std::string& what = "initial-state runs");

// POD directions for the perturbations: the first p left singular vectors of the training
// snapshots X0 (n_x × n_s), the scalable choice of docs/design.md §4.3 when n_x is large.
Eigen::MatrixXd podDirections(const Eigen::Ref<const Eigen::MatrixXd>& X0, Eigen::Index p);

}  // namespace snaprom
