#pragma once
// Gramian factors W_c = L_c L_cᵀ, W_o = L_o L_oᵀ (SPEC §4). Only the factors are ever stored — never
// an n_x × n_x matrix — and every producer reports the Hankel singular values σ_i = sv(L_cᵀ L_o)
// (seed 003 Algorithm 1 line 4) plus how far its runs had decayed.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"

namespace snaprom {

// One factor (controllability or observability) with its provenance.
struct GramianFactorPart {
  Eigen::MatrixXd L;              // n_x × m
  std::vector<double> run_decay;  // per run: ‖last sample‖ / max_k ‖sample_k‖ (empty if n/a)
  double worst_decay = 0.0;       // max of run_decay
  Warnings warnings;
  Timings timings;
};

struct GramianFactors {
  Eigen::MatrixXd Lc, Lo;               // n_x × m_c, n_x × m_o
  Eigen::VectorXd hsv;                  // Hankel singular values, decreasing
  std::string source;                   // impulse, adjoint, initial_state, identified_model, model, ...
  double decay_c = 0.0, decay_o = 0.0;  // worst run decay ratios of the two factors (0: exact)
  Warnings warnings;
  Timings timings;

  Eigen::Index nx() const { return Lc.rows(); }
  // One paragraph: sizes, the leading and trailing HSVs, decay, warnings.
  std::string summary() const;
};

// Options shared by the HSV / decay checks.
struct GramianCheckOptions {
  // A run whose last sample is larger than this fraction of its peak has not decayed: the
  // finite-time Gramian truncates the response (warning "not_decayed").
  double decay_tolerance = 1e-2;
  // HSVs are "decayed" when σ_last / σ_1 is below this; otherwise warning "hsv_not_decayed" (the
  // factors probably miss part of the reachable/observable space).
  double hsv_decay_tolerance = 1e-3;
  void validate() const;
};

// Combines two parts, computes the HSVs (SVD of the m_c × m_o matrix L_cᵀ L_o) and the warnings.
// Throws InputError when the row counts differ or a factor is empty; NumericalError on NaN/Inf.
GramianFactors makeGramianFactors(GramianFactorPart controllability, GramianFactorPart observability,
                                  const std::string& source, const GramianCheckOptions& check = {},
                                  const std::string& what = "gramian");

// σ_i = sv(L_cᵀ L_o).
Eigen::VectorXd hankelSingularValues(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Lo);

}  // namespace snaprom
