#pragma once
// Linear least squares X = argmin ‖Y − X Z‖_F (+ λ‖X‖_F²) for the regressions of the ROM algorithms
// (seed 003 eq. (6): [A B] = X₁ [X₀; U₀]⁺), with regressors in the rows of Z (r × N) and samples in
// columns. Solved through the thin SVD Z = U Σ Vᵀ, X = Y V Σ⁺ Uᵀ with an explicit rank tolerance
// (min-norm solution when Z is rank deficient), or through Eigen's complete orthogonal decomposition
// of Zᵀ. Optional Tikhonov: X = Y V diag(σ/(σ² + λ)) Uᵀ = Y Zᵀ (Z Zᵀ + λI)⁻¹.
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"

namespace snaprom {

struct RegressionOptions {
  enum class Method {
    kSvd,                 // thin SVD of Z; reports all singular values
    kCompleteOrthogonal,  // Eigen CompleteOrthogonalDecomposition of Zᵀ (faster for N ≫ r); reports |diag R|
  };
  Method method = Method::kSvd;
  // Singular values (or |R_ii|) ≤ rank_tolerance · σ_1 are treated as zero. < 0 selects MATLAB
  // pinv's default max(r, N) · eps(σ_1), the tolerance of the seed authors' code.
  double rank_tolerance = -1.0;
  // Tikhonov λ ≥ 0 (on the squared scale, minimises ‖Y − XZ‖_F² + λ‖X‖_F²); SVD method only.
  double tikhonov = 0.0;
  void validate() const;  // OptionError naming field, value and rule
};

struct RegressionResult {
  Eigen::MatrixXd X;                // p × r
  Eigen::Index rank = 0;            // singular values kept
  Eigen::Index full_rank = 0;       // min(r, N)
  Eigen::VectorXd singular_values;  // of Z (SVD) or |diag R| of the COD (decreasing)
  double tolerance = 0.0;           // absolute cut-off used
  double relative_residual = 0.0;   // ‖Y − X Z‖_F / ‖Y‖_F (0 when Y = 0)
  double condition = 0.0;           // σ_1 / σ_rank of the kept part
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

// Y is p × N, Z is r × N. Throws InputError for mismatched sample counts or non-finite data.
RegressionResult leastSquares(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                              const Eigen::Ref<const Eigen::MatrixXd>& Z,
                              const RegressionOptions& options = {});

// MATLAB's eps(x): the spacing of doubles at |x| (2^(e − 52) for |x| in [2^e, 2^(e+1))).
double matlabEps(double x);

}  // namespace snaprom
