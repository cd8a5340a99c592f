#pragma once
// Parameters of the 3-D flexible-wing plant A3D (docs/plant.md §2); the defaults are the reference plant
// REF of docs/plant.md §2.7. Lengths in m, angles in rad unless the name says _deg, SI throughout.
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace snaprom {

struct WingConfig {
  // --- geometry and lattice (docs/plant.md §2.1)
  double chord = 0.6;           // c (m)
  double semi_span = 2.0;       // s (m); span b_w = 2s, area S = 2sc
  int chord_panels = 4;         // M bound rows
  int span_panels = 8;          // N strips per half wing (N_y = 2N)
  int wake_rows = 30;           // M_w, fixed over V so that n_x is the same at every speed
  bool cosine_spacing = false;  // spanwise edges y_j = -s cos(πj/N_y) instead of uniform
  // Katz–Plotkin shed-vortex placement: TE ring rear edge at c + ε V dt. 0 disables (V2 regression).
  double shed_offset = 0.25;
  // far_last: the last wake ring is semi-infinite (rear edge far_length·s further aft).
  bool far_last = true;
  double far_length = 200.0;  // in semi-spans

  // --- structure (docs/plant.md §2.2); modes = 0 gives a rigid wing (EI, GJ → ∞)
  int modes = 3;                // n_m kept per half wing
  int ritz_bending = 4;         // N_b cantilever bending functions
  int ritz_torsion = 4;         // N_t torsion functions
  int quadrature_points = 256;  // Gauss–Legendre points on [0, s] (docs/plant.md: ≥ 200)
  double EI = 2.3e4;            // bending stiffness (N m²)
  double GJ = 2.3e3;            // torsion stiffness (N m²)
  double mass = 4.0;            // m (kg/m)
  double pitch_inertia = 0.11;  // I_ea about the elastic axis (kg m)
  double x_ea = 0.33;           // elastic axis, fraction of chord from the LE
  double x_cg = 0.43;           // section centre of gravity, fraction of chord
  double damping_ratio = 0.01;  // ζ (modal, Z = ζ I)

  // --- flight (docs/plant.md §1, §2.7)
  double density = 1.225;  // ρ (kg/m³)
  double dt = 0.006;       // sample time (s); ignored when cfl_one
  // dt = c/(M V) (CFL = 1, wake panel = bound panel): the V6 Goland setting; n_x stays fixed.
  bool cfl_one = false;
  double alpha0_deg = 4.0;  // trim incidence α0

  // --- control and outputs (docs/plant.md §2.3)
  double hinge = 0.75;       // ξ_h of the morphing camber
  double morph_inner = 0.2;  // χ = 1 for morph_inner·s ≤ |y| ≤ morph_outer·s
  double morph_outer = 0.9;
  double x_ref = 0.25;  // moment reference and pitch-rate axis, fraction of chord

  // Throws OptionError naming the field, its value and the rule ("chord_panels = 0: must be ≥ 1").
  void validate() const;

  // Sample time at speed V (dt, or c/(M V) with cfl_one).
  double sampleTime(double speed) const;
  // n_x = 6 n_m + N_y (M + M_w) + 3 (docs/plant.md §2.5).
  long stateSize() const { return 6L * modes + 2L * span_panels * (chord_panels + wake_rows) + 3; }

  // JSON with exactly the field names above; unknown keys in from_json throw OptionError.
  nlohmann::json toJson() const;
  static WingConfig fromJson(const nlohmann::json& j);
  static WingConfig load(const std::string& file);  // FileError on unreadable / malformed files
  void save(const std::string& file) const;

  // Preset of docs/plant.md §5 V4–V6: the Goland wing (s = 6.096, c = 1.8288, ρ = 1.02, ζ = 0, CFL = 1,
  // 10-chord wake, 4 modes, Ritz 6+6) on an M × N-per-half lattice.
  static WingConfig goland(int chord_panels = 8, int span_panels = 8);
};

}  // namespace snaprom
