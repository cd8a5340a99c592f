#include "gramian/detail/dense_numerics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"
#include "linalg/lyapunov.h"

namespace snaprom::internal {

ExactSvdOptions bdcSvdOptions(bool want_v) {
  ExactSvdOptions o;
  o.method = ExactSvdOptions::Method::kBdcSvd;
  o.compute_v = want_v;
  return o;
}

ExactSvdOptions leadingSvdOptions(Eigen::Index vectors, bool want_u, bool want_v) {
  ExactSvdOptions o;
  o.method = ExactSvdOptions::Method::kLeading;
  o.vectors = vectors;
  o.compute_u = want_u;
  o.compute_v = want_v;
  return o;
}

RegressionOptions pinvOptions(double rtol) {
  RegressionOptions o;
  o.rank_tolerance = rtol;
  return o;
}

// Both forward to linalg/lyapunov.h (real-Schur Bartels–Stewart, residual-checked). Stability is
// checked by the callers (model_gramian.cc names the point and the spectral radius).
Eigen::MatrixXd solveStein(const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  LyapunovOptions o;
  o.require_stable = false;
  return solveDiscreteLyapunov(A, Q, o).X;
}

Eigen::MatrixXd solveLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  LyapunovOptions o;
  o.require_stable = false;
  return solveContinuousLyapunov(A, Q, o).X;
}

Eigen::MatrixXd psdFactor(const Eigen::Ref<const Eigen::MatrixXd>& X, double rtol, double* min_ratio) {
  const Eigen::Index n = X.rows();
  if (n == 0) {
    if (min_ratio) *min_ratio = 0;
    return Eigen::MatrixXd(0, 0);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (X + X.transpose()));
  const Eigen::VectorXd& lam = es.eigenvalues();  // increasing
  const double lmax = lam(n - 1);
  if (min_ratio) *min_ratio = lmax > 0 ? lam(0) / lmax : -1.0;
  if (!(lmax > 0)) return Eigen::MatrixXd(n, 0);
  Eigen::Index keep = 0;
  while (keep < n && lam(n - 1 - keep) > rtol * lmax) ++keep;
  Eigen::MatrixXd L(n, keep);
  for (Eigen::Index i = 0; i < keep; ++i)
    L.col(i) = es.eigenvectors().col(n - 1 - i) * std::sqrt(lam(n - 1 - i));
  return L;
}

double spectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.size() == 0) return 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

bool allFinite(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  return M.allFinite();
}

}  // namespace snaprom::internal
