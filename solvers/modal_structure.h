#pragma once
// Ritz model of a uniform cantilever half wing, bending h(η) and torsion θ(η) about the elastic axis
// (PLANT.md §2.2): cantilever bending eigenfunctions φ_n and torsion sines ψ_n, consistent mass with
// the CG-offset coupling −m d ∫φψᵀ, diagonal stiffness, solved Kx = ω²Mx and mass-normalised.
#include <Eigen/Dense>

#include "solvers/wing_config.h"

namespace snaprom {

struct ModalStructure {
  double semi_span = 0.0;
  Eigen::VectorXd omega;       // n_m natural frequencies (rad/s), ascending
  Eigen::MatrixXd X;           // (N_b+N_t) × n_m mass-normalised Ritz coefficients (Xᵀ M X = I)
  Eigen::MatrixXd Mr, Kr;      // Ritz mass and stiffness matrices
  Eigen::VectorXd beta;        // N_b bending wavenumbers β_n (1/m)
  Eigen::VectorXd ritz_omega;  // all N_b+N_t Ritz eigenvalues ω (rad/s), ascending

  int modes() const { return static_cast<int>(omega.size()); }
  // Modal bending h_m(η) and twist θ_m(η), η = |y| ∈ [0, s].
  double bending(int m, double eta) const;
  double twist(int m, double eta) const;
};

// Cantilever roots β_n s of cos x cosh x = −1 (1.87510, 4.69409, 7.85476, …).
double cantileverRoot(int n);
// φ_n(η) for β = β_n (numerically stable form for large βs).
double cantileverShape(int n, double beta, double s, double eta);

// Throws OptionError when cfg.modes > ritz_bending + ritz_torsion. cfg.modes = 0 gives no modes.
ModalStructure buildModalStructure(const WingConfig& cfg);

}  // namespace snaprom
