#include "studies/error_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace snaprom {

std::string ErrorNormalisation::rule() const {
  std::ostringstream os;
  os << "relative error per output = ‖y − ŷ‖₂ / max(‖y − ȳ(ρ)‖₂, f·R·√M) in %, ȳ the output trim at the "
        "current parameter, M the samples compared";
  if (output_range.size() > 0)
    os << ", R the output's peak-to-peak range over the training runs of one grid point (largest over "
          "the grid), f = "
       << 100.0 * floor_fraction
       << " %: outputs the run hardly excites (rms response below f·R, e.g. 0 by symmetry) are measured "
          "against f·R instead of their own ~0 response";
  else
    os << " with no floor (the model stores no training output range): an output the run does not "
          "excite gives a meaningless ratio";
  return os.str();
}

RelativeError relativeError(const Eigen::Ref<const Eigen::MatrixXd>& y,
                            const Eigen::Ref<const Eigen::MatrixXd>& yhat,
                            const Eigen::Ref<const Eigen::MatrixXd>& ybar, const ErrorNormalisation& scale) {
  if (y.rows() != yhat.rows() || y.cols() != yhat.cols())
    throw InputError("error metric: prediction is " + std::to_string(yhat.rows()) + " × " +
                     std::to_string(yhat.cols()) + ", reference " + std::to_string(y.rows()) + " × " +
                     std::to_string(y.cols()));
  if (ybar.rows() != y.rows() || (ybar.cols() != 1 && ybar.cols() != y.cols()))
    throw InputError("error metric: trim has " + std::to_string(ybar.rows()) + " × " +
                     std::to_string(ybar.cols()) + " entries for " + std::to_string(y.rows()) + " outputs");
  if (scale.output_range.size() != 0 && scale.output_range.size() != y.rows())
    throw InputError("error metric: output range has " + std::to_string(scale.output_range.size()) +
                     " entries for " + std::to_string(y.rows()) + " outputs");
  if (!(scale.floor_fraction >= 0) || !std::isfinite(scale.floor_fraction))
    throw OptionError("floor_fraction", std::to_string(scale.floor_fraction), "must be a finite number >= 0");
  RelativeError e;
  e.percent.resize(y.rows());
  e.floored.assign(static_cast<std::size_t>(y.rows()), false);
  const double root_m = std::sqrt(static_cast<double>(y.cols()));
  for (Eigen::Index i = 0; i < y.rows(); ++i) {
    const double num = (y.row(i) - yhat.row(i)).norm();
    const double own =
        ybar.cols() == 1 ? (y.row(i).array() - ybar(i, 0)).matrix().norm() : (y.row(i) - ybar.row(i)).norm();
    const double floor =
        scale.output_range.size() ? scale.floor_fraction * std::abs(scale.output_range(i)) * root_m : 0.0;
    const double den = std::max(own, floor);
    e.floored[static_cast<std::size_t>(i)] = floor > own;
    e.percent(i) = den > 0 ? 100.0 * num / den : std::numeric_limits<double>::quiet_NaN();
  }
  return e;
}

Eigen::VectorXd relativeErrorPercent(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                     const Eigen::Ref<const Eigen::MatrixXd>& yhat,
                                     const Eigen::Ref<const Eigen::MatrixXd>& ybar) {
  return relativeError(y, yhat, ybar, ErrorNormalisation{}).percent;
}

void raiseToPeakToPeak(Eigen::VectorXd& range, const std::vector<Eigen::MatrixXd>& ys) {
  Eigen::VectorXd lo, hi;
  for (const auto& Y : ys) {
    if (Y.size() == 0) continue;
    if (lo.size() == 0) {
      lo = Y.rowwise().minCoeff();
      hi = Y.rowwise().maxCoeff();
    } else if (Y.rows() == lo.size()) {
      lo = lo.cwiseMin(Y.rowwise().minCoeff());
      hi = hi.cwiseMax(Y.rowwise().maxCoeff());
    } else {
      throw InputError("output range: runs with " + std::to_string(lo.size()) + " and " +
                       std::to_string(Y.rows()) + " outputs at one grid point");
    }
  }
  if (lo.size() == 0) return;
  const Eigen::VectorXd p2p = hi - lo;
  if (range.size() == 0) range = Eigen::VectorXd::Zero(p2p.size());
  if (range.size() != p2p.size())
    throw InputError("output range: grid points with " + std::to_string(range.size()) + " and " +
                     std::to_string(p2p.size()) + " outputs");
  range = range.cwiseMax(p2p);
}

Eigen::VectorXd trainingOutputRange(const Dataset& d, RunRole role) {
  Eigen::VectorXd range;
  for (const auto& p : d.points) {
    std::vector<Eigen::MatrixXd> ys;
    for (const Trajectory* r : p.runsWithRole(role))
      if (r->y.size() > 0) ys.push_back(r->y);
    raiseToPeakToPeak(range, ys);
  }
  if (range.size() == 0) range = Eigen::VectorXd::Zero(d.ny());
  return range;
}

double medianOfFinite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace snaprom
