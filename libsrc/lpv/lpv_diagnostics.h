#pragma once
// Consistency diagnostics of a gridded LPV model (docs/design.md §6): frozen-point poles (pole migration
// over the grid) with their continuous-time equivalents s = ln(λ)/dt, spectral radius per point,
// relative jumps of every matrix and trim between neighbouring grid points, and principal angles
// between neighbouring test spaces W_j (Björck & Golub 1973: cos θ_i = σ_i(Q_jᵀ Q_{j+1}) for
// orthonormal bases Q of span W). Large jumps or angles mean that interpolating between the
// points is doubtful (the local models are not in consistent coordinates or the grid is coarse).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "lpv/lpv_model.h"

namespace snaprom {

struct LpvDiagnosticsOptions {
  // A local model counts as unstable when ρ(F_j) > 1 + stability_tolerance (discrete time) or
  // max Re λ(F_j) > stability_tolerance (continuous time, dt = 0). Default 1e-9: round-off only.
  double stability_tolerance = 1e-9;
  // Warn when ‖M_{j'} − M_j‖_F / max(‖M_j‖_F, ‖M_{j'}‖_F) exceeds this for F, G, H or D. 0.5 flags
  // a change of half the matrix' size between two neighbours (e.g. a sign or ordering flip).
  double jump_warning = 0.5;
  // Warn when the largest principal angle between neighbouring test spaces exceeds this (degrees).
  double angle_warning_deg = 45.0;

  void validate() const;  // throws OptionError naming the field
};

struct PointDiagnostics {
  Eigen::Index index = 0;
  Eigen::VectorXd rho;
  Eigen::VectorXcd poles;             // eigenvalues of F_j, sorted by decreasing modulus (discrete)
  Eigen::VectorXcd continuous_poles;  // ln(λ)/dt for dt > 0 (principal branch), = poles for dt = 0
  double spectral_radius = 0.0;       // max |λ| (discrete) or max Re λ (continuous)
  bool stable = true;
};

struct NeighbourDiagnostics {
  Eigen::Index a = 0, b = 0;  // grid indices (neighbours along one axis)
  // Relative Frobenius jumps, in the order of `names` (F, G, L, H, D, P, zbar, ubar, ybar).
  std::vector<std::string> names;
  std::vector<double> relative_jump;
  double max_entry_jump = 0.0;       // max |ΔF_ik| / max(|F|_max) over F, G, H, D (relative)
  Eigen::VectorXd principal_angles;  // degrees, ascending; empty without test spaces
  double maxJump() const;
};

struct LpvDiagnostics {
  std::vector<PointDiagnostics> points;
  std::vector<NeighbourDiagnostics> neighbours;
  bool all_stable = true;
  double max_spectral_radius = 0.0;
  double max_relative_jump = 0.0;
  double max_principal_angle_deg = 0.0;  // 0 without test spaces
  Warnings warnings;
  Timings timings;

  // Multi-line consistency report: poles per point, jumps, angles, warnings.
  std::string summary() const;
};

// Throws InputError for an invalid model.
LpvDiagnostics diagnose(const LpvModel& model, const LpvDiagnosticsOptions& options = {});

// Principal angles (degrees, ascending) between span(A) and span(B) (same row count).
Eigen::VectorXd principalAngles(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B);

}  // namespace snaprom
