#pragma once
// Gramian factors W_c = L_c L_cᵀ, W_o = L_o L_oᵀ (docs/design.md §4). Only the factors are ever stored —
// never an n_x × n_x matrix — and every producer reports the Hankel singular values σ_i = sv(L_cᵀ L_o) (seed
// 003 Algorithm 1 line 4) plus how far its runs had decayed.
#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "linalg/exact_svd.h"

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
  // The factorization of H = L_cᵀ L_o the HSVs came from (shared, immutable) and the fingerprint
  // (gramianFingerprint) of the L_c, L_o it was computed from: BMD takes its leading Hankel vectors
  // from it instead of reducing H again. Set by makeGramianFactors; may be null.
  std::shared_ptr<const LeadingSvd> hankel;
  std::uint64_t hankel_key = 0;

  Eigen::Index nx() const { return Lc.rows(); }
  // `hankel` while L_c and L_o are still those it was computed from, else null.
  std::shared_ptr<const LeadingSvd> hankelFactorization() const;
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

// The HSV checks of makeGramianFactors ("zero_hsv", "hsv_not_decayed" when fewer than n_x values
// have not decayed below check.hsv_decay_tolerance), appended to `warnings`.
void appendHsvWarnings(const Eigen::Ref<const Eigen::VectorXd>& hsv, Eigen::Index nx,
                       const GramianCheckOptions& check, const std::string& what, Warnings& warnings);

// 64-bit FNV-1a hash of the sizes and the bits of L_c and L_o (detects any change of the factors).
std::uint64_t gramianFingerprint(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                                 const Eigen::Ref<const Eigen::MatrixXd>& Lo);

// H = L_cᵀ L_o (m_c × m_o); a triangular product (dtrmm, half the flops) when L_c is square and
// lower triangular (the compressed factors of dataset_gramians.h: L = Rᵀ).
Eigen::MatrixXd hankelMatrix(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                             const Eigen::Ref<const Eigen::MatrixXd>& Lo);

// σ_i = sv(L_cᵀ L_o).
Eigen::VectorXd hankelSingularValues(const Eigen::Ref<const Eigen::MatrixXd>& Lc,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Lo);

}  // namespace snaprom
