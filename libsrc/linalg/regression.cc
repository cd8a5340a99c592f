#include "linalg/regression.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "linalg/exact_svd.h"

namespace snaprom {

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

double matlabEps(double x) {
  x = std::abs(x);
  if (!std::isfinite(x)) return std::numeric_limits<double>::quiet_NaN();
  if (x < std::numeric_limits<double>::min()) return std::numeric_limits<double>::denorm_min();
  int e = 0;
  std::frexp(x, &e);  // x = f · 2^e, f ∈ [0.5, 1)
  return std::ldexp(1.0, e - 53);
}

void RegressionOptions::validate() const {
  if (!std::isfinite(rank_tolerance) || rank_tolerance >= 1.0)
    throw OptionError("rank_tolerance", num(rank_tolerance), "must be < 1 (negative: MATLAB pinv default)");
  if (!(tikhonov >= 0.0) || !std::isfinite(tikhonov))
    throw OptionError("tikhonov", num(tikhonov), "must be finite and >= 0");
  if (tikhonov > 0.0 && method != Method::kSvd)
    throw OptionError("tikhonov", num(tikhonov), "is supported by the SVD method only");
}

std::string RegressionResult::summary() const {
  std::ostringstream os;
  os << "least squares: X " << X.rows() << " x " << X.cols() << ", rank " << rank << " of " << full_rank
     << " (tolerance " << tolerance << ", condition " << condition << "), relative residual "
     << relative_residual;
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "]: " << w.message;
  return os.str();
}

RegressionResult leastSquares(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                              const Eigen::Ref<const Eigen::MatrixXd>& Z, const RegressionOptions& options) {
  options.validate();
  const Eigen::Index p = Y.rows(), N = Y.cols(), r = Z.rows();
  if (Z.cols() != N)
    throw InputError("leastSquares: Y has " + std::to_string(N) + " samples (columns) but Z has " +
                     std::to_string(Z.cols()));
  if (!Y.allFinite())
    throw InputError("leastSquares: Y (" + std::to_string(p) + " x " + std::to_string(N) + ") has NaN/Inf");
  if (!Z.allFinite())
    throw InputError("leastSquares: Z (" + std::to_string(r) + " x " + std::to_string(N) + ") has NaN/Inf");
  RegressionResult res;
  res.full_rank = std::min(r, N);
  res.X = Eigen::MatrixXd::Zero(p, r);
  if (res.full_rank == 0) return res;
  const double tol_factor = options.rank_tolerance < 0
                                ? double(std::max(r, N)) * std::numeric_limits<double>::epsilon()
                                : options.rank_tolerance;
  {
    ScopedTimer t(res.timings, "solve");
    if (options.method == RegressionOptions::Method::kSvd) {
      // Zᵀ = V Σ Uᵀ has the longer dimension first when N ≥ r (gesdd/BDCSVD of a tall matrix).
      const SvdResult svd = exactSvd(Z);
      res.singular_values = svd.S;
      const double s1 = svd.S(0);
      res.tolerance = options.rank_tolerance < 0 ? double(std::max(r, N)) * matlabEps(s1) : tol_factor * s1;
      while (res.rank < svd.S.size() && svd.S(res.rank) > res.tolerance) ++res.rank;
      const Eigen::Index k = res.rank;
      Eigen::VectorXd w(k);
      for (Eigen::Index i = 0; i < k; ++i) {
        const double s = svd.S(i);
        w(i) = options.tikhonov > 0 ? s / (s * s + options.tikhonov) : 1.0 / s;
      }
      res.X.noalias() = ((Y * svd.V.leftCols(k)) * w.asDiagonal()) * svd.U.leftCols(k).transpose();
      if (k > 0) res.condition = s1 / svd.S(k - 1);
    } else {
      const Eigen::MatrixXd Zt = Z.transpose();
      Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Zt.rows(), Zt.cols());
      cod.setThreshold(options.rank_tolerance < 0 ? tol_factor : options.rank_tolerance);
      cod.compute(Zt);
      res.rank = cod.rank();
      const Eigen::MatrixXd R = cod.matrixQTZ().topRows(res.full_rank).triangularView<Eigen::Upper>();
      res.singular_values = R.diagonal().cwiseAbs();
      res.tolerance = cod.threshold() * cod.maxPivot();
      res.X = cod.solve(Y.transpose()).transpose();
      if (res.rank > 0) res.condition = res.singular_values(0) / res.singular_values(res.rank - 1);
    }
  }
  const double nY = Y.norm();
  const double nR = (Y - res.X * Z).norm();
  res.relative_residual = nY > 0 ? nR / nY : nR;
  if (res.rank < res.full_rank)
    res.warnings.push_back({"rank_deficient", "regression: the regressors (" + std::to_string(r) + " rows, " +
                                                  std::to_string(N) + " snapshots) have numerical rank " +
                                                  std::to_string(res.rank) + " < " +
                                                  std::to_string(res.full_rank) + " (tolerance " +
                                                  num(res.tolerance) +
                                                  "): the data do not determine every coefficient; the "
                                                  "smallest (minimum-norm) solution is used"});
  if (res.rank > 0 && res.condition > 1e10)
    res.warnings.push_back(
        {"ill_conditioned", "regression: the regressors are ill-conditioned (condition number " +
                                num(res.condition) +
                                " > 1e10): the coefficients are sensitive to noise in the data"});
  return res;
}

}  // namespace snaprom
