#pragma once
// Simulation of a gridded LPV reduced model along a parameter trajectory, seed 003 eq. (20):
//   z_{k+1} = F(ρ_k) z_k + G(ρ_k) ũ_k + L(ρ_k) ũ_{k+1} + (z̄(ρ_k) − z̄(ρ_{k+1})),
//   y_k     = ȳ(ρ_k) + H(ρ_k) z_k + D(ρ_k) ũ_k + P(ρ_k) ũ_{k+1},
// with matrices and trims interpolated at ρ_k (lpv/interpolation.h). Step k is the frozen model at
// ρ_k, so both input deviations of step k are taken w.r.t. ū(ρ_k): ũ_k = u_k − ū(ρ_k) and
// ũ_{k+1} = u_{k+1} − ū(ρ_k); the z̄ difference moves the state to the trim of ρ_{k+1}. At the
// last sample k = T the input is held (u_{T+1} := u_T). Lifting x̂_k = x̄(ρ_k) + V z_k (docs/design.md §6).
// The model holds parameters only; the initial state is passed in and the trajectory returned.
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/lpv_model.h"

namespace snaprom {

struct LpvSimulationOptions {
  // Also return the lifted high-order states x̂ = x̄(ρ) + V z (needs a basis V; without stored
  // x̄ the deviation V z is returned and a warning is recorded).
  bool lift_states = false;
  // Out-of-grid policy for this run; `model` (default) uses LpvModel::out_of_grid.
  enum class Policy { model, error, clamp, extrapolate } out_of_grid = Policy::model;

  void validate() const {}
};

struct LpvSimulationResult {
  Eigen::MatrixXd y;  // n_y × (T+1)
  Eigen::MatrixXd z;  // n_z × (T+1) reduced (deviation) states, z.col(0) = z_0
  Eigen::MatrixXd x;  // n_x × (T+1) lifted states when requested (else empty)
  Eigen::Index steps = 0;
  Eigen::Index outside_samples = 0;  // samples with ρ_k outside the grid (clamped/extrapolated)
  double seconds_per_step = 0.0;     // wall time of the time loop / (T+1)
  Warnings warnings;
  Timings timings;

  std::string summary() const;
};

// Simulates along rho (n_rho × (T+1)) with inputs u (n_u × (T+1)) from reduced state z0 (n_z).
// Throws InputError on size mismatches, non-finite inputs, or ρ outside the grid with policy error.
LpvSimulationResult simulate(const LpvModel& model, const Eigen::Ref<const Eigen::MatrixXd>& rho,
                             const Eigen::Ref<const Eigen::MatrixXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& z0,
                             const LpvSimulationOptions& options = {});

// Frozen-parameter simulation (LTI at the interpolated model of rho, n_rho entries).
LpvSimulationResult simulateFrozen(const LpvModel& model, const Eigen::Ref<const Eigen::VectorXd>& rho,
                                   const Eigen::Ref<const Eigen::MatrixXd>& u,
                                   const Eigen::Ref<const Eigen::VectorXd>& z0,
                                   const LpvSimulationOptions& options = {});

// Initial reduced state from a high-order state x0 at rho0: z_0 = W(ρ_0)ᵀ(x_0 − x̄(ρ_0)) when the
// points store test spaces W (BMD, W interpolated entry-wise), else the least-squares coordinates
// V⁺(x_0 − x̄(ρ_0)) (= Vᵀ(…) for an orthonormal V, IOROM's Q). Without W and V it throws
// InputError (use a zero z0). x̄ is taken as 0 when the points do not store it.
Eigen::VectorXd initialReducedState(const LpvModel& model, const Eigen::Ref<const Eigen::VectorXd>& rho0,
                                    const Eigen::Ref<const Eigen::VectorXd>& x0);

}  // namespace snaprom
