#pragma once
// Eigen-decomposition of one state matrix, A = Σ λ_i v_i w_iᵀ with w_iᵀ v_j = δ_ij (seed 000 eq. 8),
// its grouping into real modes (a real eigenvalue or a complex-conjugate pair) and the real modal
// canonical form with 2 × 2 blocks [a b; −b a] for λ = a ± jb (seed 001 eq. 3). Also the modal
// (pole–residue) H2 inner products used by modal alignment, AGSSD and CMCA: with c_a = C v_a and
// b_a = w_aᵀ B, G(s) = D + Σ_a c_a b_aᵀ / (s − λ_a), and
//   ‖G‖²_H2 = −Σ_ab (c_aᴴc_b)(b_aᴴb_b) / (λ̄_a + λ_b)                 (continuous, D = 0)
//   ‖G‖²_H2 = ‖D‖²_F + Σ_ab (c_aᴴc_b)(b_aᴴb_b) / (1 − λ̄_a λ_b)       (discrete),
// exact for diagonalizable A (the Lyapunov solution in modal coordinates is P_ab = −b_a b_bᴴ/(λ_a + λ̄_b)).
#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "core/diagnostics.h"
#include "mor/state_space.h"

namespace snaprom {

// Dense nonsymmetric eigensolver: LAPACK dgeev (Hessenberg QR with eigenvectors by back substitution
// in BLAS-3 blocked form) when the build has LAPACKE, else Eigen's EigenSolver; both give unit-2-norm
// right eigenvectors, and the decomposition (λ, Π_i = v_i w_iᵀ) is the same up to rounding.
enum class EigenBackend { automatic, lapack, eigen };
bool lapackEigenAvailable();

struct ModalDecompositionOptions {
  EigenBackend backend = EigenBackend::automatic;  // automatic: LAPACK when available
  // An eigenvalue is real when |Im λ| ≤ real_tol · max(1, |λ|).
  double real_tol = 1e-12;
  // Warning "ill_conditioned_eigenvectors" when cond₁(V) = ‖V‖₁‖V⁻¹‖₁ exceeds this (defective or nearly
  // defective A).
  double cond_warning = 1e10;
  void validate() const;
};

// One real mode: a real eigenvalue (second = −1) or a conjugate pair (first has Im λ > 0).
struct Mode {
  Eigen::Index first = -1, second = -1;
  std::complex<double> lambda;  // Im λ ≥ 0
  bool isPair() const { return second >= 0; }
  Eigen::Index size() const { return isPair() ? 2 : 1; }
  double naturalFrequency() const { return std::abs(lambda); }
  double damping() const { return std::abs(lambda) > 0 ? -lambda.real() / std::abs(lambda) : 0.0; }
};

struct ModalDecomposition {
  Eigen::VectorXcd lambda;              // n eigenvalues
  Eigen::MatrixXcd V;                   // right eigenvectors, unit 2-norm columns
  Eigen::MatrixXcd W;                   // left eigenvectors, Wᵀ V = I
  std::vector<Eigen::Index> conjugate;  // index of the conjugate partner (itself for real λ)
  std::vector<Mode> modes;              // sorted by natural frequency, then by Re λ
  double cond_V = 1.0;                  // 1-norm condition number ‖V‖₁‖V⁻¹‖₁
  double biorthogonality_error = 0.0;   // ‖Wᵀ V − I‖_max
  Warnings warnings;
};

ModalDecomposition modalDecomposition(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const ModalDecompositionOptions& options = {});

// One decomposition per grid point. The LAPACK backend runs the points one after the other (OpenBLAS
// threads each dgeev; an OpenMP loop over the points on top oversubscribed the cores: 18.6 s instead of
// 10.3 s for 16 points of n = 600 on 2 cores); the Eigen backend runs the points in parallel.
std::vector<ModalDecomposition> modalDecompositions(const std::vector<StateSpace>& points,
                                                    const ModalDecompositionOptions& options = {});

// Real modal canonical form: T = [v | Re v, Im v | …] (mode order of `modes`), T⁻¹ rows
// [wᵀ | 2 Re wᵀ; −2 Im wᵀ | …]; A_m = T⁻¹AT block diagonal, B_m = T⁻¹B, C_m = CT.
struct RealModalForm {
  Eigen::MatrixXd T, Tinv;
  StateSpace system;                 // (A_m, B_m, C_m, D)
  std::vector<Eigen::Index> offset;  // first state of mode j
  std::vector<Mode> modes;
};
RealModalForm realModalForm(const StateSpace& g, const ModalDecomposition& md);
// Real basis (n × size) and test basis (n × size, Wᵀ V = I) of one mode.
void modeBases(const ModalDecomposition& md, const Mode& mode, Eigen::MatrixXd& Vm, Eigen::MatrixXd& Wm);

// Pole–residue form of (part of) a system: G(s) = Σ_a c_a b_aᵀ/(s − λ_a) (+ D).
struct PoleResidue {
  Eigen::VectorXcd lambda;  // k poles
  Eigen::MatrixXcd c;       // n_y × k, c_a = C v_a
  Eigen::MatrixXcd b;       // k × n_u, b_a = w_aᵀ B
  Eigen::MatrixXd D;        // n_y × n_u (may be zero)
  double dt = 0.0;
};
// The poles of `indices` (all poles when empty) of g, with D included only when with_d.
PoleResidue poleResidue(const StateSpace& g, const ModalDecomposition& md,
                        const std::vector<Eigen::Index>& indices = {}, bool with_d = true);
PoleResidue poleResidueOfMode(const StateSpace& g, const ModalDecomposition& md, const Mode& mode);
// σ-shift (see shifted() in state_space.h): λ − σ (continuous), λ/(1+σ), b/(1+σ) (discrete).
PoleResidue shifted(const PoleResidue& p, double sigma);
// p₁ − p₂ as one pole–residue system.
PoleResidue difference(const PoleResidue& p1, const PoleResidue& p2);
// Exact H2 norm from the formulas above; +∞ when a pole is not stable or (continuous) D ≠ 0.
double h2Norm(const PoleResidue& p);
// Band-limited H2 norm of a stable continuous system including D, finite also for D ≠ 0:
// ‖G‖²_{H2,W} = (1/2π) ∫_{−W}^{W} ‖G(jω)‖²_F dω (Gawronski's frequency-limited Gramians), in closed form
// from the pole–residue terms (partial fractions and complex logarithms; → h2Norm as W → ∞ for D = 0).
// +∞ when a pole is not stable; throws InputError for discrete systems or W ≤ 0.
double h2NormBandLimited(const PoleResidue& p, double band);
double h2NormBandLimited(const StateSpace& g, double band);  // via the eigendecomposition of A
// Per-pole modal cost contributions v_a = Re Σ_b P_ab (c_bᴴ c_a) with P the modal controllability
// Gramian (seed 001 eq. 19 in complex modal coordinates; Σ_a v_a = ‖G‖²_H2 without D).
Eigen::VectorXd modalCosts(const PoleResidue& p);
// Realization (A, B, C, D) of a pole–residue system with real matrices when the pole set is closed
// under conjugation (used to evaluate H∞ distances).
StateSpace toStateSpace(const PoleResidue& p);

}  // namespace snaprom
