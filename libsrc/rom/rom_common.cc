#include "rom/rom_common.h"

#include <algorithm>
#include <cstdint>
#include <sstream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

void RomData::validate() const {
  if (points.empty()) throw InputError("ROM data: no grid points");
  if (static_cast<Eigen::Index>(points.size()) != grid.size())
    throw InputError("ROM data: " + std::to_string(points.size()) + " snapshot sets for " +
                     std::to_string(grid.size()) + " grid points");
  const Eigen::Index nx_ = nx(), nu_ = nu(), ny_ = ny();
  for (std::size_t j = 0; j < points.size(); ++j) {
    const auto& s = points[j];
    const std::string w = internal::pointName(*this, j);
    if (s.nx() != nx_ || s.nu() != nu_ || s.ny() != ny_)
      throw InputError(w + ": snapshot sizes n_x/n_u/n_y = " + std::to_string(s.nx()) + "/" +
                       std::to_string(s.nu()) + "/" + std::to_string(s.ny()) + ", expected " +
                       std::to_string(nx_) + "/" + std::to_string(nu_) + "/" + std::to_string(ny_));
    if (s.pairs() < 1) throw InputError(w + ": no snapshot pairs");
    if (s.X1.cols() != s.pairs() || s.U1.cols() != s.pairs() || s.Y0.cols() != s.pairs() ||
        s.X0.cols() != s.pairs())
      throw InputError(w + ": snapshot matrices have different column counts");
    for (const auto& [m, name] : {std::pair<const Eigen::MatrixXd*, const char*>{&s.X0, "X0"},
                                  {&s.X1, "X1"},
                                  {&s.U0, "U0"},
                                  {&s.U1, "U1"},
                                  {&s.Y0, "Y0"}})
      if (!m->allFinite()) throw InputError(w + ": " + name + " contains NaN or Inf");
    if (s.trim.x.size() != nx_ || s.trim.u.size() != nu_ || s.trim.y.size() != ny_)
      throw InputError(w + ": trims missing or of the wrong size");
  }
}

RomData RomData::fromDataset(const Dataset& dataset, const SnapshotOptions& options, RunRole role) {
  RomData d;
  d.grid = dataset.grid();
  for (const auto& p : dataset.points) {
    const auto runs = p.runsWithRole(role);
    if (runs.empty()) throw InputError("points/" + p.id + ": no runs with role '" + toString(role) + "'");
    d.points.push_back(SnapshotSet::build(runs, p.trim ? &*p.trim : nullptr, options, "points/" + p.id));
  }
  d.validate();
  return d;
}

std::string RomResult::summary() const {
  std::ostringstream os;
  os.precision(4);
  os << method << " n_z = " << order << (algebraic ? " (algebraic: L, P terms)" : "") << ", "
     << spectral_radius.size() << " grid points";
  if (!regression_rank.empty()) {
    os << "; regression rank " << *std::min_element(regression_rank.begin(), regression_rank.end()) << ".."
       << *std::max_element(regression_rank.begin(), regression_rank.end()) << " of "
       << (regression_columns.empty() ? 0 : regression_columns.front());
  }
  if (!truncation_rank.empty())
    os << "; Ω truncation r̃ " << *std::min_element(truncation_rank.begin(), truncation_rank.end()) << ".."
       << *std::max_element(truncation_rank.begin(), truncation_rank.end());
  if (!regression_residual.empty())
    os << "; relative residual " << *std::min_element(regression_residual.begin(), regression_residual.end())
       << ".." << *std::max_element(regression_residual.begin(), regression_residual.end());
  if (!spectral_radius.empty())
    os << "; spectral radius " << *std::min_element(spectral_radius.begin(), spectral_radius.end()) << ".."
       << *std::max_element(spectral_radius.begin(), spectral_radius.end());
  double total = 0;
  for (const auto& t : timings) total += t.second;
  os << "; " << total << " s; " << warnings.size() << " warning(s)";
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "] " << w.message;
  return os.str();
}

std::string RomSweep::summary() const {
  std::ostringstream os;
  os << "sweep over " << orders.size() << " orders";
  if (!orders.empty()) os << " (" << orders.front() << ".." << orders.back() << ")";
  double total = 0;
  for (const auto& t : timings) total += t.second;
  for (const auto& f : fits)
    for (const auto& t : f.result.timings) total += t.second;
  os << ", " << total << " s in total; " << warnings.size() << " shared warning(s)";
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "] " << w.message;
  return os.str();
}

void annotatePointDiagnostics(LpvModel& m, const RomResult& r) {
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    auto& d = m.points[j].diagnostics;
    if (j < r.spectral_radius.size()) d.emplace("spectral_radius", r.spectral_radius[j]);
    if (j < r.regression_residual.size()) d.emplace("regression_residual", r.regression_residual[j]);
    if (j < r.regression_rank.size()) d.emplace("regression_rank", r.regression_rank[j]);
    if (j < r.truncation_rank.size()) d.emplace("truncation_rank", r.truncation_rank[j]);
  }
}

namespace internal {

std::string pointName(const RomData& data, std::size_t j) {
  std::ostringstream os;
  os << "point " << j;
  if (static_cast<Eigen::Index>(j) < data.grid.size()) {
    os << " (rho = ";
    const auto r = data.grid.point(static_cast<Eigen::Index>(j));
    for (Eigen::Index i = 0; i < r.size(); ++i) os << (i ? ", " : "") << r(i);
    os << ")";
  }
  return os.str();
}

void forEachPoint(std::size_t n, const std::function<void(std::size_t, RomResult&)>& f, RomResult& result) {
  std::vector<RomResult> part(n);
  parallelFor(n, [&](std::size_t j) { f(j, part[j]); });
  auto add = [](auto& dst, const auto& src) { dst.insert(dst.end(), src.begin(), src.end()); };
  for (std::size_t j = 0; j < n; ++j) {
    add(result.regression_rank, part[j].regression_rank);
    add(result.regression_columns, part[j].regression_columns);
    add(result.regression_residual, part[j].regression_residual);
    add(result.spectral_radius, part[j].spectral_radius);
    add(result.warnings, part[j].warnings);
  }
}

void checkOrders(const std::vector<int>& orders, const std::string& what) {
  if (orders.empty()) throw OptionError(what, "[]", "at least one order is needed");
  for (int o : orders)
    if (o < 1) throw OptionError(what, std::to_string(o), "must be >= 1");
}

LocalModel regressLocalModel(const Eigen::Ref<const Eigen::MatrixXd>& Z0,
                             const Eigen::Ref<const Eigen::MatrixXd>& Z1, const SnapshotSet& s,
                             bool algebraic, double rtol, const std::string& what, RomResult& result) {
  const Eigen::Index nz = Z0.rows(), nu = s.nu(), ny = s.ny(), np = s.pairs();
  const Eigen::Index nreg = nz + nu * (algebraic ? 2 : 1);
  Eigen::MatrixXd Phi(nreg, np), T(nz + ny, np);
  Phi.topRows(nz) = Z0;
  Phi.middleRows(nz, nu) = s.U0;
  if (algebraic) Phi.bottomRows(nu) = s.U1;
  T.topRows(nz) = Z1;
  T.bottomRows(ny) = s.Y0;
  const RegressionResult ls = leastSquares(T, Phi, internal::pinvOptions(rtol));
  LocalModel m;
  m.F = ls.X.topLeftCorner(nz, nz);
  m.G = ls.X.block(0, nz, nz, nu);
  m.H = ls.X.bottomLeftCorner(ny, nz);
  m.D = ls.X.block(nz, nz, ny, nu);
  if (algebraic) {
    m.L = ls.X.block(0, nz + nu, nz, nu);
    m.P = ls.X.block(nz, nz + nu, ny, nu);
  }
  m.ubar = s.trim.u;
  m.ybar = s.trim.y;
  m.xbar = s.trim.x;
  const double rho = spectralRadius(m.F);
  m.diagnostics["spectral_radius"] = rho;
  m.diagnostics["regression_rank"] = static_cast<double>(ls.rank);
  m.diagnostics["relative_residual"] = ls.relative_residual;
  result.regression_rank.push_back(static_cast<int>(ls.rank));
  result.regression_columns.push_back(static_cast<int>(nreg));
  result.regression_residual.push_back(ls.relative_residual);
  result.spectral_radius.push_back(rho);
  if (ls.rank < nreg) {
    std::ostringstream os;
    os << what << ": regression is rank deficient (rank " << ls.rank << " of " << nreg << " regressors [z; u"
       << (algebraic ? "; u⁺" : "") << "], " << np << " samples); the minimum-norm solution is used";
    result.warnings.push_back({"rank_deficient", os.str()});
  }
  if (!(rho < 1.0)) {
    std::ostringstream os;
    os << what << ": local model is not Schur stable (spectral radius " << rho << ")";
    result.warnings.push_back({"unstable_local_model", os.str()});
  }
  if (!ls.X.allFinite()) throw NumericalError(what + ": regression produced NaN or Inf");
  return m;
}

void fixColumnSigns(Eigen::Ref<Eigen::MatrixXd> V) {
  for (Eigen::Index c = 0; c < V.cols(); ++c) {
    double dot = 0.0;
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
      // splitmix64 of the row index → a weight in [0.5, 1.5)
      std::uint64_t z = static_cast<std::uint64_t>(i) + 0x9E3779B97F4A7C15ull;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      dot += (0.5 + static_cast<double>(z >> 11) * 0x1.0p-53) * V(i, c);
    }
    if (dot < 0.0) V.col(c) = -V.col(c);
  }
}

}  // namespace internal
}  // namespace snaprom
