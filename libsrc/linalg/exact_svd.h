#pragma once
// Exact thin SVD of a dense matrix: LAPACK dgesdd (divide and conquer, through LAPACKE when the
// build has it), Eigen's BDCSVD / JacobiSVD, or LAPACK's bidiagonal route for all singular values
// with only the leading vectors (kLeading). The reference the randomized SVD is checked against,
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
    // All singular values, only the leading `vectors` singular vectors (LAPACK; BDCSVD when the
    // build has no LAPACKE): a Householder QR (dgeqrf) of the long side first when one side is at
    // least 1.6× the other, dgebrd of the square factor, every σ of the bidiagonal by dbdsqr (dqds,
    // high relative accuracy), the leading vectors by dbdsvdx (dbdsdc when that fails) back-
    // transformed by dormbr/dormqr. Backward stable like gesdd; O(mn²) for the QR + O(n³) for the
    // bidiagonalization, no O(n³) work for vectors nobody uses.
    kLeading,
  };
  Method method = Method::kAuto;
  // Number of leading triplets returned; 0 = all min(m, n).
  Eigen::Index rank = 0;
  // Compute U / V (thin). When false the factor is returned empty.
  bool compute_u = true;
  bool compute_v = true;
  // Number of leading singular vectors in U / V; -1 = as many as singular values. S always has
  // `rank` (or all) values. Other methods compute all vectors and truncate.
  Eigen::Index vectors = -1;
  void validate() const;  // OptionError naming field, value and rule
};

// True when this build calls LAPACK through LAPACKE (EIGEN_USE_LAPACKE).
bool lapackAvailable();

// Thin SVD A = U diag(S) Vᵀ truncated to options.rank. Throws InputError for non-finite entries or
// rank > min(m, n) or vectors > the number of values; NumericalError when the decomposition does
// not converge. U and V have min(vectors, rank) columns when `vectors` >= 0.
SvdResult exactSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, const ExactSvdOptions& options = {});

// The kLeading factorization kept (QR of the long side, dgebrd, every σ by dqds): the singular
// values at construction, any number of leading vectors later without a second reduction (BMD forms
// its Hankel vectors from the factorization its HSVs came from). Without LAPACKE it holds a full
// BDCSVD. Immutable after construction; vectors() may be called from several threads.
class LeadingSvd {
 public:
  // InputError for NaN/Inf entries, NumericalError when LAPACK fails.
  explicit LeadingSvd(const Eigen::Ref<const Eigen::MatrixXd>& A);
  const Eigen::VectorXd& singularValues() const { return s_; }  // all min(m, n), decreasing
  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  // The leading k left (U, m × k) and right (V, n × k) singular vectors; a null pointer skips that
  // side. InputError when k exceeds min(m, n); fallbacks are reported in `warnings`.
  void vectors(Eigen::Index k, Eigen::MatrixXd* U, Eigen::MatrixXd* V, Warnings* warnings = nullptr) const;

 private:
  Eigen::Index rows_ = 0, cols_ = 0;
  bool flip_ = false, qr_ = false;  // B = Aᵀ; QR of B before the bidiagonalization
  Eigen::MatrixXd B_, C_;           // QR reflectors of B (qr_), dgebrd output
  Eigen::VectorXd tau_, tauq_, taup_, d_, e_, s_;
};

}  // namespace snaprom
