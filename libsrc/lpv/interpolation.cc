#include "lpv/interpolation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "lpv/lpv_model.h"

namespace snaprom {

namespace {

double sgn(double v) {
  return (v > 0) - (v < 0);
}

// Fritsch & Butland (1984) end-point formula with the Fritsch–Carlson (1980) limiter: the
// one-sided three-point estimate, set to 0 if it has the wrong sign and limited to 3·secant when
// the secants change sign (SciPy's PchipInterpolator._edge_case).
double edgeSlope(double h0, double h1, double m0, double m1) {
  double d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
  if (sgn(d) != sgn(m0)) return 0.0;
  if (sgn(m0) != sgn(m1) && std::abs(d) > 3 * std::abs(m0)) return 3 * m0;
  return d;
}

using LocalMember = Eigen::MatrixXd LocalModel::*;
using LocalVecMember = Eigen::VectorXd LocalModel::*;
const LocalMember kMatrices[] = {&LocalModel::F, &LocalModel::G, &LocalModel::L,
                                 &LocalModel::H, &LocalModel::D, &LocalModel::P};
const LocalVecMember kVectors[] = {&LocalModel::zbar, &LocalModel::ubar, &LocalModel::ybar,
                                   &LocalModel::xbar};

template <typename T>
void blend(const std::vector<LocalModel>& pts, const std::vector<LocalModel>& slopes, T LocalModel::*member,
           const InterpolationStencil& s, LocalModel& out) {
  const T& ref = pts[s.index.front()].*member;
  T& o = out.*member;
  if (ref.size() == 0) {
    if (o.size() != 0) o.resize(0, 0);
    return;
  }
  if (o.rows() != ref.rows() || o.cols() != ref.cols()) o.resize(ref.rows(), ref.cols());
  o.setZero();
  for (std::size_t i = 0; i < s.index.size(); ++i) {
    if (s.value_weight[i] != 0.0) o.noalias() += s.value_weight[i] * (pts[s.index[i]].*member);
    if (s.slope_weight[i] != 0.0) o.noalias() += s.slope_weight[i] * (slopes[s.index[i]].*member);
  }
}

// Entry-wise PCHIP slopes of one member over all grid points.
template <typename T>
void memberSlopes(const std::vector<double>& axis, const std::vector<LocalModel>& pts, T LocalModel::*member,
                  std::vector<LocalModel>& slopes) {
  const Eigen::Index n = static_cast<Eigen::Index>(pts.size());
  const T& ref = pts.front().*member;
  const Eigen::Index m = ref.size();
  if (m == 0) return;
  Eigen::MatrixXd Y(n, m);
  for (Eigen::Index j = 0; j < n; ++j) {
    const T& v = pts[j].*member;
    Y.row(j) = Eigen::Map<const Eigen::RowVectorXd>(v.data(), m);
  }
  const Eigen::Map<const Eigen::VectorXd> x(axis.data(), n);
  const Eigen::MatrixXd D = pchipSlopes(x, Y);
  for (Eigen::Index j = 0; j < n; ++j) {
    T& s = slopes[j].*member;
    s.resize(ref.rows(), ref.cols());
    Eigen::Map<Eigen::RowVectorXd>(s.data(), m) = D.row(j);
  }
}

}  // namespace

Eigen::MatrixXd pchipSlopes(const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  const Eigen::Index n = x.size();
  if (n < 2) throw InputError("pchip: need at least 2 abscissae, got " + std::to_string(n));
  if (Y.rows() != n)
    throw InputError("pchip: " + std::to_string(Y.rows()) + " data rows for " + std::to_string(n) +
                     " abscissae");
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(x(i) > x(i - 1)))
      throw InputError("pchip: abscissae not strictly increasing at index " + std::to_string(i));
  Eigen::MatrixXd D(n, Y.cols());
  const Eigen::VectorXd h = x.tail(n - 1) - x.head(n - 1);
  for (Eigen::Index c = 0; c < Y.cols(); ++c) {
    Eigen::VectorXd m(n - 1);
    for (Eigen::Index k = 0; k + 1 < n; ++k) m(k) = (Y(k + 1, c) - Y(k, c)) / h(k);
    if (n == 2) {
      D(0, c) = D(1, c) = m(0);
      continue;
    }
    for (Eigen::Index k = 1; k + 1 < n; ++k) {
      // Fritsch–Butland weighted harmonic mean of the neighbouring secants; 0 at local extrema.
      if (m(k - 1) * m(k) <= 0) {
        D(k, c) = 0.0;
      } else {
        const double w1 = 2 * h(k) + h(k - 1), w2 = h(k) + 2 * h(k - 1);
        D(k, c) = (w1 + w2) / (w1 / m(k - 1) + w2 / m(k));
      }
    }
    D(0, c) = edgeSlope(h(0), h(1), m(0), m(1));
    D(n - 1, c) = edgeSlope(h(n - 2), h(n - 3), m(n - 2), m(n - 3));
  }
  return D;
}

double pchipInterpolate(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& y, double xq) {
  const Eigen::MatrixXd d = pchipSlopes(x, y);
  const Eigen::Index n = x.size();
  xq = std::clamp(xq, x(0), x(n - 1));
  Eigen::Index i = std::upper_bound(x.data(), x.data() + n, xq) - x.data();
  i = std::clamp<Eigen::Index>(i, 1, n - 1) - 1;
  const double hh = x(i + 1) - x(i), t = (xq - x(i)) / hh;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * y(i) + (t3 - 2 * t2 + t) * hh * d(i, 0) + (-2 * t3 + 3 * t2) * y(i + 1) +
         (t3 - t2) * hh * d(i + 1, 0);
}

LpvInterpolator::LpvInterpolator(const LpvModel& model) : model_(model) {
  model.validate();
  if (model.grid.dimension() == 1) {
    axis_.resize(model.grid.size());
    for (Eigen::Index j = 0; j < model.grid.size(); ++j) axis_[j] = model.grid.value(j);
  }
  if (model.interpolation == Interpolation::monotone_cubic) {
    if (model.grid.dimension() != 1)
      throw InputError("monotone_cubic interpolation needs a 1-D grid (n_rho = 1); this grid has n_rho = " +
                       std::to_string(model.grid.dimension()) + " (use linear)");
    if (model.grid.size() >= 2) {
      slopes_.resize(model.points.size());
      for (auto m : kMatrices) memberSlopes(axis_, model.points, m, slopes_);
      for (auto v : kVectors) memberSlopes(axis_, model.points, v, slopes_);
      bool all_w = true;
      for (const auto& p : model.points)
        all_w = all_w && p.W.size() > 0 && p.W.size() == model.points[0].W.size();
      if (all_w) memberSlopes(axis_, model.points, &LocalModel::W, slopes_);
    }
  }
}

void LpvInterpolator::stencil(const Eigen::Ref<const Eigen::VectorXd>& rho, OutOfGrid policy,
                              InterpolationStencil& s) const {
  s.clear();
  const Eigen::Index ng = model_.grid.size();
  if (model_.grid.dimension() != 1 || ng == 1) {
    bool outside = false;
    const auto w = model_.grid.weights(rho, policy, &outside);
    for (const auto& [i, wt] : w) {
      s.index.push_back(i);
      s.value_weight.push_back(wt);
      s.slope_weight.push_back(0.0);
    }
    s.outside = outside;
    return;
  }
  if (rho.size() != 1)
    throw InputError("interpolation: rho has " + std::to_string(rho.size()) + " entries, grid has n_rho = 1");
  double r = rho(0);
  if (!std::isfinite(r))
    throw InputError("interpolation: " + model_.grid.parameterNames()[0] + " is not finite");
  const double lo = axis_.front(), hi = axis_.back();
  const bool cubic = model_.interpolation == Interpolation::monotone_cubic;
  if (r < lo || r > hi) {
    s.outside = true;
    if (policy == OutOfGrid::error) {
      std::ostringstream os;
      os << "parameter " << model_.grid.parameterNames()[0] << " = " << r << " outside the grid [" << lo
         << ", " << hi << "] (use clamp or extrapolate)";
      throw InputError(os.str());
    }
    if (policy == OutOfGrid::clamp) r = std::clamp(r, lo, hi);
    if (policy == OutOfGrid::extrapolate && cubic) {
      const Eigen::Index e = r < lo ? 0 : ng - 1;
      s.index.push_back(e);
      s.value_weight.push_back(1.0);
      s.slope_weight.push_back(r - axis_[e]);
      return;
    }
  }
  Eigen::Index i = std::upper_bound(axis_.begin(), axis_.end(), r) - axis_.begin();
  i = std::clamp<Eigen::Index>(i, 1, ng - 1) - 1;
  const double h = axis_[i + 1] - axis_[i], t = (r - axis_[i]) / h;
  if (!cubic) {
    s.index.push_back(i);
    s.value_weight.push_back(1.0 - t);
    s.slope_weight.push_back(0.0);
    s.index.push_back(i + 1);
    s.value_weight.push_back(t);
    s.slope_weight.push_back(0.0);
    return;
  }
  // Cubic Hermite basis on [x_i, x_{i+1}].
  const double t2 = t * t, t3 = t2 * t;
  s.index.push_back(i);
  s.value_weight.push_back(2 * t3 - 3 * t2 + 1);
  s.slope_weight.push_back((t3 - 2 * t2 + t) * h);
  s.index.push_back(i + 1);
  s.value_weight.push_back(-2 * t3 + 3 * t2);
  s.slope_weight.push_back((t3 - t2) * h);
}

bool LpvInterpolator::evaluate(const Eigen::Ref<const Eigen::VectorXd>& rho, LocalModel& out,
                               OutOfGrid policy, bool with_test_space) const {
  stencil(rho, policy, scratch_);
  const auto& s = scratch_;
  const auto& pts = model_.points;
  // Slope weights are nonzero only for monotone_cubic, where slopes_ is filled.
  const auto& sl = slopes_.empty() ? pts : slopes_;
  if (slopes_.empty())
    for (double w : s.slope_weight)
      if (w != 0.0) throw Error("LpvInterpolator: slope weight without slopes (internal)");
  for (auto m : kMatrices) blend(pts, sl, m, s, out);
  for (auto v : kVectors) blend(pts, sl, v, s, out);
  if (with_test_space) {
    bool all_w = true;
    for (Eigen::Index i : s.index) all_w = all_w && pts[i].W.size() > 0;
    if (all_w && (slopes_.empty() || slopes_[s.index.front()].W.size() > 0))
      blend(pts, sl, &LocalModel::W, s, out);
    else
      out.W.resize(0, 0);
  }
  return s.outside;
}

}  // namespace snaprom
