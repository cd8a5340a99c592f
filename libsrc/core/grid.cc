#include "core/grid.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace snaprom {

const char* toString(OutOfGrid policy) {
  switch (policy) {
    case OutOfGrid::error:
      return "error";
    case OutOfGrid::clamp:
      return "clamp";
    case OutOfGrid::extrapolate:
      return "extrapolate";
  }
  return "error";
}

OutOfGrid outOfGridFromString(const std::string& s) {
  if (s == "error") return OutOfGrid::error;
  if (s == "clamp") return OutOfGrid::clamp;
  if (s == "extrapolate") return OutOfGrid::extrapolate;
  throw OptionError("out_of_grid", s, "expected error, clamp or extrapolate");
}

namespace {
std::string rowString(const Eigen::MatrixXd& m, Eigen::Index i) {
  std::ostringstream os;
  os << "[";
  for (Eigen::Index c = 0; c < m.cols(); ++c) os << (c ? ", " : "") << m(i, c);
  os << "]";
  return os.str();
}
}  // namespace

Grid::Grid(Eigen::MatrixXd points, std::vector<std::string> parameter_names, const std::string& what)
    : points_(std::move(points)), names_(std::move(parameter_names)) {
  if (points_.rows() < 1 || points_.cols() < 1)
    throw InputError(what + ": grid has " + std::to_string(points_.rows()) + " points of " +
                     std::to_string(points_.cols()) + " parameters; need at least 1 × 1");
  if (!names_.empty() && static_cast<Eigen::Index>(names_.size()) != points_.cols())
    throw InputError(what + ": " + std::to_string(names_.size()) +
                     " parameter names for n_rho = " + std::to_string(points_.cols()));
  if (names_.empty())
    for (Eigen::Index c = 0; c < points_.cols(); ++c)
      names_.push_back(points_.cols() == 1 ? "rho" : "rho" + std::to_string(c));
  for (Eigen::Index i = 0; i < points_.rows(); ++i)
    for (Eigen::Index c = 0; c < points_.cols(); ++c)
      if (!std::isfinite(points_(i, c)))
        throw InputError(what + ": grid point " + std::to_string(i) + " has non-finite value " +
                         rowString(points_, i));
  for (Eigen::Index i = 1; i < points_.rows(); ++i) {
    const auto a = points_.row(i - 1), b = points_.row(i);
    int cmp = 0;
    for (Eigen::Index c = 0; c < points_.cols() && cmp == 0; ++c)
      cmp = a(c) < b(c) ? -1 : (a(c) > b(c) ? 1 : 0);
    if (cmp == 0)
      throw InputError(what + ": duplicate grid value " + rowString(points_, i) + " at points " +
                       std::to_string(i - 1) + " and " + std::to_string(i));
    if (cmp > 0)
      throw InputError(what + ": grid values not sorted: point " + std::to_string(i) + " " +
                       rowString(points_, i) + " follows " + rowString(points_, i - 1));
  }
  axes_.resize(points_.cols());
  for (Eigen::Index c = 0; c < points_.cols(); ++c) {
    std::vector<double> v(points_.col(c).data(), points_.col(c).data() + points_.rows());
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    axes_[c] = v;
  }
}

Grid Grid::fromValues(const std::vector<double>& values, const std::string& name) {
  Eigen::MatrixXd p(values.size(), 1);
  for (std::size_t i = 0; i < values.size(); ++i) p(i, 0) = values[i];
  return Grid(p, {name});
}

bool Grid::isRectilinear() const {
  if (points_.cols() == 1) return true;
  std::size_t prod = 1;
  for (const auto& a : axes_) prod *= a.size();
  return prod == static_cast<std::size_t>(points_.rows());  // sorted + unique + count ⇒ full product
}

std::vector<std::pair<Eigen::Index, double>> Grid::weights(double rho, OutOfGrid policy,
                                                           bool* outside) const {
  Eigen::VectorXd r(1);
  r(0) = rho;
  return weights(r, policy, outside);
}

std::vector<std::pair<Eigen::Index, double>> Grid::weights(const Eigen::Ref<const Eigen::VectorXd>& rho,
                                                           OutOfGrid policy, bool* outside) const {
  if (rho.size() != points_.cols())
    throw InputError("grid interpolation: rho has " + std::to_string(rho.size()) +
                     " entries, grid has n_rho = " + std::to_string(points_.cols()));
  if (!isRectilinear())
    throw InputError("grid interpolation: the " + std::to_string(points_.rows()) +
                     "-point grid is not rectilinear (tensor product); scattered grids are not supported");
  if (outside) *outside = false;
  const Eigen::Index d = points_.cols();
  // Per axis: lower index and fraction.
  std::vector<std::size_t> lo(d);
  std::vector<double> t(d);
  for (Eigen::Index c = 0; c < d; ++c) {
    const auto& a = axes_[c];
    double r = rho(c);
    if (!std::isfinite(r)) throw InputError("grid interpolation: " + names_[c] + " is not finite");
    const bool out = r < a.front() || r > a.back();
    if (out) {
      if (outside) *outside = true;
      if (policy == OutOfGrid::error) {
        std::ostringstream os;
        os << "parameter " << names_[c] << " = " << r << " outside the grid [" << a.front() << ", "
           << a.back() << "] (use clamp or extrapolate)";
        throw InputError(os.str());
      }
      if (policy == OutOfGrid::clamp) r = std::clamp(r, a.front(), a.back());
    }
    if (a.size() == 1) {
      lo[c] = 0;
      t[c] = 0.0;
      continue;
    }
    std::size_t i = std::upper_bound(a.begin(), a.end(), r) - a.begin();
    i = std::clamp<std::size_t>(i, 1, a.size() - 1) - 1;
    lo[c] = i;
    t[c] = (r - a[i]) / (a[i + 1] - a[i]);
  }
  // Point index of a multi-index on the lexicographically sorted full product.
  auto indexOf = [&](const std::vector<std::size_t>& idx) {
    Eigen::Index k = 0;
    for (Eigen::Index c = 0; c < d; ++c) k = k * static_cast<Eigen::Index>(axes_[c].size()) + idx[c];
    return k;
  };
  std::vector<std::pair<Eigen::Index, double>> w;
  const std::size_t corners = std::size_t(1) << d;
  for (std::size_t m = 0; m < corners; ++m) {
    std::vector<std::size_t> idx(d);
    double wt = 1.0;
    bool skip = false;
    for (Eigen::Index c = 0; c < d; ++c) {
      const bool up = (m >> c) & 1u;
      if (axes_[c].size() == 1) {
        if (up) skip = true;
        idx[c] = 0;
        continue;
      }
      idx[c] = lo[c] + (up ? 1 : 0);
      wt *= up ? t[c] : 1.0 - t[c];
    }
    if (skip || wt == 0.0) continue;
    w.emplace_back(indexOf(idx), wt);
  }
  if (w.empty()) w.emplace_back(indexOf(lo), 1.0);
  return w;
}

Eigen::Index Grid::find(const Eigen::Ref<const Eigen::VectorXd>& rho, double tol) const {
  if (rho.size() != points_.cols()) return -1;
  for (Eigen::Index i = 0; i < points_.rows(); ++i) {
    bool eq = true;
    for (Eigen::Index c = 0; c < points_.cols() && eq; ++c) {
      const double scale = std::max(1.0, std::abs(axes_[c].back() - axes_[c].front()));
      eq = std::abs(points_(i, c) - rho(c)) <= tol * scale;
    }
    if (eq) return i;
  }
  return -1;
}

}  // namespace snaprom
