#pragma once
// A local model of an LPV reduced model at a frozen parameter ρ in the standard state-space form that
// scipy.signal.dlti, python-control's ss(A, B, C, D, dt) and MATLAB's ss() take. The local model is
// seed 003 eq. (20) at constant ρ (lpv/local_model.h), in deviations ũ = u − ū(ρ), ỹ = y − ȳ(ρ):
//   z_{k+1} = F z_k + G ũ_k + L ũ_{k+1},   ỹ_k = H z_k + D ũ_k + P ũ_{k+1}.
// The change of state ξ_k = z_k − L ũ_k removes L exactly:
//   ξ_{k+1} = F ξ_k + (G + F L) ũ_k,       ỹ_k = H ξ_k + (D + H L) ũ_k + P ũ_{k+1},
// so A = F, B = G + F L, C = H, D' = D + H L (variant `standard`). The P ũ_{k+1} term is a direct
// feed-through of the NEXT input: the transfer function is C(qI − A)⁻¹B + D' + P q (q the forward
// shift), i.e. the Markov parameters are h_{−1} = P (non-causal), h_0 = D', h_k = C A^{k−1} B. No
// proper (causal) realisation has the term, so `standard` drops it: that changes h_{−1} only, and the
// output error is exactly −P ũ_{k+1} at every sample (frequency response error P e^{jωΔt}, of gain
// σ_max(P) at every frequency). It is reported as `p_norm` with the warning "p_dropped".
// Variant `advanced_input` is exact: with the one-step-advanced input v_k = ũ_{k+1} (v_T = ũ_T, the
// simulator holds the last input) and state ζ_k = [ξ_k; ũ_k] (n_z + n_u),
//   ζ_{k+1} = [F, G + F L; 0, 0] ζ_k + [0; I] v_k,   ỹ_k = [H, D + H L] ζ_k + P v_k.
// Initial states: ξ_0 = z_0 − L ũ_0 (standard), ζ_0 = [z_0 − L ũ_0; ũ_0] (advanced_input).
// Continuous-time models (dt = 0) have no L, P: (A, B, C, D) = (F, G, H, D) in both variants.
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/local_model.h"
#include "lpv/lpv_model.h"

namespace snaprom {

enum class StandardFormVariant { standard, advanced_input };
const char* toString(StandardFormVariant v);
StandardFormVariant standardFormVariantFromString(const std::string& s);  // standard|advanced_input

struct StandardFormOptions {
  // standard: n_z states, P dropped (exact when P = 0); advanced_input: n_z + n_u states, exact, input
  // advanced by one sample.
  StandardFormVariant variant = StandardFormVariant::standard;
  // Out-of-grid policy for ρ; `model` (default) uses LpvModel::out_of_grid.
  enum class Policy { model, error, clamp, extrapolate } out_of_grid = Policy::model;
  void validate() const {}
};

struct StandardFormResult {
  StandardFormVariant variant = StandardFormVariant::standard;
  Eigen::MatrixXd A, B, C, D;
  double dt = 0.0;             // 0: continuous time
  Eigen::VectorXd rho;         // where the model was frozen
  Eigen::MatrixXd L, P;        // the local model's algebraic terms (empty when it has none)
  Eigen::VectorXd ubar, ybar;  // operating point: u = ū + ũ, y = ȳ + ỹ
  double p_norm = 0.0;         // σ_max(P): gain of the dropped term (standard variant)
  bool exact = true;           // false when `standard` dropped a nonzero P
  bool outside = false;        // ρ was outside the grid (clamped or extrapolated)
  Warnings warnings;

  // Initial state of this realisation for the model's reduced state z_0 and the first input deviation
  // ũ_0 = u_0 − ū (see the header comment). Throws InputError on size mismatch.
  Eigen::VectorXd initialState(const Eigen::Ref<const Eigen::VectorXd>& z0,
                               const Eigen::Ref<const Eigen::VectorXd>& ut0) const;
  std::string summary() const;
};

// Standard form of one local model (dt = 0: continuous time).
StandardFormResult standardForm(const LocalModel& model, double dt, const StandardFormOptions& options = {});
// Standard form of the LPV model interpolated at ρ (n_rho entries). Throws InputError for ρ outside the
// grid under policy error, or when the model is a dmdc/admdc bank and ρ is not a grid point (the
// bank's members share no state and must not be interpolated; at a grid point the member is used).
StandardFormResult standardForm(const LpvModel& model, const Eigen::Ref<const Eigen::VectorXd>& rho,
                                const StandardFormOptions& options = {});

}  // namespace snaprom
