// Shared option and size checks of the commands (declared in command.h; issue 20).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "command.h"
#include "core/error.h"
#include "core/memory_budget.h"
#include "io/atomic_file.h"
#include "studies/reduce_report.h"

namespace snaprom::cli {

namespace {
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

void checkReduceReportOptions(const std::string& dir, double wmin, double wmax) {
  checkOutputFolder(dir);
  ReduceReportOptions o;  // one rule for the CLI and the library (studies/reduce_report.h)
  o.wmin = wmin;
  o.wmax = wmax;
  o.validate();
}

void checkListedIds(const std::string& field, const std::string& list, const std::vector<std::string>& ids,
                    const std::string& file) {
  std::stringstream ss(list);
  for (std::string t; std::getline(ss, t, ',');) {
    bool found = false;
    for (const auto& id : ids) found = found || id == t;
    if (!found) {
      std::string all;
      for (const auto& id : ids) all += (all.empty() ? "" : ", ") + id;
      throw OptionError(field, t.empty() ? "\"\"" : t,
                        "not a grid point id of " + file + " (ids: " + all + ")");
    }
  }
}

int integerOption(const std::string& field, const std::string& text, double value) {
  if (!std::isfinite(value) || value != std::floor(value) || std::abs(value) > 1e9)
    throw OptionError(field, text, "the first number must be an integer (the filter order)");
  return static_cast<int>(value);
}

void checkMpcSize(int horizon, double duration, double dt, long nx, long nu, long ny) {
  const double qp = double(horizon) * double(std::max(nu, 1L));
  checkMemoryEstimate(4.0 * doubleArrayBytes(qp, qp), "mpc --horizon " + std::to_string(horizon),
                      "dense condensed QP of " + num(qp) + " variables");
  if (dt > 0) {
    const double steps = duration / dt + 1.0;
    checkMemoryEstimate(3.0 * doubleArrayBytes(double(nx + 2 * nu + 3 * ny), steps),
                        "mpc --duration " + num(duration),
                        num(steps) + " steps of dt = " + num(dt) + " s, n_x = " + std::to_string(nx));
  } else {
    // Before the plant exists: a lower bound (dt <= 1 s, at least 4 logged rows per step in 3 loops).
    checkMemoryEstimate(3.0 * doubleArrayBytes(4.0, duration + 1.0), "mpc --duration " + num(duration),
                        "at least " + num(duration + 1.0) + " steps (dt <= 1 s)");
  }
}

void checkSameSampleTime(double model_dt, const std::string& model, double data_dt, const std::string& data) {
  if (!(model_dt > 0) || !(data_dt > 0)) return;  // continuous-time model or no dt recorded
  if (std::abs(model_dt - data_dt) <= 1e-9 * std::max(model_dt, data_dt)) return;
  throw FileError(data, "",
                  "sample time dt = " + num(data_dt) + " s differs from dt = " + num(model_dt) +
                      " s of the model " + model + " (its discrete-time operators hold only at that dt)");
}

void checkFinitePrediction(const Eigen::MatrixXd& y, const Eigen::MatrixXd& rho, const std::string& model,
                           const std::string& run) {
  for (Eigen::Index k = 0; k < y.cols(); ++k) {
    if (y.col(k).allFinite()) continue;
    std::string r;
    if (k < rho.cols())
      for (Eigen::Index i = 0; i < rho.rows(); ++i) r += (i ? ", " : "") + num(rho(i, k));
    throw InputError(model + " on " + run + ": the prediction is not finite from sample " +
                     std::to_string(k) + " (rho = " + r +
                     "); the model diverged or extrapolated too far outside its grid "
                     "(try --out-of-grid clamp)");
  }
}

}  // namespace snaprom::cli
