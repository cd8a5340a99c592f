#pragma once
// Dense Lyapunov and Stein equations (docs/design.md §3) by the Bartels–Stewart method on a real Schur form
// [Bartels & Stewart, CACM 15 (1972) 820–826]: A = U T Uᵀ, T quasi-upper-triangular (1×1 and 2×2
// blocks), the transformed equation is solved block column by block column, X = U Y Uᵀ.
//   continuous:  A X + X Aᵀ + Q = 0      (unique iff λ_i + λ_j ≠ 0)
//   discrete:    A X Aᵀ − X + Q = 0      (Stein; unique iff λ_i λ_j ≠ 1)
// For the observability form Aᵀ X + X A + Q = 0 pass A.transpose(). Cost O(n³) (the Schur form
// dominates); intended for dense n up to a few thousand. Results are residual-checked.
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"

namespace snaprom {

struct LyapunovOptions {
  // Throw NumericalError unless A is stable (continuous: every Re λ < 0; discrete: every |λ| < 1).
  // Gramians need stability; switch off to solve any equation with a unique solution (then only a
  // singular Schur solve, λ_i + λ_j ≈ 0 or λ_i λ_j ≈ 1, throws).
  bool require_stable = true;
  // Symmetrize the solution, X ← (X + Xᵀ)/2 (Q is symmetric in all uses here; a non-symmetric Q
  // gives a warning and is solved as given when false).
  bool symmetrize = true;
  // A warning "large_residual" is added when relative_residual exceeds this.
  double residual_warning = 1e-8;
  // Throws OptionError naming field, value and rule.
  void validate() const;
};

struct LyapunovResult {
  Eigen::MatrixXd X;
  // ‖R‖_F / ‖Q‖_F with R = A X + X Aᵀ + Q (continuous) or A X Aᵀ − X + Q (discrete).
  double relative_residual = 0.0;
  // Backward-error style ‖R‖_F / (2‖A‖_F‖X‖_F + ‖Q‖_F) (continuous) or (‖A‖_F²‖X‖_F + ‖X‖_F + ‖Q‖_F).
  double normalized_residual = 0.0;
  // max Re λ(A) (continuous) or max |λ(A)| (discrete): the stability margin of the equation.
  double spectral_abscissa_or_radius = 0.0;
  // Smallest |λ_i + λ_j| (continuous) or |1 − λ_i λ_j| (discrete) met in the block solves: a cheap
  // proxy for the separation; small values mean an ill-conditioned equation.
  double min_block_separation = 0.0;
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

// A X + X Aᵀ + Q = 0. Throws InputError for non-square / mismatched sizes or non-finite entries,
// NumericalError when A is not stable (see LyapunovOptions) or the Schur solve is singular.
Eigen::MatrixXd solveContinuousLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Q);
LyapunovResult solveContinuousLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                       const LyapunovOptions& options);

// A X Aᵀ − X + Q = 0 (Stein). Same errors as above with |λ| < 1 as the stability rule.
Eigen::MatrixXd solveDiscreteLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& Q);
LyapunovResult solveDiscreteLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                     const LyapunovOptions& options);

// A real Schur form A = U T Uᵀ (U orthogonal, T quasi-upper-triangular) computed once and shared by
// several equations with the same A, e.g. the controllability and observability Gramians of one model.
struct RealSchurForm {
  Eigen::MatrixXd T, U;
  // Eigenvalues of A from the diagonal blocks of T, in the order of the blocks.
  Eigen::VectorXcd eigenvalues() const;
};
// Throws InputError for a non-square or non-finite A, NumericalError when the QR algorithm fails.
RealSchurForm realSchurForm(const Eigen::Ref<const Eigen::MatrixXd>& A);

// The same equations on a given Schur form of A (A itself is used for the checks and the residual):
//   transposed = false:  A X + X Aᵀ + Q = 0,  A X Aᵀ − X + Q = 0
//   transposed = true:   Aᵀ X + X A + Q = 0,  Aᵀ X A − X + Q = 0  (observability forms)
// The transposed forms use Aᵀ = (U J)(J Tᵀ J)(U J)ᵀ with J the flip (J Tᵀ J is quasi-upper-triangular),
// so no second Schur form is needed. Same errors as above; InputError when the sizes disagree.
LyapunovResult solveContinuousLyapunov(const RealSchurForm& schur, const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& Q, bool transposed,
                                       const LyapunovOptions& options);
LyapunovResult solveDiscreteLyapunov(const RealSchurForm& schur, const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Q, bool transposed,
                                     const LyapunovOptions& options);

// The same with a low-rank right-hand side Q = F Fᵀ (F n × m, e.g. B or Cᵀ): the transformed
// right-hand side is (Uᵀ F)(Uᵀ F)ᵀ, O(n²m) instead of the O(n³) of Uᵀ Q U. InputError when F has the
// wrong number of rows or non-finite entries; otherwise as above.
LyapunovResult solveContinuousLyapunovFactored(const RealSchurForm& schur,
                                               const Eigen::Ref<const Eigen::MatrixXd>& A,
                                               const Eigen::Ref<const Eigen::MatrixXd>& F, bool transposed,
                                               const LyapunovOptions& options);
LyapunovResult solveDiscreteLyapunovFactored(const RealSchurForm& schur,
                                             const Eigen::Ref<const Eigen::MatrixXd>& A,
                                             const Eigen::Ref<const Eigen::MatrixXd>& F, bool transposed,
                                             const LyapunovOptions& options);

struct PsdFactorResult {
  Eigen::MatrixXd L;            // n × r, columns ordered by decreasing eigenvalue, X ≈ L Lᵀ
  Eigen::VectorXd eigenvalues;  // all eigenvalues of (X + Xᵀ)/2, decreasing
  Eigen::Index dropped = 0;     // eigenvalues ≤ rel_tol · λ_max (negative or tiny)
  double most_negative = 0.0;   // min(0, λ_min); a warning when |λ_min| > 1e-8 · λ_max
  Warnings warnings;
};

// Factor L (n × r) with X ≈ L Lᵀ from the eigen-decomposition of the symmetric part of X; eigenvalues
// ≤ rel_tol · λ_max are dropped (round-off makes computed Gramians slightly indefinite). X = 0 gives
// an n × 0 factor. Throws InputError for a non-square X or rel_tol outside [0, 1).
Eigen::MatrixXd psdFactor(const Eigen::Ref<const Eigen::MatrixXd>& X, double rel_tol = 1e-14);
PsdFactorResult psdFactorDetailed(const Eigen::Ref<const Eigen::MatrixXd>& X, double rel_tol = 1e-14);

}  // namespace snaprom
