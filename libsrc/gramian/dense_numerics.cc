#include "gramian/dense_numerics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"
#include "linalg/lyapunov.h"

namespace snaprom::internal {

ThinSvd thinSvd(const Eigen::Ref<const Eigen::MatrixXd>& M, bool want_v) {
  ThinSvd out;
  if (M.size() == 0) {
    out.U.resize(M.rows(), 0);
    out.V.resize(M.cols(), 0);
    return out;
  }
  const unsigned flags =
      want_v ? (Eigen::ComputeThinU | Eigen::ComputeThinV) : static_cast<unsigned>(Eigen::ComputeThinU);
  Eigen::BDCSVD<Eigen::MatrixXd> svd(M, flags);
  out.U = svd.matrixU();
  if (want_v) out.V = svd.matrixV();
  out.s = svd.singularValues();
  return out;
}

namespace {
// Marchenko–Pastur CDF at x = a + (b − a)(1 − cos φ)/2, integrated in φ (smooth integrand even
// for β = 1 where the density has a 1/√x singularity at 0). Composite Simpson, n even.
double mpCdfPhi(double phi_end, double beta) {
  const double a = std::pow(1 - std::sqrt(beta), 2), b = std::pow(1 + std::sqrt(beta), 2);
  const double h2 = 0.5 * (b - a);
  auto g = [&](double phi) {
    const double x = a + h2 * (1 - std::cos(phi));
    const double s = std::sin(phi);
    if (x <= 0) return h2 / (M_PI * beta);  // φ → 0 limit when a = 0 (β = 1): sin²φ / x → 2 / h2
    return h2 * h2 * s * s / (2 * M_PI * beta * x);
  };
  const int n = 4000;
  const double h = phi_end / n;
  double acc = g(0) + g(phi_end);
  for (int i = 1; i < n; ++i) acc += (i % 2 ? 4.0 : 2.0) * g(i * h);
  return acc * h / 3.0;
}
}  // namespace

double gavishDonohoOmega(double beta) {
  if (!(beta > 0 && beta <= 1))
    throw OptionError("beta", std::to_string(beta), "Gavish–Donoho aspect ratio must be in (0, 1]");
  const double w = 8 * beta / (beta + 1 + std::sqrt(beta * beta + 14 * beta + 1));
  const double lambda = std::sqrt(2 * (beta + 1) + w);
  // Median of the MP law by bisection on φ.
  double lo = 0, hi = M_PI;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (mpCdfPhi(mid, beta) < 0.5 ? lo : hi) = mid;
  }
  const double a = std::pow(1 - std::sqrt(beta), 2), b = std::pow(1 + std::sqrt(beta), 2);
  const double median = a + 0.5 * (b - a) * (1 - std::cos(0.5 * (lo + hi)));
  return lambda / std::sqrt(median);
}

int gavishDonohoRank(const Eigen::Ref<const Eigen::VectorXd>& s, double beta) {
  if (s.size() == 0) return 0;
  std::vector<double> v(s.data(), s.data() + s.size());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  const double thr = gavishDonohoOmega(beta) * median;
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) r += s(i) > thr ? 1 : 0;
  return r;
}

LeastSquares solveLeastSquares(const Eigen::Ref<const Eigen::MatrixXd>& Phi,
                               const Eigen::Ref<const Eigen::MatrixXd>& T, double rtol) {
  if (Phi.cols() != T.cols())
    throw InputError("least squares: regressor has " + std::to_string(Phi.cols()) + " samples, target " +
                     std::to_string(T.cols()));
  LeastSquares out;
  // SVD of Φᵀ (tall: samples × regressors) gives Φ = V S Uᵀ.
  const ThinSvd svd = thinSvd(Phi.transpose());
  out.sv = svd.s;
  const double smax = svd.s.size() ? svd.s(0) : 0.0;
  const double tol = (rtol < 0 ? static_cast<double>(std::max(Phi.rows(), Phi.cols())) *
                                     std::numeric_limits<double>::epsilon()
                               : rtol) *
                     smax;
  int r = 0;
  while (r < svd.s.size() && svd.s(r) > tol && svd.s(r) > 0) ++r;
  out.rank = r;
  // Φᵀ = U S Vᵀ (U: samples × k, V: regressors × k) ⇒ Φ⁺ = U S⁻¹ Vᵀ, Θ = T U S⁻¹ Vᵀ.
  const Eigen::MatrixXd TU = T * svd.U.leftCols(r);  // n_t × r
  out.Theta = (TU * svd.s.head(r).cwiseInverse().asDiagonal()) * svd.V.leftCols(r).transpose();
  const double tn = T.norm();
  out.relative_residual = tn > 0 ? (T - out.Theta * Phi).norm() / tn : 0.0;
  return out;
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
