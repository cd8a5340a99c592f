#pragma once
// Exact thin SVD of a dense matrix: LAPACK dgesdd (divide and conquer, through LAPACKE when the
// build has it) or Eigen's BDCSVD / JacobiSVD. The reference the randomized SVD is checked against,
// and the default below a size threshold (linalg/svd.h).
#include <Eigen/Dense>

#include "linalg/svd_result.h"

namespace snaprom {

struct ExactSvdOptions {
  enum class Method {
    kAuto,    // gesdd when LAPACKE is available (lapackAvailable()), else BDCSVD
    kGesdd,   // LAPACK dgesdd; InputError when the build has no LAPACKE
    kBdcSvd,  // Eigen BDCSVD (divide and conquer, Jacobi below 16 columns)
    kJacobi,  // Eigen JacobiSVD (Eigen maps it to LAPACK dgesvd when the build uses LAPACKE)
  };
  Method method = Method::kAuto;
  // Number of leading triplets returned; 0 = all min(m, n).
  Eigen::Index rank = 0;
  // Compute U / V (thin). When false the factor is returned empty.
  bool compute_u = true;
  bool compute_v = true;
  void validate() const;  // OptionError naming field, value and rule
};

// True when this build calls LAPACK through LAPACKE (EIGEN_USE_LAPACKE).
bool lapackAvailable();

// Thin SVD A = U diag(S) Vᵀ truncated to options.rank. Throws InputError for non-finite entries or
// rank > min(m, n); NumericalError when the decomposition does not converge.
SvdResult exactSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, const ExactSvdOptions& options = {});

}  // namespace snaprom
