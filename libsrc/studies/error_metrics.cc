#include "studies/error_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace snaprom {

Eigen::VectorXd relativeErrorPercent(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                     const Eigen::Ref<const Eigen::MatrixXd>& yhat,
                                     const Eigen::Ref<const Eigen::MatrixXd>& ybar) {
  if (y.rows() != yhat.rows() || y.cols() != yhat.cols())
    throw InputError("error metric: prediction is " + std::to_string(yhat.rows()) + " × " +
                     std::to_string(yhat.cols()) + ", reference " + std::to_string(y.rows()) + " × " +
                     std::to_string(y.cols()));
  if (ybar.rows() != y.rows() || (ybar.cols() != 1 && ybar.cols() != y.cols()))
    throw InputError("error metric: trim has " + std::to_string(ybar.rows()) + " × " +
                     std::to_string(ybar.cols()) + " entries for " + std::to_string(y.rows()) + " outputs");
  Eigen::VectorXd e(y.rows());
  for (Eigen::Index i = 0; i < y.rows(); ++i) {
    const double num = (y.row(i) - yhat.row(i)).norm();
    const double den =
        ybar.cols() == 1 ? (y.row(i).array() - ybar(i, 0)).matrix().norm() : (y.row(i) - ybar.row(i)).norm();
    e(i) = den > 0 ? 100.0 * num / den : std::numeric_limits<double>::quiet_NaN();
  }
  return e;
}

double medianOfFinite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace snaprom
