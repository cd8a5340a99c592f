#pragma once
// A2D of docs/plant.md §3: pitch–plunge typical section (optionally with a flap / morphing input) coupled
// to a 2-D lumped-vortex UVLM with a frozen planar wake, in the descriptor form of docs/plant.md §2.5
//   E x_{k+1} = F x_k + G u_k + H u_{k+1},   y_k = C x_k + D u_k   (P = 0),
// Newmark average acceleration with the acceleration in the state.
//
// State x = [h, θ, ḣ, θ̇, ḧ, θ̈, Γ_w (M_w), Γ_b (M), σ (2)], n_x = M + M_w + 8 (h up, θ nose-up about
// the elastic axis; Γ_b are ring strengths, the lumped vortex of panel i is γ_i = Γ_i − Γ_{i−1}).
// Inputs u = [α, β] (rad): α the incidence perturbation, β a plain flap (hinge x_h) or the parabolic
// morphing camber of docs/plant.md §2.3 (TE displacement of a plain flap of angle β).
// Outputs y = [h (m), θ (rad), C_L, C_m about x_ref (nose-up positive)] per unit span, q∞ c (c²).
// Unit-vortex upwash w = −1/(2π(x − x0)) (docs/plant.md §3); loads f^qs = ρVγ_i at the vortex,
// f^u = ρ A^u_i (Γ_i,k+1 − Γ_i,k)/dt at the centroid of the ring clipped to the chord (docs/plant.md §2.4);
// σ_k = S Γ_b,k−1 keeps the unsteady load memory of the outputs (rows: lift, moment about x_ref).
#include <Eigen/Dense>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/trajectory.h"

namespace snaprom {

enum class FlapShape { plain, morph };

struct TypicalSectionConfig {
  // --- aerodynamics (docs/plant.md §3)
  double semi_chord = 1.0;  // b (m); c = 2b
  int panels = 16;          // M bound panels (uniform)
  int wake_panels = 160;    // M_w wake rings of length V·dt (fixed over V: n_x is the same at every V)
  // Katz–Plotkin shed-vortex placement: TE ring rear edge at c + ε V dt. With
  // katz_plotkin_shedding = false it ends at c + Δx/4 (the V2 "no ε" regression).
  double shed_offset = 0.25;
  bool katz_plotkin_shedding = true;
  bool far_last = true;  // last wake ring semi-infinite (its rear vortex at infinity)
  double density = 1.0;  // ρ (kg/m³)
  double dt = 0.006;     // s, ignored when cfl_one
  bool cfl_one = true;   // dt = Δx/V (wake ring = bound panel length)
  // --- structure: Hodges & Pierce non-dimensional set (docs/plant.md §5 V3)
  double a = -0.2;             // elastic axis, semichords aft of mid-chord: x_ea = b(1 + a)
  double x_theta = 0.1;        // CG offset aft of the EA (semichords)
  double mu = 20.0;            // m / (π ρ b²)
  double r2 = 0.24;            // I_ea / (m b²)
  double sigma = 0.4;          // ω_h / ω_θ
  double omega_theta = 1.0;    // rad/s
  double damping_ratio = 0.0;  // ζ on both uncoupled modes (C = 2ζ diag(√(k m)))
  bool rigid = false;          // structure frozen (h = θ = 0), e.g. Wagner (V2) and V11
  // --- control
  FlapShape flap = FlapShape::plain;
  double hinge = 0.75;  // x_h / c
  double x_ref = 0.25;  // moment reference / c

  void validate() const;  // OptionError naming the field
  double chord() const { return 2.0 * semi_chord; }
  double sampleTime(double speed) const;
  Eigen::Index stateSize() const { return panels + wake_panels + 8; }

  nlohmann::json toJson() const;
  static TypicalSectionConfig fromJson(const nlohmann::json& j);  // unknown keys → OptionError
};

class TypicalSection {
 public:
  static constexpr int kNumInputs = 2;
  static constexpr int kNumOutputs = 4;

  // Assembles the plant at speed V (> 0). Throws OptionError.
  TypicalSection(const TypicalSectionConfig& cfg, double speed);

  const TypicalSectionConfig& config() const { return cfg_; }
  double speed() const { return V_; }
  double dt() const { return dt_; }
  Eigen::Index nx() const { return cfg_.stateSize(); }
  static std::vector<std::string> inputNames();   // alpha, beta
  static std::vector<std::string> outputNames();  // h, theta, CL, Cm
  std::vector<std::string> stateNames() const;

  // Physical structural matrices on q = [h, θ] (h up).
  Eigen::Matrix2d massMatrix() const { return Ms_; }
  Eigen::Matrix2d stiffnessMatrix() const { return Ks_; }

  struct Descriptor {
    Eigen::MatrixXd E, F, G, H;
  };
  const Descriptor& descriptor() const { return desc_; }
  const Eigen::MatrixXd& outputMatrix() const { return C_; }
  // A = E⁻¹F, B = E⁻¹G, R = E⁻¹H, C, D (= 0), P (= 0).
  const LinearModel& explicitOperators() const { return lin_; }

  // U: n_u × (T+1) inputs u_0..u_T; x0 empty = 0 (trim). Explicit form x_{k+1} = A x_k + B u_k + R u_{k+1}.
  Trajectory simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                      const Eigen::Ref<const Eigen::VectorXd>& x0 = Eigen::VectorXd()) const;
  // Steady state for constant u: (E − F) x = (G + H) u; and the static gain C x / u (n_y × n_u).
  Eigen::VectorXd steadyState(const Eigen::Ref<const Eigen::VectorXd>& u) const;
  Eigen::MatrixXd staticGain() const;

  // Eigenvalues of A; continuous equivalents s = log(λ)/dt.
  Eigen::VectorXcd eigenvalues() const;

 private:
  TypicalSectionConfig cfg_;
  double V_, dt_;
  Eigen::Matrix2d Ms_, Ks_, Cs_;
  Descriptor desc_;
  Eigen::MatrixXd C_;
  LinearModel lin_;
};

// Flutter of A2D by the spectral radius of A: first V in [v_min, v_max] where the least-damped
// oscillatory root (0 < arg λ < π − 0.05) has Re s = 0, by a scan then bisection.
struct TypicalSectionFlutterOptions {
  double v_min = 1.0, v_max = 3.0, v_step = 0.1;
  double tolerance = 1e-5;  // on V
  void validate() const;
};
struct TypicalSectionFlutterResult {
  bool found = false;
  double speed = 0.0;      // V_F (m/s); U_F/(bω_θ) = speed / (b ω_θ)
  double frequency = 0.0;  // ω_F (rad/s)
  std::string summary() const;
};
TypicalSectionFlutterResult typicalSectionFlutter(const TypicalSectionConfig& cfg,
                                                  const TypicalSectionFlutterOptions& opt = {});

}  // namespace snaprom
