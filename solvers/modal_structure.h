#pragma once
// Ritz model of a uniform cantilever half wing, bending h(η) and torsion θ(η) about the elastic axis
// (docs/plant.md §2.2): cantilever bending eigenfunctions φ_n and torsion sines ψ_n, consistent mass with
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

// A uniform cantilever on [0, s] in the Ritz basis of docs/plant.md §2.2 — bending φ_n (cantilever
// eigenfunctions, n < N_b) and torsion ψ_n = sin((2n+1)πη/(2s)) (n < N_t) — tabulated at n_p
// Gauss–Legendre points, with the consistent mass and the diagonal stiffness
//   M = [[m∫φφᵀ, −m d∫φψᵀ], [·ᵀ, I_ea∫ψψᵀ]],  K = diag(EI β_n⁴∫φ_n², GJ ((2n+1)π/(2s))²∫ψ_n²),
// d = x_cg − x_ea (m, > 0 aft). Shared by the wing's modes and the strip-theory (V5) model.
struct RitzBeamSpec {
  double semi_span = 0.0, EI = 0.0, GJ = 0.0, mass = 0.0, pitch_inertia = 0.0, cg_offset = 0.0;
  int bending = 4, torsion = 4, quadrature_points = 256;
};
struct RitzBeamIntegrals {
  Eigen::VectorXd eta, weights;  // n_p quadrature points on [0, s] (ascending) and weights
  Eigen::VectorXd beta;          // N_b bending wavenumbers β_n (1/m)
  Eigen::MatrixXd Phi, Psi;      // n_p × N_b bending and n_p × N_t torsion shapes
  Eigen::MatrixXd M, K;          // (N_b + N_t)² Ritz mass and stiffness, [bending; torsion]
};
RitzBeamIntegrals ritzBeamIntegrals(const RitzBeamSpec& spec);

// Cantilever roots β_n s of cos x cosh x = −1 (1.87510, 4.69409, 7.85476, …).
double cantileverRoot(int n);
// φ_n(η) for β = β_n (numerically stable form for large βs).
double cantileverShape(int n, double beta, double s, double eta);

// Throws OptionError when cfg.modes > ritz_bending + ritz_torsion. cfg.modes = 0 gives no modes.
ModalStructure buildModalStructure(const WingConfig& cfg);

}  // namespace snaprom
