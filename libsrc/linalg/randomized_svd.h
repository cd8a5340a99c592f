#pragma once
// Randomized truncated SVD on a matrix-free operator (Halko, Martinsson, Tropp 2011, SIAM Rev. 53:
// Alg. 4.1 range finder with the subspace iteration of Alg. 4.3/4.4, then Alg. 5.1 direct SVD):
//   Ω ~ N(0,1)^{n×l}, l = k + p;  W = Ω;  q times: W = orth(Aᵀ(A W));
//   Y = A W, Q = orth(Y) = Y R⁻¹;  Bᵀ = AᵀQ = (AᵀY) R⁻¹;  B = Ũ Σ Vᵀ;  U = Q Ũ.
// 2q + 2 products with l columns, in q + 1 fused steps Y = A W, Z = AᵀY (one pass over an
// in-memory matrix with the AVX-512 kernel of linalg/skinny_products.h, LinearOperator::applyNormal
// for in-memory, stacked multi-point and HDF5-streamed snapshot sets, linalg/linear_operator.h).
// Orthonormalised once per application of AᵀA while the conditioning allows it, after every
// product otherwise (fused_power_steps below; spans are the same as Alg. 4.4's in exact arithmetic).
// Expected error (HMT eq. 1.11 / Cor. 10.10): E‖A − UΣVᵀ‖ ≲ (1 + 4√(2 min(m,n)/(k−1)))^{1/(2q+1)} σ_{k+1}.
// Orthonormalisation by CholeskyQR2 (Fukaya, Nakatsukasa, Yanagisawa, Yamamoto 2014: two passes of
// R = chol(YᵀY), Y ← Y R⁻¹, all SYRK/TRSM, BLAS-3) with a Householder QR fallback when Y is too
// ill-conditioned for it (cond(Y) ≳ u^{-1/2}); the l × l and n × l factors stay small.
// Deterministic for a given seed, independent of the OpenMP thread count (counter-based sketch,
// fixed order of operations, fixed row chunks in the kernel).
#include <Eigen/Dense>
#include <cstdint>

#include "linalg/linear_operator.h"
#include "linalg/svd_result.h"

namespace snaprom {

struct RandomizedSvdOptions {
  // Target rank k (number of triplets returned), 1 ≤ k ≤ min(m, n).
  Eigen::Index rank = 10;
  // Oversampling p: the sketch has l = min(k + p, min(m, n)) columns. HMT §4.2 recommend p = 5…10;
  // larger p tightens the error bound at the cost of wider products.
  Eigen::Index oversampling = 10;
  // Subspace (power) iterations q (HMT Alg. 4.4; see fused_power_steps for where it
  // re-orthonormalises): the error factor over σ_{k+1} shrinks like ^{1/(2q+1)}; each iteration
  // costs two products (one pass over an in-memory matrix with the fused kernel, two otherwise).
  int power_iterations = 2;
  // Seed of the Gaussian sketch (linalg/gaussian_sketch.h). Same seed → bit-identical result.
  std::uint64_t seed = 20111212;
  // Power iterations on the residual A − UΣVᵀ to estimate its 2-norm after the fit (two passes
  // each; 0 = no estimate). The estimate is a lower bound that converges from below.
  int error_estimate_iterations = 0;
  // Warn ("not_decayed") when σ_l / σ_k of the sketch exceeds this: the spectrum has not decayed
  // over the oversampling columns, so the trailing triplets may be inaccurate (raise q or p).
  double decay_warning_ratio = 0.9;
  // Orthonormalisation of the m × l and n × l blocks (sketch, power iterations, projection).
  enum class Orthonormalisation {
    kCholeskyQr2,  // CholeskyQR2, Householder when its Gram matrix is too ill-conditioned (default)
    kHouseholder,  // Householder QR every time (LAPACK dgeqrf + dorgqr when available)
  };
  Orthonormalisation orthonormalisation = Orthonormalisation::kCholeskyQr2;
  // Mixed precision (in-memory matrix overload only; operators warn "single_precision_off"): the
  // 2q + 1 range-finder products run in float32 (SGEMM, twice the DGEMM rate) on a float copy of A
  // (m·n·4 extra bytes, one extra pass to convert), orthonormalisation and the final projection
  // B = QᵀA stay in double, so U, Σ, V are the double Rayleigh–Ritz approximation on a range found
  // in single precision. Float round-off (≈ 6e-8 ‖A‖₂) then limits the range only below
  // σ_l ≈ single_precision_min_ratio · σ_1: when the first sketch shows σ_l/σ_1 below that, the
  // power iterations switch back to double (warning "single_precision_off"). Default off. Runs the
  // per-product schedule on BLAS: slower than the double default where the AVX-512 kernel runs.
  bool single_precision_iterations = false;
  double single_precision_min_ratio = 1e-3;
  // Fused power steps (double precision): each application of AᵀA is two products with no
  // orthonormalisation in between, Y = A W, Z = AᵀY, then W = orth(Z) (between HMT Alg. 4.3, no
  // normalisation, and Alg. 4.4, normalisation after every product; span(AᵀQ) = span(AᵀY) for
  // Q = Y R⁻¹). Both products of a step then run in one pass over an in-memory A
  // (linalg/skinny_products.h), and the final Bᵀ = AᵀQ = (AᵀY) R⁻¹ comes from the last step's
  // pass, so the orthonormalisations are of n × l blocks except one m × l. Unnormalised, round-off
  // perturbs the subspace by ≈ u·cond(Z) instead of u·cond(Z)^{1/2}: the steps stay fused while
  // cond(Z) ≤ fused_condition_limit (u·1e6 ≈ 2e-10 relative), the remaining iterations then
  // orthonormalise after every product (warning "power_steps_unfused"), and when cond(R)² of the
  // final Y = Q R exceeds the limit Bᵀ = AᵀQ is recomputed by one more pass.
  bool fused_power_steps = true;
  double fused_condition_limit = 1e6;
  // In-memory matrices and DenseOperator: products by the built-in AVX-512 kernel when the CPU
  // has it (linalg/skinny_products.h; 2-3x the narrow-DGEMM rate of OpenBLAS's AVX2 kernels on
  // the bench machine, bench/README.md); false, or no AVX-512F, = BLAS GEMMs. Other operators'
  // fused steps call LinearOperator::applyNormal (one pass where the operator implements it).
  bool native_kernel = true;
  void validate() const;  // OptionError naming field, value and rule
};

// Throws InputError when rank > min(m, n) or the operator is empty, OptionError for bad options.
SvdResult randomizedSvd(const LinearOperator& A, const RandomizedSvdOptions& options);
SvdResult randomizedSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, const RandomizedSvdOptions& options);

// Orthonormal basis of the column space of Y (m × l, m ≥ l) by Householder QR: the thin Q factor.
Eigen::MatrixXd orthonormalBasis(const Eigen::Ref<const Eigen::MatrixXd>& Y);

// Thin QR Y = Q R (m × l, m ≥ l; Q orthonormal, R upper triangular l × l) by CholeskyQR2. Returns
// false, leaving Q and R unspecified, when Y is too ill-conditioned for it: a Cholesky breakdown,
// or a first pass whose Q₁ has ‖Q₁ᵀQ₁ − I‖_F > 0.1 (then the second pass would not restore
// orthogonality to round-off; Yamamoto et al. 2015 show O(u) orthogonality and residual below that).
bool choleskyQr2(const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::MatrixXd& Q, Eigen::MatrixXd& R);

// Power-iteration estimate of ‖A − U diag(S) Vᵀ‖₂ (HMT §4.3 style a posteriori check), starting
// from a seeded Gaussian vector; `iterations` steps of two operator passes each.
double residualNormEstimate(const LinearOperator& A, const Eigen::Ref<const Eigen::MatrixXd>& U,
                            const Eigen::Ref<const Eigen::VectorXd>& S,
                            const Eigen::Ref<const Eigen::MatrixXd>& V, int iterations, std::uint64_t seed);

}  // namespace snaprom
