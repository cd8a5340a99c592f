#pragma once
// NL-A, the large-angle nonlinear option of the wing plant (docs/plant.md §4): same state layout as
// WingPlant, x_{k+1} = f(x_k, u_k, u_{k+1}). Per step the lattice is rebuilt at the Newmark
// predictor q* and u_{k+1}: rigid rotation by α0 + α about x_ref, exact elastic rotation θ about
// the EA plus h, morphing camber; the prescribed wake leaves the current trailing edge along the
// freestream at V·dt per row. No-penetration with the current normals, (V∞ − ζ̇ + v_ind)·n = 0,
// with A_b and A_w recomputed every step; Joukowski forces ρ Γ_seg (V∞ − ζ̇ + v_ind) × l per bound
// segment (v_ind at the midpoint; Simpson, Palacios & Murua 2013) plus ρ A Γ̇ n. One linear solve
// per step: the increment a_{k+1} uses the linear coupling G_a and the linear Newmark matrix of
// WingPlant (lag error O(dt²)). Outputs are totals (not deviations), in WingPlant's order; C_L and
// C_D are the force components normal and parallel to the freestream.
#include <Eigen/Dense>

#include "solvers/wing.h"

namespace snaprom {

class WingNonlinear {
 public:
  WingNonlinear(const WingConfig& cfg, double speed);

  const WingPlant& linear() const { return lin_; }
  Eigen::Index nx() const { return lin_.nx(); }

  Eigen::VectorXd step(const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& uk,
                       const Eigen::Ref<const Eigen::VectorXd>& uk1) const;
  Eigen::VectorXd output(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& uk) const;
  // Static equilibrium under constant u (the NL trim for u = 0): the prescribed wake carries the TE
  // circulation (Γ_w rows = Γ_TE), the bound system is solved with the deformed geometry, and q is
  // found by the fixed point Ω² q = Q(q) (≤ 100 iterations to ‖Δq‖ ≤ 1e-12 (1 + ‖q‖); throws
  // NumericalError otherwise, e.g. beyond static divergence).
  Eigen::VectorXd steadyState(const Eigen::Ref<const Eigen::VectorXd>& u) const;
  // U: 6 × (T+1); x0 empty = zero state (flat, unloaded wing: an impulsive start when α0 ≠ 0).
  Trajectory simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                      const Eigen::Ref<const Eigen::VectorXd>& x0 = Eigen::VectorXd()) const;

 private:
  WingPlant lin_;
  struct Geometry;
  Geometry geometry(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
                    const Eigen::Ref<const Eigen::VectorXd>& u, double Fs_dot, double Fas_dot) const;
  struct Loads {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    double pitch = 0.0, roll = 0.0;  // nose-up about x_ref; right-wing-down
    Eigen::VectorXd Q;               // generalised forces (n_q)
  };
  Loads loads(const Geometry& g, const Eigen::Ref<const Eigen::VectorXd>& gb,
              const Eigen::Ref<const Eigen::VectorXd>& gw, const Eigen::Ref<const Eigen::VectorXd>& u,
              const Eigen::Ref<const Eigen::VectorXd>& gdot) const;
};

}  // namespace snaprom
