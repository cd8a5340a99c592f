#pragma once
// Empirical Gramian factors from sampled impulse responses (docs/design.md §4.1–4.2; seed 002 eqs. (7a, 7b);
// seed 003 Sec. 3.3). Controllability: one run per input channel i, impulse of amplitude a at k = 0
// from trim, L_c = [X^(1) … X^(n_u)] / a with X^(i) = [x_0 − x̄ … x_T − x̄].
// Algebraic form x_{k+1} = A x_k + B u_k + R u_{k+1}: the impulse acts through both R (x_0 = R e_i a)
// and B (x_k = A^{k−1}(A R + B) e_i a for k ≥ 1), so keeping the k = 0 column gives
// W_c = R Rᵀ + Σ_j A^j (AR + B)(AR + B)ᵀ A^{jᵀ} — the same Gramian gramianFactorsFromModel() builds.
// Observability from adjoint runs: p_0 = Cᵀ e_j a, p_{k+1} = Aᵀ p_k stored as the run's `x`,
// L_o = [P^(1) … P^(n_y)] / a.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/trajectory.h"
#include "gramian/gramian_factors.h"

namespace snaprom {

struct ImpulseGramianOptions {
  // Channels 0..expected_channels−1 must all have a run (InputError otherwise); 0 = accept any set.
  int expected_channels = 0;
  // Columns are multiplied by sqrt(sample_weight): 1 for discrete-time Gramians, Δt to approximate
  // the continuous-time integral from samples.
  double sample_weight = 1.0;
  GramianCheckOptions check;
  void validate() const;
};

// L_c from impulse runs (or L_o from adjoint runs): columns (x_k − x̄)/a, k = 0..T, each run scaled
// by 1/sqrt(number of runs of its channel) so ± pairs average. `xbar` is the trim (size n_x; empty
// = zero). Throws InputError naming the run for missing states, zero amplitude, bad channel,
// NaN/Inf or size mismatch. Warns "not_decayed" when ‖x_T − x̄‖ > decay_tolerance · peak.
GramianFactorPart factorFromImpulseRuns(const std::vector<const Trajectory*>& runs,
                                        const Eigen::Ref<const Eigen::VectorXd>& xbar,
                                        const ImpulseGramianOptions& options = {},
                                        const std::string& what = "impulse runs");

// The column scale of every run, sqrt(sample_weight) / (a · sqrt(runs of its channel)), after the
// checks of factorFromImpulseRuns that need no states (channel, amplitude, expected channels); the
// out-of-core BMD (rom/out_of_core.h) streams the states and applies them.
std::vector<double> impulseRunScales(const std::vector<const Trajectory*>& runs,
                                     const ImpulseGramianOptions& options, const std::string& what);

// Decay ratio ‖last column‖ / max ‖column‖ of one run's scaled columns (norms given), recorded in
// `part` with the "not_decayed" warning of factorFromImpulseRuns.
void recordImpulseRunDecay(const Eigen::Ref<const Eigen::VectorXd>& column_norms, const Trajectory& run,
                           const ImpulseGramianOptions& options, const std::string& what,
                           GramianFactorPart& part);

}  // namespace snaprom
