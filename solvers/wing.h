#pragma once
// The 3-D flexible-wing plant A3D of docs/plant.md §2 at one flight speed V: ring-vortex UVLM with a
// frozen planar wake (shift register), bending–torsion modal structure integrated by Newmark
// (β = ¼, γ = ½), in the descriptor form E x_{k+1} = F x_k + G u_k + H u_{k+1} of docs/plant.md §2.5.
//
// State x = [q; v; a; Γ_w; Γ_b; σ] (n_q, n_q, n_q, K_w, K, 3), q = [q_R; q_L] (n_q = 2 n_m),
// n_x = 6 n_m + N_y (M + M_w) + 3, the same at every V.
// Inputs u = [α, p, q_r, r, F_s, F_as] (rad, rad/s, rad/s, rad/s, rad, rad).
// Outputs y (deviations from trim), in this order:
//   0 eta1   ½(q_R,1 + q_L,1), first symmetric bending modal amplitude
//   1 CL     δC_L
//   2 Cm     δC_m about x_ref, nose-up positive
//   3 CD     δC_D, linearised quasi-steady Trefftz induced drag
//   4 Cl     δC_l, right-wing-down positive
//   5 tip    tip deflection at the elastic axis, ½(h_R(s) + h_L(s)) (m)
// Everything here is linear in (x, u); the trim (Γ0, CL_trim) is a constant offset.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/trajectory.h"
#include "solvers/linear_model.h"
#include "solvers/modal_structure.h"
#include "solvers/uvlm_lattice.h"
#include "solvers/wing_config.h"

namespace snaprom {

enum WingInput : int { kAlpha = 0, kRollRate, kPitchRate, kYawRate, kMorphSym, kMorphAsym };
enum WingOutput : int { kEta1 = 0, kLift, kPitchMoment, kDrag, kRollMoment, kTipDeflection };

// Offsets of the state blocks in x.
struct WingStateLayout {
  Eigen::Index nq = 0, K = 0, Kw = 0;
  Eigen::Index q = 0, v = 0, a = 0, wake = 0, bound = 0, sigma = 0, nx = 0;
};

// Rigid trim at incidence α0 (docs/plant.md §2.6): (A_b + A_w^fold) Γ0 = −V α0 1.
struct WingTrim {
  Eigen::VectorXd gamma0;        // K bound ring circulations
  Eigen::VectorXd gamma0_te;     // N_y trailing-edge row
  double CL = 0.0;               // CL_trim = ρ V Σ Δy Γ0_TE / (q∞ S)
  double CDi = 0.0;              // Trefftz induced drag of the trim
  double CLalpha_rigid = 0.0;    // CL_trim / α0
  double span_efficiency = 0.0;  // e = CL² / (π A CD_i)
};

class WingPlant {
 public:
  static constexpr int kNumInputs = 6;
  static constexpr int kNumOutputs = 6;

  // Assembles the plant at speed V (m/s): lattice + AIC (OpenMP), modes, trim, the LU of A_b and
  // of the n_q × n_q Newmark system. Throws OptionError for invalid cfg or V ≤ 0.
  WingPlant(const WingConfig& cfg, double speed);

  const WingConfig& config() const { return cfg_; }
  double speed() const { return V_; }
  double dt() const { return dt_; }
  double dynamicPressure() const { return 0.5 * cfg_.density * V_ * V_; }
  const WingStateLayout& layout() const { return lay_; }
  Eigen::Index nx() const { return lay_.nx; }
  Eigen::Index nu() const { return kNumInputs; }
  Eigen::Index ny() const { return kNumOutputs; }
  const UvlmLattice& lattice() const { return lat_; }
  const ModalStructure& structure() const { return str_; }
  const WingTrim& trim() const { return trim_; }
  const Timings& timings() const { return timings_; }

  static std::vector<std::string> inputNames();   // alpha, p, q, r, F_s, F_as
  static std::vector<std::string> outputNames();  // eta1, CL, Cm, CD, Cl, tip
  std::vector<std::string> stateNames() const;    // q_R1.., v_.., a_.., gw_l_j, gb_i_j, sigma_L/m/l

  // Structured step, docs/plant.md §2.5 steps 1–5: O(K K_w + K² + K n_q), no n_x × n_x matrix.
  void step(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& uk,
            const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> xnext) const;
  Eigen::VectorXd step(const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& uk,
                       const Eigen::Ref<const Eigen::VectorXd>& uk1) const;
  // Several independent runs at once: column c of X, U_k, U_k+1 is one run's x_k, u_k, u_{k+1}.
  // Each column gets exactly the arithmetic of step() (bit-identical); the batch loads every operator
  // column once for all runs (the per-step products are memory-bound). Xn may alias X.
  void stepBatch(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Uk,
                 const Eigen::Ref<const Eigen::MatrixXd>& Uk1, Eigen::Ref<Eigen::MatrixXd> Xn) const;
  // A x (the step with u = 0), for matrix-free eigen solvers and Gramians.
  Eigen::VectorXd applyA(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // Adjoint (transposed) structured step: out = Aᵀ p, and if requested bt = Bᵀ p, rt = Rᵀ p (n_u each).
  // The reverse mode of docs/plant.md §2.5 steps 1–5 at u = 0: the same operators applied transposed,
  // O(K K_w + K² + K n_q), no n_x × n_x matrix. `out` may alias `p`.
  void adjointStep(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::VectorXd> out,
                   Eigen::VectorXd* bt = nullptr, Eigen::VectorXd* rt = nullptr) const;
  Eigen::VectorXd applyAdjoint(const Eigen::Ref<const Eigen::VectorXd>& p) const;  // Aᵀ p
  // adjointStep for the columns of P (Bt, Rt: n_u × columns), each column as adjointStep() computes it.
  void adjointStepBatch(const Eigen::Ref<const Eigen::MatrixXd>& P, Eigen::Ref<Eigen::MatrixXd> Out,
                        Eigen::MatrixXd* Bt = nullptr, Eigen::MatrixXd* Rt = nullptr) const;

  // y_k = C x_k + D u_k (P = 0: the unsteady load uses (Γ_b,k − Γ_b,k−1)/dt = (S Γ_b,k − σ_k)/dt).
  Eigen::VectorXd output(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& uk,
                         const Eigen::Ref<const Eigen::VectorXd>& uk1) const;

  // U: n_u × (T+1) inputs u_0..u_T; x0: n_x (empty = trim, x_0 = 0). Returns x, u, y for k = 0..T.
  // store_states = false keeps only y and u (x gets 0 rows): for large n_x, where x would need
  // 8 n_x (T+1) bytes.
  Trajectory simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                      const Eigen::Ref<const Eigen::VectorXd>& x0 = Eigen::VectorXd(),
                      bool store_states = true) const;

  // Consistent steady state x = (I − A)⁻¹ (B + R) u0, solved in structured form
  // (Γ_w rows = Γ_TE, a = v = 0, Ω² q = Q): a (K + n_q) dense system.
  Eigen::VectorXd steadyState(const Eigen::Ref<const Eigen::VectorXd>& u0) const;
  // Static gain dy/du = C (I − A)⁻¹ (B + R) + D  (n_y × n_u).
  Eigen::MatrixXd staticGain() const;

  // Dense E, F, G, H of the descriptor form (docs/plant.md §2.5), and A = E⁻¹F, B = E⁻¹G, R = E⁻¹H
  // with C, D, P (P = 0). Throws InputError if n_x > max_states (memory/time guard).
  struct Descriptor {
    Eigen::MatrixXd E, F, G, H;
  };
  Descriptor descriptor(Eigen::Index max_states = 5000) const;
  LinearModel explicitOperators(Eigen::Index max_states = 5000) const;
  // Output operators only (cheap for any n_x): C (n_y × n_x), D (n_y × n_u).
  Eigen::MatrixXd outputMatrix() const;
  Eigen::MatrixXd feedthrough() const { return D_; }

 private:
  WingConfig cfg_;
  double V_ = 0.0, dt_ = 0.0;
  WingStateLayout lay_;
  UvlmLattice lat_;
  ModalStructure str_;
  WingTrim trim_;
  Timings timings_;

  // docs/plant.md §2.3 upwash operators (K × n_q, K × n_u).
  Eigen::MatrixXd Wq_, Wv_, Wu_, Wud_;
  // docs/plant.md §2.4 generalised force Q = Q_Γ Γ_b,k+1 + Q_d (Γ_b,k+1 − Γ_b,k) + Q_r r_{k+1}.
  Eigen::MatrixXd QG_, Qd_;
  Eigen::VectorXd Qr_;
  Eigen::VectorXd omega_;  // n_q, both halves
  Eigen::MatrixXd S_;      // 3 × K unsteady-load memory weights (lift, pitch, roll)
  Eigen::PartialPivLU<Eigen::MatrixXd> luAb_, luStruct_;
  Eigen::MatrixXd AbInv_, MsInv_;     // factorised once per V; applied as matrix-vector products
  Eigen::MatrixXd Ga_;                // K × n_q, −A_b⁻¹(¼dt² W_q + ½dt W_v)
  Eigen::MatrixXd Cq_, Cg_, Cs_, D_;  // output rows on q, Γ_b, σ; feedthrough (column r)

  void assemble();
  friend class WingNonlinear;  // NL-A reuses the linear coupling operators (docs/plant.md §4)
};

// Eigen-analysis of the explicit A (docs/plant.md §5 V7): discrete λ, continuous equivalent
// s = log(λ)/dt, sorted by decreasing |λ|.
struct WingEigenResult {
  double speed = 0.0, dt = 0.0;
  Eigen::VectorXcd lambda, s;
  double spectral_radius = 0.0;
  // The least-damped root with Im s > 1 rad/s (structural / flutter candidate).
  double critical_frequency = 0.0;  // |Im s| (rad/s)
  double critical_damping = 0.0;    // ζ = −Re s / |s|
  double critical_growth = 0.0;     // Re s (1/s)
  std::string summary() const;
};
WingEigenResult eigenAnalysis(const WingPlant& plant);

// The `nev` largest-magnitude eigenvalues of A, matrix-free (Spectra Arnoldi on the structured
// step; no dense A), sorted by decreasing |λ|: a cheap stability check at any n_x. Throws
// NumericalError if Arnoldi does not converge.
Eigen::VectorXcd largestEigenvalues(const WingPlant& plant, int nev = 4);

struct FlutterOptions {
  // Growth rate from the dense eigenvalues of the explicit A (n_x ≤ 5000), or from the largest
  // eigenvalue by matrix-free Arnoldi (default; much faster, any n_x).
  bool dense = false;
  double v_min = 20.0;  // search interval (m/s)
  double v_max = 120.0;
  double v_step = 5.0;      // coarse scan step before bisection
  double tolerance = 1e-3;  // on V (m/s)
  void validate() const;
};
struct FlutterResult {
  bool found = false;
  double speed = 0.0;                           // first V with max Re s = 0 (dense eigenvalues of A)
  double frequency = 0.0;                       // |Im s| of the crossing root (rad/s)
  std::vector<double> scan_speed, scan_growth;  // max Re s over the coarse scan
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};
FlutterResult flutterSpeed(const WingConfig& cfg, const FlutterOptions& opt = {});

}  // namespace snaprom
