#pragma once
// System norms and distances for model-based reduction (docs/design.md §10):
//  * H2 from the controllability Gramian, ‖G‖²₂ = tr(C X Cᵀ) (+ tr(DDᵀ) in discrete time), X from the
//    Lyapunov / Stein equation (linalg/lyapunov.h); L2 for systems without imaginary-axis poles by
//    the additive stable/antistable split (‖G‖²_L2 = ‖G_s‖²₂ + ‖G_u(−s)‖²₂), as SLICOT AB13BD;
//  * H∞ (L∞ for unstable systems) by the level-set iteration on the Hamiltonian matrix of
//    Bruinsma & Steinbuch [Syst. Control Lett. 14 (1990) 287–293] (a refinement of Boyd,
//    Balakrishnan & Kabamba 1989), discrete systems through the norm-preserving bilinear map;
//  * σ-shifted variants ‖G(s + σ)‖ (seed 001 eqs. 7–10), for unstable or marginal modes;
//  * the pointwise ν-gap (chordal distance) per frequency (seed 000 eq. 33). The winding-number
//    condition of Vinnicombe's ν-gap is not checked: the result is the chordal distance only.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "mor/state_space.h"

namespace snaprom {

// ‖G‖_H2. Throws NumericalError unless G is stable; +∞ for continuous systems with D ≠ 0.
double h2Norm(const StateSpace& g);
// ‖G(s + σ)‖_H2 (continuous) or ‖G((1 + σ)z)‖_H2 (discrete); see shifted() in state_space.h.
double h2NormShifted(const StateSpace& g, double sigma);
// L2 norm of a continuous system without imaginary-axis poles (SLICOT AB13BD with JOB = 'L').
double l2Norm(const StateSpace& g);

struct HinfOptions {
  // Relative accuracy of the level-set iteration: the result γ satisfies γ ≤ ‖G‖∞ ≤ (1 + 2 tol) γ.
  double tol = 1e-10;
  // A Hamiltonian eigenvalue is on the imaginary axis when |Re λ| ≤ imag_tol · max(1, |λ|).
  double imag_tol = 1e-8;
  int max_iterations = 50;
  void validate() const;
};

struct HinfResult {
  double value = 0;           // ‖G‖∞ (L∞ when unstable); +∞ with a pole on the stability boundary
  double peak_frequency = 0;  // rad/s (discrete: in [0, π/dt])
  bool stable = true;
  int iterations = 0;
  double upper_bound = 0;  // (1 + 2 tol) value when the iteration certified it
  Warnings warnings;
  std::string summary() const;
};

HinfResult hinfNorm(const StateSpace& g, const HinfOptions& options = {});
HinfResult hinfNormShifted(const StateSpace& g, double sigma, const HinfOptions& options = {});

// Pointwise ν-gap κ(P₁(jω), P₂(jω)) = σ_max((I + P₂P₂*)^{-1/2} (P₁ − P₂) (I + P₁*P₁)^{-1/2}) ∈ [0, 1].
struct NuGapResult {
  Eigen::VectorXd omega, kappa;
  double max = 0, argmax = 0;  // largest κ and its frequency
};
NuGapResult nuGapPerFrequency(const StateSpace& p1, const StateSpace& p2,
                              const Eigen::Ref<const Eigen::VectorXd>& omega);
// The same from responses already evaluated at omega (FrequencyResponse::at), one matrix per frequency.
// Throws InputError when the counts or sizes disagree.
NuGapResult nuGapPerFrequency(const std::vector<Eigen::MatrixXcd>& p1,
                              const std::vector<Eigen::MatrixXcd>& p2,
                              const Eigen::Ref<const Eigen::VectorXd>& omega);
double chordalDistance(const Eigen::Ref<const Eigen::MatrixXcd>& P1,
                       const Eigen::Ref<const Eigen::MatrixXcd>& P2);

}  // namespace snaprom
