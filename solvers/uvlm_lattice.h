#pragma once
// Planar ring-vortex lattice with a frozen planar wake (docs/plant.md §2.1): panel geometry, the
// Biot–Savart segment kernel and the influence matrices A_b (K × K) and A_w (K × K_w).
#include <Eigen/Dense>

#include "solvers/wing_config.h"

namespace snaprom {

// Velocity induced at p by a unit-strength straight segment a→b (docs/plant.md §2.1, Katz & Plotkin
// eq. 10.115); zero when |r1×r2|² < 1e-10 |r0|⁴ (point on the segment line).
Eigen::Vector3d segmentVelocity(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

struct UvlmLattice {
  int M = 0, Ny = 0, Mw = 0;   // bound rows, spanwise strips, wake rows
  Eigen::Index K = 0, Kw = 0;  // M·N_y, M_w·N_y
  Eigen::VectorXd x_edge;      // M+1 chordwise panel edges x_i
  Eigen::VectorXd y_edge;      // N_y+1 spanwise edges y_j (left tip first)
  Eigen::VectorXd y_mid, dy;   // strip centres ȳ_j and widths Δy_j
  Eigen::VectorXd ring_front;  // M bound-row front (bound-vortex) x: x_i + Δx_i/4
  Eigen::VectorXd ring_rear;   // M rear x; the TE row ends at c + ε V dt
  Eigen::VectorXd wake_front;  // M_w wake-row front x
  Eigen::VectorXd wake_rear;   // M_w wake-row rear x (last: far end when far_last)
  Eigen::VectorXd colloc_x;    // M collocation x: x_i + ¾Δx_i
  Eigen::MatrixXd Ab;          // K × K  e_z·v_ring(k')(P_k)
  Eigen::MatrixXd Aw;          // K × K_w

  Eigen::Index bound(int i, int j) const { return static_cast<Eigen::Index>(i) * Ny + j; }
  Eigen::Index wake(int l, int j) const { return static_cast<Eigen::Index>(l) * Ny + j; }
};

// Geometry and AIC for `cfg` at speed V with sample time dt (V enters only through V·dt).
// The Biot–Savart loops run in OpenMP over collocation rows; each entry is computed by the same
// arithmetic for any thread count, so the matrices are bit-identical across thread counts.
UvlmLattice buildLattice(const WingConfig& cfg, double speed, double dt);

// A_w^fold: A_b with Σ_l A_w[:, (l,j)] added to TE column (M−1, j) — the steady wake (docs/plant.md §2.6).
Eigen::MatrixXd foldedAic(const UvlmLattice& lat);

}  // namespace snaprom
