#include "lpv/lpv_model.h"

#include <cstdio>

#include "core/error.h"
#include "lpv/interpolation.h"

namespace snaprom {

const char* toString(Interpolation i) {
  switch (i) {
    case Interpolation::linear:
      return "linear";
    case Interpolation::monotone_cubic:
      return "monotone_cubic";
  }
  return "linear";
}

Interpolation interpolationFromString(const std::string& s) {
  if (s == "linear") return Interpolation::linear;
  if (s == "monotone_cubic" || s == "pchip") return Interpolation::monotone_cubic;
  throw OptionError("interpolation", s, "expected linear or monotone_cubic");
}

namespace {
void checkShape(const Eigen::MatrixXd& m, Eigen::Index r, Eigen::Index c, const std::string& what,
                bool optional = false) {
  if (optional && m.size() == 0) return;
  if (m.rows() != r || m.cols() != c)
    throw InputError(what + ": " + std::to_string(m.rows()) + " × " + std::to_string(m.cols()) +
                     ", expected " + std::to_string(r) + " × " + std::to_string(c));
}
}  // namespace

void LpvModel::validate() const {
  if (points.empty()) throw InputError("LPV model has no grid points");
  if (static_cast<Eigen::Index>(points.size()) != grid.size())
    throw InputError("LPV model has " + std::to_string(points.size()) + " local models for " +
                     std::to_string(grid.size()) + " grid points");
  const Eigen::Index nz_ = nz(), nu_ = nu(), ny_ = ny();
  const bool alg = algebraic();
  for (std::size_t j = 0; j < points.size(); ++j) {
    const auto& p = points[j];
    const std::string w = "points/" + std::to_string(j);
    checkShape(p.F, nz_, nz_, w + "/F");
    checkShape(p.G, nz_, nu_, w + "/G");
    checkShape(p.H, ny_, nz_, w + "/H");
    checkShape(p.D, ny_, nu_, w + "/D");
    checkShape(p.L, nz_, nu_, w + "/L", !alg);
    checkShape(p.P, ny_, nu_, w + "/P", !alg);
    if (p.zbar.size() != nz_ || p.ubar.size() != nu_ || p.ybar.size() != ny_)
      throw InputError(w + ": trims have sizes " + std::to_string(p.zbar.size()) + "/" +
                       std::to_string(p.ubar.size()) + "/" + std::to_string(p.ybar.size()) +
                       ", expected n_z/n_u/n_y = " + std::to_string(nz_) + "/" + std::to_string(nu_) + "/" +
                       std::to_string(ny_));
  }
  const Eigen::Index nx_ = points.front().xbar.size();
  const Eigen::Index nw_ = points.front().W.rows();
  for (std::size_t j = 0; j < points.size(); ++j) {
    const auto& p = points[j];
    const std::string w = "points/" + std::to_string(j);
    if (p.xbar.size() != nx_)
      throw InputError(w + "/xbar has " + std::to_string(p.xbar.size()) + " entries, points/0/xbar has " +
                       std::to_string(nx_) + " (store it at every point or at none)");
    if (p.W.size() > 0 || nw_ > 0) checkShape(p.W, nw_, nz_, w + "/W");
    if (!p.zbar.allFinite() || !p.F.allFinite() || !p.G.allFinite() || !p.H.allFinite() || !p.D.allFinite() ||
        !p.L.allFinite() || !p.P.allFinite())
      throw InputError(w + ": non-finite entries in the local model");
  }
  if (V.size() > 0 && nx_ > 0 && V.rows() != nx_)
    throw InputError("basis/V has " + std::to_string(V.rows()) +
                     " rows, xbar has n_x = " + std::to_string(nx_));
  if (V.size() > 0 && nw_ > 0 && V.rows() != nw_)
    throw InputError("basis/V has " + std::to_string(V.rows()) + " rows, W has n_x = " + std::to_string(nw_));
  if (!point_ids.empty() && point_ids.size() != points.size())
    throw InputError("LPV model has " + std::to_string(point_ids.size()) + " point ids for " +
                     std::to_string(points.size()) + " grid points");
  if (V.size() > 0 && V.cols() != nz_)
    throw InputError("basis/V has " + std::to_string(V.cols()) +
                     " columns, expected n_z = " + std::to_string(nz_));
}

LocalModel LpvModel::at(double rho) const {
  Eigen::VectorXd r(1);
  r(0) = rho;
  return at(r);
}

LocalModel LpvModel::at(const Eigen::Ref<const Eigen::VectorXd>& rho) const {
  return at(rho, nullptr);
}

LocalModel LpvModel::at(const Eigen::Ref<const Eigen::VectorXd>& rho, bool* outside) const {
  LpvInterpolator interp(*this);
  LocalModel m;
  const bool out = interp.evaluate(rho, m, out_of_grid);
  if (outside) *outside = out;
  return m;
}

std::string LpvModel::pointId(Eigen::Index j) const {
  if (j >= 0 && j < static_cast<Eigen::Index>(point_ids.size()) && !point_ids[j].empty()) return point_ids[j];
  char buf[32];
  std::snprintf(buf, sizeof buf, "P%03d", static_cast<int>(j));
  return buf;
}

}  // namespace snaprom
