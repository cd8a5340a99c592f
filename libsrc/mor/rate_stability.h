#pragma once
// A-posteriori stability test of a gridded LPV model with bounded parameter rates (seed 002
// Sec. III-C: "an a posteriori stability test, that might also include rate bounds, can be performed
// by solving an LMI feasibility problem", after its ref. [27] and Wu et al. 1996, its ref. [1]).
// Parameter-dependent Lyapunov function V(x, ρ) = xᵀP(ρ)x, P(ρ) = Σ_j f_j(ρ) P_j, with at every grid
// point ρ_k
//   continuous:  A_kᵀP(ρ_k) + P(ρ_k)A_k + Σ_i ρ̇_i ∂P/∂ρ_i(ρ_k) ≺ 0  for ρ̇ at the vertices ±ν_i
//                (the LMI is affine in ρ̇, so the vertices cover |ρ̇_i| ≤ ν_i exactly),
//   discrete:    A_kᵀP(ρ_k + Δ)A_k − P(ρ_k) ≺ 0  for the steps |Δ_i| ≤ ν_i dt that stay in the grid's
//                range (vertices when every f_j is affine, else `step_samples` samples per parameter),
//   and P(ρ_k) ≻ 0. Solved as the SDP  max t  s.t.  I ⪯ P(ρ_k) ⪯ κI,  −L_k(P) ⪰ tI  (CSDP,
// csdp_solver.h): t* > 0 is a certificate, t* < 0 says that no P(ρ) of this basis with condition
// number ≤ κ exists. A certificate is accepted only after its LMIs are re-checked by eigenvalues.
// Like every gridded LPV analysis the LMIs hold at the grid points; on 1-D grids they are also
// evaluated at the midpoints (A interpolated entry-wise) and a violation is a warning.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/lpv_model.h"
#include "mor/csdp_solver.h"

namespace snaprom {

// Scalar basis functions f_j(ρ) of the Lyapunov matrix and their gradients (n_f × n_ρ).
struct LyapunovBasis {
  Eigen::Index size = 0;
  std::function<Eigen::VectorXd(const Eigen::VectorXd& rho)> value;
  std::function<Eigen::MatrixXd(const Eigen::VectorXd& rho)> gradient;
  bool affine = false;  // every f_j affine in ρ: the discrete-time step vertices are exact
  std::vector<std::string> names;
};

// Monomials of total degree ≤ `degree` in ξ_i = (ρ_i − c_i)/h_i, the grid's range mapped to [−1, 1]
// (degree 0: one constant P, quadratic stability, rate independent; 1: P₀ + Σ ξ_i P_i).
LyapunovBasis polynomialLyapunovBasis(const Grid& grid, int degree);

struct RateStabilityOptions {
  // Rate bounds ν_i ≥ 0 in parameter units per second (|ρ̇_i| ≤ ν_i; discrete time: |ρ_{k+1,i} − ρ_{k,i}|
  // ≤ ν_i dt). One value applies to every parameter.
  std::vector<double> rate = {0.0};
  int degree = 1;       // polynomial basis (ignored when `basis` is given)
  LyapunovBasis basis;  // optional own basis (size > 0)
  // Bound κ on the condition number of P(ρ_k): the normalisation I ⪯ P ⪯ κI of the SDP.
  double max_condition = 1e6;
  // Samples of each step Δ_i in [−ν_i dt, ν_i dt] for a non-affine basis in discrete time (≥ 2; the
  // end points are always included).
  int step_samples = 5;
  // t* below −refuse_tolerance (units: P ⪰ I, continuous A scaled to ‖A‖ ≤ 1): no certificate.
  double refuse_tolerance = 1e-7;
  // The re-checked certificate needs −λ_max(L) ≥ verify_tolerance · λ_max(P) (scaled units).
  double verify_tolerance = 1e-10;
  CsdpOptions solver;
  void validate() const;
};

enum class RateStabilityStatus { certified, not_certified, inconclusive, solver_failure };
const char* toString(RateStabilityStatus s);

struct RateStabilityResult {
  RateStabilityStatus status = RateStabilityStatus::solver_failure;
  std::string message;
  Eigen::VectorXd rate;  // ν per parameter [1/s]
  bool continuous = true;
  bool exact_in_rate = true;  // vertices cover the rate set (false: sampled discrete steps)
  std::vector<std::string> basis_names;
  std::vector<Eigen::MatrixXd> P_basis;  // P_j (coefficients of f_j), scaled so that min λ(P(ρ_k)) ≥ 1
  std::vector<Eigen::MatrixXd> P_grid;   // P(ρ_k)
  // Re-checked figures of the returned P: min λ(P(ρ_k)), max λ(L) over grid and vertices, and the
  // margin min(−λ_max(L))/max λ_max(P) — a guaranteed decay of V: V̇ ≤ −margin·V (continuous, 1/s)
  // or V_{k+1} ≤ (1 − margin)V_k (discrete).
  double min_eig_P = NAN, max_eig_L = NAN, margin = NAN;
  Eigen::Index worst_point = -1;  // grid index of max λ(L)
  double solver_objective = NAN;  // t* (scaled units)
  double time_scale = 1.0;        // continuous: A was divided by this (max ‖A_k‖₂) for the SDP
  bool midpoints_checked = false;
  double midpoint_max_eig_L = NAN;  // max λ(L) at the midpoints (1-D grids), same units as max_eig_L
  Eigen::Index variables = 0, blocks = 0;
  int solver_code = -1;
  std::string solver_log;
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

// `A[k]` is the state matrix at grid point k, dt = 0 continuous. Throws InputError for bad sizes or
// options; solver trouble is the status solver_failure.
RateStabilityResult rateBoundedStability(const std::vector<Eigen::MatrixXd>& A, double dt, const Grid& grid,
                                         const RateStabilityOptions& options);
// The reduced model's F at its grid points.
RateStabilityResult rateBoundedStability(const LpvModel& model, const RateStabilityOptions& options);

}  // namespace snaprom
