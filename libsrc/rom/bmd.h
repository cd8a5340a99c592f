#pragma once
// Balanced Mode Decomposition (Iannelli, Fasel, Smith 2021; seed 003 Algorithm 1, Sec. 3.4), the
// data-driven parameter-varying oblique projection of seed 002 Sec. III:
//   per point j: H_j = L_cᵀ L_o, Ũ = first n_z left singular vectors of H_j, block = first n_z left
//   singular vectors of L_c Ũ (optionally × diag(σ_1..σ_nz), seed 002 eq. (25));
//   V = first n_z left singular vectors of the stacked blocks (fixed basis space);
//   thin QR L_oᵀV = Q R, W_j = L_o Q R⁻ᵀ (parameter-varying test space, W_jᵀV = I);
//   [F G L; H D P]_j = [W_jᵀX1; Y0][W_jᵀX0; U0; U1]⁺, z̄_j = W_jᵀ x̄_j.
// Only n_x × (n_z n_g) matrices are formed. The model is state consistent (x̂ = x̄(ρ) + V z).
#include <vector>

#include "gramian/gramian_factors.h"
#include "rom/rom_common.h"

namespace snaprom {

struct BmdOptions {
  // n_z. 0: from the HSV threshold (the largest count over the grid, seed 003 Sec. 3.3).
  int order = 10;
  // Used when order = 0: keep σ_i > hsv_threshold · σ_1 at each point.
  double hsv_threshold = 0.0;
  bool hsv_weighting = false;     // weight blocks by their HSVs (seed 002 eq. (25))
  bool algebraic = true;          // L and P terms
  double regression_rtol = -1.0;  // pinv tolerance; < 0: MATLAB pinv default (authors)
  // R of the thin QR with rcond below this: W_j is ill-conditioned (L_o nearly orthogonal to V).
  double test_space_rcond = 1e-10;
  void validate() const;
};

// n_z from the HSV threshold: max over points of #{σ_i > threshold · σ_1}.
int bmdOrderFromHsv(const std::vector<GramianFactors>& gramians, double threshold);

// Fit at options.order (or the HSV-threshold order). `gramians[j]` are the factors of point j.
// Throws InputError when n_z exceeds the rank of some H_j or the sizes disagree; NumericalError
// when a test space cannot be formed (singular R).
RomFit fitBmd(const RomData& data, const std::vector<GramianFactors>& gramians, const BmdOptions& options);
// One SVD of every H_j, then per order the cheap n_x × n_z steps.
RomSweep fitBmdSweep(const RomData& data, const std::vector<GramianFactors>& gramians,
                     const BmdOptions& options, const std::vector<int>& orders);

// The projection part alone (Algorithm 1 lines 1–18) for given factors: V and the W_j.
struct BmdProjection {
  Eigen::MatrixXd V;               // n_x × n_z
  std::vector<Eigen::MatrixXd> W;  // per point n_x × n_z, W_jᵀ V = I
  Eigen::VectorXd basis_singular_values;
  std::vector<Eigen::VectorXd> hsv;
  std::vector<double> biorthogonality_error;  // ‖W_jᵀV − I‖_max
  Warnings warnings;
};
BmdProjection bmdProjection(const std::vector<GramianFactors>& gramians, int nz,
                            const BmdOptions& options = {});

namespace internal {
// Algorithm 1 lines 12–18 from LoTV = L_oᵀV (m_o × n_z): thin QR L_oᵀV = Q R, returns K = Q R⁻ᵀ
// (m_o × n_z) with W = L_o K. Throws / warns as bmdTestSpaceTranspose; the out-of-core fit
// streams L_oᵀV and L_o K over row blocks of L_o.
Eigen::MatrixXd bmdTestSpaceCoefficients(const Eigen::Ref<const Eigen::MatrixXd>& LoTV, std::size_t j,
                                         const BmdOptions& options, Warnings& warnings);
// Algorithm 1 lines 12–18 at point j: thin QR L_oᵀV = Q R, returns Wᵀ = R⁻¹ Qᵀ L_oᵀ (W = L_o Q R⁻ᵀ,
// WᵀV = I). The out-of-core fit passes L_o and V in a point's POD coordinates. Throws
// NumericalError when R is singular (rcond ≤ test_space_rcond), warns when rcond < 1e-6.
Eigen::MatrixXd bmdTestSpaceTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Lo,
                                      const Eigen::Ref<const Eigen::MatrixXd>& V, std::size_t j,
                                      const BmdOptions& options, Warnings& warnings);
}  // namespace internal

}  // namespace snaprom
