#pragma once
// Gramian factors of a known linear model (docs/design.md §4.5) and of an IOROM model identified at one grid
// point (docs/design.md §4.4, what the seed authors' code does when only training runs exist).
#include <Eigen/Dense>
#include <string>

#include "core/snapshot_set.h"
#include "gramian/gramian_factors.h"

namespace snaprom {

struct ModelGramianOptions {
  // true: discrete time, Stein equations W_c = A W_c Aᵀ + B̂B̂ᵀ, W_o = Aᵀ W_o A + CᵀC;
  // false: continuous time, A W_c + W_c Aᵀ + BBᵀ = 0, Aᵀ W_o + W_o A + CᵀC = 0.
  bool discrete = true;
  // Discrete algebraic form with R (x_{k+1} = A x + B u + R u⁺): W_c = RRᵀ + Stein(A, (AR+B)(AR+B)ᵀ),
  // the Gramian of the impulse response [R, AR+B, A(AR+B), …] (see impulse_gramian.h). Ignored
  // when R is empty.
  bool include_R = true;
  // Eigenvalues of the Gramian below factor_rtol · λ_max are dropped from the factor.
  double factor_rtol = 1e-13;
  // λ_min / λ_max below −negative_tolerance: the solution is not positive semidefinite (warning
  // "not_psd"; happens for unstable A or round-off on nearly singular equations).
  double negative_tolerance = 1e-8;
  GramianCheckOptions check;
  void validate() const;
};

// Factors of the Gramians of (A, B, C) (and R for the algebraic discrete form). Throws InputError on
// size mismatch, NumericalError when the equation is singular or A is unstable (ρ(A) ≥ 1 discrete,
// max Re λ ≥ 0 continuous: the infinite-horizon Gramians do not exist).
GramianFactors gramianFactorsFromModel(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       const Eigen::Ref<const Eigen::MatrixXd>& C,
                                       const Eigen::Ref<const Eigen::MatrixXd>& R = Eigen::MatrixXd(),
                                       const ModelGramianOptions& options = {},
                                       const std::string& what = "model");

struct IdentifiedGramianOptions {
  // Order r_g of the identified model. Authors: 40. 0 selects max(n_z + 10, 40) given `nz_hint`.
  int order = 40;
  int nz_hint = 0;
  // Regress with U1 (the L and P terms) as the authors do; `include_L_in_gramian` = false leaves
  // the L term out of the Gramians (authors' code: gram(ss(F, G, H, D))).
  bool algebraic = true;
  bool include_L_in_gramian = false;
  // pinv tolerance for the regression (< 0: MATLAB pinv default).
  double regression_rtol = -1.0;
  ModelGramianOptions model;
  void validate() const;
};

// IOROM at one grid point: Q = first r_g POD modes of that point's X0, [F G L; H D P] =
// [QᵀX1; Y0][QᵀX0; U0; U1]⁺ (seed 003 eq. (21) at one point), Stein equations of (F, G, H) in r_g
// dimensions, factors lifted: L_c = Q L_c,r, L_o = Q L_o,r. Throws InputError when r_g exceeds the
// rank of X0; NumericalError when the identified F is unstable (no Gramian).
GramianFactors gramianFactorsFromIdentifiedModel(const SnapshotSet& snapshots,
                                                 const IdentifiedGramianOptions& options = {},
                                                 const std::string& what = "point");

// The same identified model from data already projected on an orthonormal basis Q (r_g columns):
// Z0 = QᵀX0, Z1 = QᵀX1 (r_g × n_p); U0, U1, Y0 come from `snapshots`, whose X0 / X1 are not used
// (the out-of-core fits pass sets without states, rom/out_of_core.h). The factors are returned in
// the r_g coordinates (L_c,r, L_o,r; lift with Q). The HSVs equal those of the lifted factors.
GramianFactors gramianFactorsFromProjectedData(const Eigen::Ref<const Eigen::MatrixXd>& Z0,
                                               const Eigen::Ref<const Eigen::MatrixXd>& Z1,
                                               const SnapshotSet& snapshots,
                                               const IdentifiedGramianOptions& options = {},
                                               const std::string& what = "point");

}  // namespace snaprom
