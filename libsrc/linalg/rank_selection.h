#pragma once
// Truncation-rank rules for singular values (docs/design.md §3):
//   fixed rank;
//   energy fraction — on σ², i.e. the smallest r with Σ_{i≤r} σ_i² ≥ fraction · Σ_i σ_i²
//     (squared singular values = captured variance / Frobenius norm², NOT Σσ_i);
//   Gavish–Donoho optimal hard threshold [Gavish & Donoho, IEEE Trans. Inf. Theory 60(8) 2014]:
//     known noise level σ_n:  τ = λ*(β) · √n · σ_n,           λ*(β) = √(2(β+1) + 8β/((β+1) + √(β²+14β+1)))
//     unknown noise:          τ = ω(β) · median(σ_i),        ω(β) = λ*(β) / √μ_β,
//   with μ_β the median of the Marchenko–Pastur law of ratio β, computed by adaptive quadrature of the
//   MP density and bisection on the CDF (not the cubic fit); β = min(m,n)/max(m,n) or forced to 1 as
//   in the aDMDc reference code (ω(1) = 2.8584, λ*(1) = 4/√3);
//   Hankel-singular-value threshold: keep σ_i > fraction · σ_1 (BMD, seed 003 Sec. 3.3).
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"

namespace snaprom {

struct RankSelectionOptions {
  enum class Rule { kFixed, kEnergy, kGavishDonohoKnownNoise, kGavishDonohoUnknownNoise, kHsvFraction };
  enum class Beta {
    kAspectRatio,  // β = min(m, n) / max(m, n) (Gavish–Donoho)
    kOne,          // β = 1, as the aDMDc reference code does whatever the shape
  };
  Rule rule = Rule::kFixed;
  // kFixed: the rank (clamped to the number of values, with a warning).
  Eigen::Index fixed_rank = 10;
  // kEnergy: fraction in (0, 1] of Σσ² to capture.
  double energy_fraction = 0.99;
  // kGavishDonohoKnownNoise: standard deviation of the i.i.d. noise of each matrix entry (> 0).
  double noise_sigma = 0.0;
  Beta beta = Beta::kAspectRatio;
  // > 0: this aspect ratio β ∈ (0, 1] instead of the one `beta` selects.
  double beta_value = 0.0;
  // kHsvFraction: keep σ_i > hsv_fraction · σ_1, hsv_fraction in [0, 1).
  double hsv_fraction = 1e-3;
  // Bounds applied after the rule (a warning when they change the rank); max_rank = 0: no cap.
  Eigen::Index min_rank = 1;
  Eigen::Index max_rank = 0;
  void validate() const;  // OptionError naming field, value and rule
};

struct RankSelection {
  Eigen::Index rank = 0;
  double threshold = 0.0;    // σ cut-off used (values > threshold kept); 0 for kFixed / kEnergy
  double beta = 1.0;         // aspect ratio used by the Gavish–Donoho rules
  double energy_kept = 0.0;  // Σ_{i≤r} σ_i² / Σ σ_i² over the values given
  std::string rule;  // "fixed", "energy", "gavish_donoho_known", "gavish_donoho_unknown", "hsv_fraction"
  Warnings warnings;
  std::string summary() const;
};

// `sigma`: singular values in decreasing order of an m × n matrix (the unknown-noise rule needs all
// min(m, n) of them for the median; the others accept a leading subset). Throws InputError for
// unsorted, negative or non-finite values or a size above min(m, n).
RankSelection selectRank(const Eigen::Ref<const Eigen::VectorXd>& sigma, Eigen::Index m, Eigen::Index n,
                         const RankSelectionOptions& options);

// λ*(β), 0 < β ≤ 1 (Gavish & Donoho 2014 eq. (11)).
double gavishDonohoLambda(double beta);
// Median μ_β of the Marchenko–Pastur distribution with ratio 0 < β ≤ 1, support [(1−√β)², (1+√β)²].
double marchenkoPasturMedian(double beta);
// ω(β) = λ*(β) / √μ_β (Gavish & Donoho 2014 eq. (12)).
double gavishDonohoOmega(double beta);
// Their cubic fit ω(β) ≈ 0.56β³ − 0.95β² + 1.82β + 1.43 (for comparison only).
double gavishDonohoOmegaApprox(double beta);

}  // namespace snaprom
