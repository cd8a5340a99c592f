#pragma once
// DMDc (Proctor, Brunton, Kutz 2016) and its algebraic form aDMDc (Fonzi, Brunton, Fasel 2020),
// seed 003 eqs. (4)–(8), at one grid point:
//   Ω = [X0; U0 (; U1)] ≈ Ũ Σ̃ Ṽᵀ truncated at r̃,  X1 ≈ Û Σ̂ V̂ᵀ truncated at n_z,
//   F = ÛᵀX1 Ṽ Σ̃⁻¹ Ũ₁ᵀ Û,  G = ÛᵀX1 Ṽ Σ̃⁻¹ Ũ₂ᵀ,  L = ÛᵀX1 Ṽ Σ̃⁻¹ Ũ₃ᵀ,
// evaluated right to left so the n_x × n_x operator of eq. (6) is never formed. The reduced state is
// z = Ûᵀ x̃ (x̂ = Û z + x̄). Outputs: a least-squares head [H D P] = Y0 [ÛᵀX0; U0; U1]⁺, or a known
// output map y = C x̂ + D u + P u⁺ (H = C Û), or none (H = 0).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/snapshot_set.h"
#include "lpv/local_model.h"
#include "rom/rom_common.h"

namespace snaprom {

enum class DmdcTruncation {
  order_plus_offset,  // r̃ = n_z + truncation_offset (seed 003 Sec. 4.2 heuristic, offset 10)
  fixed,              // r̃ = truncation
  gavish_donoho,      // optimal hard threshold ω(β)·median(σ) (aDMDc reference code: β = 1)
  at_least_fixed,     // r̃ = max(n_z, truncation): the seed authors' FlexWingROM code (truncation 40)
};
const char* toString(DmdcTruncation t);
DmdcTruncation dmdcTruncationFromString(const std::string& s);

enum class DmdcOutput { head, known_map, none };
const char* toString(DmdcOutput o);
DmdcOutput dmdcOutputFromString(const std::string& s);

struct DmdcOptions {
  // n_z (rank of the POD basis Û of X1). 0: Gavish–Donoho on the singular values of X1 with
  // `gd_beta` (how the aDMDc reference code picks 173 for the 60 m/s data).
  int order = 10;
  DmdcTruncation truncation_rule = DmdcTruncation::order_plus_offset;
  int truncation = 0;          // r̃ for `fixed`, lower bound for `at_least_fixed`
  int truncation_offset = 10;  // for `order_plus_offset`
  // Gavish–Donoho aspect ratio β ∈ (0, 1]; 0 uses the matrix's own min/max dimension ratio.
  // The reference code passes β = 1 (square Σ of the economy SVD).
  double gd_beta = 1.0;
  bool algebraic = true;  // aDMDc: U1 in Ω and the L term; false: plain DMDc
  DmdcOutput output = DmdcOutput::head;
  // Known output map (output = known_map): y = C x̂ + D u + P u⁺ in deviations; D, P may be empty.
  Eigen::MatrixXd output_C, output_D, output_P;
  double regression_rtol = -1.0;  // pinv tolerance of the output head
  void validate() const;
};

// One local DMDc model with its basis.
struct DmdcLocal {
  Eigen::MatrixXd Uhat;             // n_x × n_z POD basis of X1
  LocalModel model;                 // F, G, L, H, D, P, trims, zbar = Ûᵀx̄
  int truncation_rank = 0;          // r̃
  int order = 0;                    // n_z
  Eigen::VectorXd omega_sv, x1_sv;  // singular values of Ω and X1
  // Per input row of Ω (U0 rows, then U1 rows): share ‖Ω_i Ṽ Ṽᵀ‖² / ‖Ω_i‖² of the row kept by the
  // rank-r̃ truncation of eq. (4). Near 0, the channel is (almost) dropped from Ω and G (L) cannot
  // be identified for it; warning "inputs_truncated" below kInputShareWarning (1 = zero row).
  Eigen::VectorXd input_share_kept;
};

// Below this kept share of an input row of Ω the fit warns "inputs_truncated": the truncated Ω then
// represents less of the channel than it drops.
inline constexpr double kInputShareWarning = 0.5;

// Factorizations of one point reused by every order of a sweep.
class DmdcPoint {
 public:
  // Computes the SVDs of Ω and X1 once: every singular value, and singular vectors for orders up
  // to `max_order` (with its r̃; ≤ 0: all vectors, needed for n_z = 0 and for the Gavish–Donoho r̃
  // which always gets all Ω vectors). Throws InputError on inconsistent sizes / NaN.
  DmdcPoint(const SnapshotSet& snapshots, const DmdcOptions& options, std::string what = "point",
            int max_order = 0);
  // Model of order nz (0: the options' rule). Throws InputError when n_z or r̃ exceed the ranks or
  // the vectors computed for `max_order`.
  // Appends to `result` only warnings, truncation_rank, regression_rank / _columns / _residual,
  // spectral_radius and point_singular_values (admdc.cc merges per-point results field by field).
  DmdcLocal fit(int nz, RomResult& result) const;
  const Eigen::VectorXd& omegaSingularValues() const { return omega_.s; }
  const Eigen::VectorXd& x1SingularValues() const { return x1_.s; }
  int gavishDonohoOmegaRank() const;
  int gavishDonohoX1Rank() const;

 private:
  const SnapshotSet& s_;
  DmdcOptions o_;
  std::string what_;
  struct Svd {
    Eigen::MatrixXd U, V;
    Eigen::VectorXd s;
    int rank = 0;
  } omega_, x1_;
  Eigen::VectorXd input_row_norm2_;  // ‖Ω_i‖² of the input rows of Ω
  Eigen::Index omega_rows_ = 0;
  int ruleTruncation(int nz) const;  // r̃ of the rule before clipping to rank(Ω)
};

// Single-point convenience.
DmdcLocal fitDmdc(const SnapshotSet& snapshots, const DmdcOptions& options, RomResult* result = nullptr);

}  // namespace snaprom
