#include "core/dataset.h"

#include "core/error.h"

namespace snaprom {

std::vector<const Trajectory*> GridPoint::runsWithRole(RunRole role) const {
  std::vector<const Trajectory*> out;
  for (const auto& r : runs)
    if (r.role == role) out.push_back(&r);
  return out;
}

namespace {
template <typename F>
Eigen::Index firstSize(const Dataset& d, F f) {
  for (const auto& p : d.points)
    for (const auto& r : p.runs) {
      const Eigen::Index n = f(r);
      if (n > 0) return n;
    }
  for (const auto& r : d.sweeps) {
    const Eigen::Index n = f(r);
    if (n > 0) return n;
  }
  return 0;
}
}  // namespace

Eigen::Index Dataset::nx() const {
  Eigen::Index n = firstSize(*this, [](const Trajectory& r) { return r.x.rows(); });
  if (n == 0)
    for (const auto& p : points)
      if (p.model) return p.model->nx();
  return n;
}
Eigen::Index Dataset::nu() const {
  Eigen::Index n = firstSize(*this, [](const Trajectory& r) { return r.u.rows(); });
  if (n == 0)
    for (const auto& p : points)
      if (p.model) return p.model->nu();
  return n;
}
Eigen::Index Dataset::ny() const {
  Eigen::Index n = firstSize(*this, [](const Trajectory& r) { return r.y.rows(); });
  if (n == 0)
    for (const auto& p : points)
      if (p.model) return p.model->ny();
  return n;
}

Grid Dataset::grid() const {
  const Eigen::Index nr = points.empty() ? 0 : points.front().rho.size();
  Eigen::MatrixXd g(points.size(), nr);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].rho.size() != nr)
      throw InputError("points/" + points[i].id + ": rho has " + std::to_string(points[i].rho.size()) +
                       " entries, expected n_rho = " + std::to_string(nr));
    g.row(i) = points[i].rho.transpose();
  }
  return Grid(
      g,
      parameter_names.size() == static_cast<std::size_t>(nr) ? parameter_names : std::vector<std::string>{},
      "dataset grid");
}

}  // namespace snaprom
