#pragma once
// The standard data sets of the built-in plants (docs/design.md §7–8, seed 003 Sec. 4, docs/plant.md §2.6):
// per flight speed one training run (random-order impulse sequence, the seed authors' protocol),
// one impulse-response run per input channel and initial-state perturbation runs along POD
// directions of the training states (empirical Gramians, docs/design.md §4.1/§4.3), fixed-speed validation
// runs (sine at the S1 speeds, PRBS-9 for S3) and speed-ramp sweeps with sine, chirp and PRBS-9 inputs.
//
// Sweeps: the plant at V(t) is the linear interpolation in V of the two bracketing frozen plants,
//   x_{k+1} = Σ_j w_j(V_k) [A_j x_k + B_j u_k + R_j u_{k+1}],  y_k = Σ_j w_j(V_k) [C_j x_k + D_j u_k],
// evaluated matrix-free with the structured steps (exactly the plant with linearly interpolated
// (A, B, R, C, D)); states are deviations from the V-dependent trim, whose change is not included.
//
// Everything is seeded: the same options give the same arrays (bit for bit) for any thread count.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/diagnostics.h"
#include "core/progress.h"

namespace snaprom {

struct DatasetGeneratorOptions {
  std::string plant = "wing";                      // "wing" (A3D, REF by default) or "typical_section" (A2D)
  nlohmann::json wing = nlohmann::json::object();  // WingConfig keys (empty: REF)
  nlohmann::json typical_section = nlohmann::json::object();  // TypicalSectionConfig keys
  std::vector<double> speeds;                                 // grid (m/s); empty: 20, 22, …, 50 (seed 003)
  double dt = 0.0;                                            // > 0 overrides the plant's sample time
  int samples = 500;                        // training steps n_s (runs hold n_s + 1 samples)
  std::string training_signal = "impulse";  // "impulse" (authors' protocol) or "random_hold"
  int impulse_spacing = 30;                 // samples between training impulses
  // Per-input amplitudes by name (docs/plant.md §2.6: α 1°, rates 0.2 rad/s, morphing 2°); missing names
  // keep the default, unknown names are an error.
  nlohmann::json amplitudes = nlohmann::json::object();
  std::vector<std::string> impulse_inputs;  // channels with an impulse-response run; empty = all
  int gramian_samples = 300;                // steps of the impulse and initial-state runs
  int initial_state_directions = 6;         // p POD directions (0: none); one sign (+c): the plant is linear
  double initial_state_amplitude = 0.0;     // c; 0: the largest training-state norm
  // Adjoint runs p_{k+1} = Aᵀ p_k, p_0 = Cᵀ e_j (one per output, `gramian_samples` steps) by the
  // plant's exact adjoint step (the wing: matrix-free, any n_x): the full-rank observability factor
  // BMD needs for n_z > p.
  bool adjoint_runs = true;
  bool validation = true;  // fixed-speed sine (S1) and PRBS (S3) runs
  std::vector<double> s1_speeds = {30.0, 40.0, 50.0};
  bool sweeps = true;
  double sweep_start = 20.0, sweep_end = 50.0, sweep_duration = 3.0;  // m/s, m/s, s
  std::vector<std::string> sweep_signals = {"sine", "chirp", "prbs"};
  double mean_chord = 0.0;  // c̄ of f_r = V/c̄; 0: the plant's chord
  std::uint64_t seed = 3;
  bool allow_unstable = false;  // generate at speeds where the plant is unstable (above flutter)

  // Throws OptionError naming the key, its value and the rule.
  void validate() const;
  // From a JSON object with the field names above; unknown keys → OptionError.
  static DatasetGeneratorOptions fromJson(const nlohmann::json& j);
  nlohmann::json toJson() const;
};

// (Not "PointDiagnostics": lpv/lpv_diagnostics.h has that name in the same namespace, and two
// definitions of one class break the one-definition rule — std::vector<> of either then runs the
// other's destructor.)
struct GeneratedPointDiagnostics {
  double speed = 0.0;
  double spectral_radius = 0.0;      // ρ(A) from eigenvalues (Arnoldi on the structured step for the wing)
  double impulse_decay = 0.0;        // max over impulse runs of ‖x_T‖ / max_k ‖x_k‖
  double initial_state_decay = 0.0;  // same for the initial-state runs
};

struct DatasetGeneratorResult {
  Dataset dataset;
  std::vector<GeneratedPointDiagnostics> points;
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

DatasetGeneratorResult generateDataset(const DatasetGeneratorOptions& options, const Progress& progress = {});

// Exact linear operators per grid point (docs/plant.md §2.5) of the plant that generated `dataset`
// (from its "generator_options" attribute), written into each point's model. Throws InputError
// when the attribute is absent or the dataset's grid does not match.
void addLinearModels(Dataset& dataset, const Progress& progress = {});

// The same plant's exact linear operators at any speed V (e.g. new points of a refined grid, seed 000
// Sec. 3.4 step 2). Throws InputError when `dataset` has no "generator_options" attribute.
LinearModel plantLinearModel(const Dataset& dataset, double speed);

}  // namespace snaprom
