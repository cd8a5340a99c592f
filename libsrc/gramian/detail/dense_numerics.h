#pragma once
// Small dense kernels shared by gramian/ and rom/ (snaprom::internal, not part of the public API).
// SVD, least squares and Gavish–Donoho come from linalg/ (exact_svd.h, regression.h,
// rank_selection.h); these are the options the callers share and the kernels linalg/ lacks.
#include <Eigen/Dense>
#include <string>

#include "core/threading.h"
#include "linalg/exact_svd.h"
#include "linalg/regression.h"

namespace snaprom::internal {

// Options of linalg's exactSvd (linalg/exact_svd.h) as gramian/ and rom/ call it: Eigen BDCSVD
// (the factorization these results were validated with), thin factors, V only when asked.
ExactSvdOptions bdcSvdOptions(bool want_v);
// Options of exactSvd for the fits that need every singular value (energies, ranks, HSVs) but only
// the leading `vectors` left (want_u) / right (want_v) singular vectors: method kLeading (LAPACK QR
// + bidiagonalization, dqds values; BDCSVD without LAPACKE), the same factorization to round-off.
ExactSvdOptions leadingSvdOptions(Eigen::Index vectors, bool want_u = true, bool want_v = false);

// One OpenBLAS thread for parallel per-point loops (core/threading.h).
using snaprom::SerialBlas;

// Options of linalg's leastSquares (linalg/regression.h) with the pinv tolerance `rtol` of the
// regressor options (< 0: MATLAB pinv's default max(rows, cols) · eps(σ_1)).
RegressionOptions pinvOptions(double rtol);

// Discrete Stein equation X = A X Aᵀ + Q and continuous Lyapunov equation A X + X Aᵀ + Q = 0
// (linalg/lyapunov.h, Bartels–Stewart, O(n³)). Throw NumericalError when the equation is singular
// (λ_i λ_j = 1, resp. λ_i + λ_j = 0). The result is symmetrised.
Eigen::MatrixXd solveStein(const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& Q);
Eigen::MatrixXd solveLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q);

// Factor L (n × r) with X ≈ L Lᵀ from the eigen-decomposition of a symmetric X, keeping the
// eigenvalues above rtol·λ_max. `min_ratio` returns λ_min / λ_max (negative: X is not PSD).
Eigen::MatrixXd psdFactor(const Eigen::Ref<const Eigen::MatrixXd>& X, double rtol, double* min_ratio);

// Largest |λ| of a square matrix (0 for an empty matrix).
double spectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& A);

// True when every entry is finite.
bool allFinite(const Eigen::Ref<const Eigen::MatrixXd>& M);

}  // namespace snaprom::internal
