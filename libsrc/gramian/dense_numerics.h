#pragma once
// Small dense kernels shared by gramian/ and rom/ (snaprom::internal, not part of the public API).
// They stand in for linalg/{randomized_svd,rank_selection,regression,lyapunov}.h until those land;
// every caller goes through these functions so the switch is one file.
#include <Eigen/Dense>
#include <string>

namespace snaprom::internal {

// Thin SVD M = U diag(s) Vᵀ with singular values in decreasing order (Eigen BDCSVD).
struct ThinSvd {
  Eigen::MatrixXd U, V;
  Eigen::VectorXd s;
};
ThinSvd thinSvd(const Eigen::Ref<const Eigen::MatrixXd>& M, bool want_v = true);

// Gavish–Donoho optimal hard threshold coefficient ω(β) for unknown noise (Gavish, Donoho 2014,
// eq. for ω(β) = λ*(β) / sqrt(μ_β), μ_β the Marchenko–Pastur median), 0 < β ≤ 1. The threshold is
// ω(β) · median(σ). ω(1) = 2.8582…
double gavishDonohoOmega(double beta);
// Number of singular values strictly above ω(β) · median(s) (s sorted decreasingly).
int gavishDonohoRank(const Eigen::Ref<const Eigen::VectorXd>& s, double beta);

// Least squares Θ = T Φ⁺ through the SVD of Φ (regressors in rows, samples in columns), with
// singular values below rtol·σ_max treated as zero; rtol < 0 selects MATLAB pinv's default
// max(rows, cols)·eps. Reports the rank used, the singular values and the relative residual
// ‖T − ΘΦ‖_F / ‖T‖_F.
struct LeastSquares {
  Eigen::MatrixXd Theta;
  Eigen::VectorXd sv;
  int rank = 0;
  double relative_residual = 0.0;
};
LeastSquares solveLeastSquares(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                               const Eigen::Ref<const Eigen::MatrixXd>& T, double rtol = -1.0);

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
