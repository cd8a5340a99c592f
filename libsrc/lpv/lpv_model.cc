#include "lpv/lpv_model.h"

#include "core/error.h"

namespace snaprom {

const char* toString(Interpolation i) {
  switch (i) {
    case Interpolation::linear: return "linear";
    case Interpolation::monotone_cubic: return "monotone_cubic";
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
                       ", expected n_z/n_u/n_y = " + std::to_string(nz_) + "/" + std::to_string(nu_) +
                       "/" + std::to_string(ny_));
  }
  if (V.size() > 0 && V.cols() != nz_)
    throw InputError("basis/V has " + std::to_string(V.cols()) + " columns, expected n_z = " + std::to_string(nz_));
}

LocalModel LpvModel::at(double rho) const {
  Eigen::VectorXd r(1);
  r(0) = rho;
  return at(r);
}

LocalModel LpvModel::at(const Eigen::Ref<const Eigen::VectorXd>& rho) const {
  if (interpolation != Interpolation::linear)
    throw InputError("LpvModel::at: interpolation '" + std::string(toString(interpolation)) +
                     "' not implemented yet");
  const auto w = grid.weights(rho, out_of_grid);
  const LocalModel& p0 = points[w.front().first];
  LocalModel m;
  auto blend = [&](auto member) {
    using T = std::decay_t<decltype(p0.*member)>;
    T acc = T::Zero((p0.*member).rows(), (p0.*member).cols());
    if ((p0.*member).size() == 0) return acc;
    for (const auto& [idx, wt] : w) acc += wt * (points[idx].*member);
    return acc;
  };
  m.F = blend(&LocalModel::F);
  m.G = blend(&LocalModel::G);
  m.L = blend(&LocalModel::L);
  m.H = blend(&LocalModel::H);
  m.D = blend(&LocalModel::D);
  m.P = blend(&LocalModel::P);
  m.zbar = blend(&LocalModel::zbar);
  m.ubar = blend(&LocalModel::ubar);
  m.ybar = blend(&LocalModel::ybar);
  m.xbar = blend(&LocalModel::xbar);
  return m;
}

}  // namespace snaprom
