#pragma once
// Theodorsen's unsteady thin-airfoil theory (NACA Report 496, 1935) and the k-method (V-g) flutter
// solution, for the typical section (docs/plant.md §5 V3) and for strip theory on given beam modes
// (V5: Goland wing on the Ritz 6+6 modes of docs/plant.md §2.2).
//
// Harmonic motion e^{iωt}, reduced frequency k = ωb/V, Theodorsen C(k) = H₁⁽²⁾/(H₁⁽²⁾ + i H₀⁽²⁾).
// Section forces per unit span on q_s = [h (down), θ (nose-up)], a = EA in semichords aft of mid-chord:
//   L = πρb²(ḧ + Vθ̇ − baθ̈) + 2πρVbC[ḣ + Vθ + b(½ − a)θ̇]
//   M = πρb²[baḧ − Vb(½ − a)θ̇ − b²(⅛ + a²)θ̈] + 2πρVb²(a + ½)C[ḣ + Vθ + b(½ − a)θ̇]
// written as [−L, M]ᵀ = ω² A_s(k) q_s. The k-method adds artificial structural damping,
// K(1 + ig) q = ω² (M + A(k)) q, solves the eigenproblem K⁻¹(M + A(k)) q = Z q with
// Z = (1 + ig)/ω², and reports flutter at the lowest V = ωb/k where a branch's g crosses 0 upwards.
#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "solvers/typical_section.h"

namespace snaprom {

std::complex<double> theodorsenFunction(double k);  // k > 0

// A_s(k) (2 × 2) of the header comment: [−L, M] = ω² A_s q_s for q_s = [h_down, θ].
Eigen::Matrix2cd theodorsenSectionMatrix(double k, double density, double semi_chord, double a);

struct KMethodOptions {
  double k_min = 0.02;       // smallest reduced frequency scanned (highest speed)
  double k_max = 3.0;        // largest (lowest speed)
  int k_points = 800;        // log-spaced scan points before bisection
  double tolerance = 1e-12;  // relative, on k
  void validate() const;
};

struct KMethodBranch {
  std::vector<double> k, speed, frequency, damping;  // damping = g
};

struct KMethodResult {
  bool found = false;
  double speed = 0.0;      // V_F
  double frequency = 0.0;  // ω_F (rad/s)
  double k = 0.0;          // k_F
  int branch = -1;
  std::vector<KMethodBranch> branches;  // the scan, one branch per structural DOF
  Warnings warnings;
  std::string summary() const;
};

// Generic k-method: generalised mass M and stiffness K (n × n, real), semi-chord b, and the
// generalised aerodynamic matrix A(k) (n × n complex) with aero force = ω² A(k) q.
using AeroMatrixFunction = std::function<Eigen::MatrixXcd(double k)>;
KMethodResult kMethodFlutter(const Eigen::Ref<const Eigen::MatrixXd>& M,
                             const Eigen::Ref<const Eigen::MatrixXd>& K, double semi_chord,
                             const AeroMatrixFunction& aero, const KMethodOptions& options = {});

// Typical section of a TypicalSectionConfig (its b, ρ, a, x_θ, μ, r², σ, ω_θ; damping ignored).
KMethodResult theodorsenTypicalSectionFlutter(const TypicalSectionConfig& cfg,
                                              const KMethodOptions& options = {});

// Strip theory on a half wing (one cantilever) of constant chord: section displacements at
// quadrature points η_p with weights w_p, h_up(η_p) = H.row(p)·q, θ(η_p) = Θ.row(p)·q, and the
// generalised matrices M, K of q. A(k) = Σ_p w_p T_pᵀ A_s(k) T_p with T_p = [−H.row(p); Θ.row(p)].
struct StripTheoryModel {
  Eigen::VectorXd weights;   // n_p
  Eigen::MatrixXd H, Theta;  // n_p × n_q
  Eigen::MatrixXd M, K;      // n_q × n_q
  double semi_chord = 0.0;   // b
  double a = 0.0;            // EA, semichords aft of mid-chord
  void validate() const;
};
KMethodResult stripTheoryFlutter(const StripTheoryModel& model, double density,
                                 const KMethodOptions& options = {});

// Uniform cantilever with the Ritz basis of docs/plant.md §2.2 (cantilever bending eigenfunctions φ_n,
// torsion ψ_n = sin((2n−1)πη/(2s)), n = 1..N), Gauss–Legendre quadrature on [0, s]; q are the Ritz
// coefficients [bending; torsion]. Defaults: the Goland wing (docs/plant.md V4/V5, SHARPy template).
struct CantileverRitzBeam {
  double semi_span = 6.096, chord = 1.8288;
  double EI = 9.77e6, GJ = 0.987e6, mass = 35.71, pitch_inertia = 8.64;
  double x_ea = 0.33, x_cg = 0.43;  // fractions of chord from the LE
  int ritz_bending = 6, ritz_torsion = 6, quadrature_points = 256;
  void validate() const;
};
StripTheoryModel cantileverRitzModel(const CantileverRitzBeam& beam);
// Natural frequencies (rad/s, ascending) of the Ritz model.
Eigen::VectorXd naturalFrequencies(const StripTheoryModel& model);

}  // namespace snaprom
