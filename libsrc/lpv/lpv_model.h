#pragma once
// Gridded LPV model: grid + one LocalModel per grid point sharing one reduced state (docs/design.md §6),
// optional fixed basis V (x̂ = x̄(ρ) + V z) and per-point test spaces. Simulation along a parameter
// trajectory follows seed 003 eq. (20). The aDMDc bank is *not* an LpvModel (no common state).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "lpv/local_model.h"

namespace snaprom {

enum class Interpolation { linear, monotone_cubic };
const char* toString(Interpolation i);
Interpolation interpolationFromString(const std::string& s);

struct LpvModel {
  std::string method;  // "bmd", "iorom", "dmdc", "oblique_projection", ...
  double dt = 0.0;     // 0: continuous time
  Grid grid;
  std::vector<LocalModel> points;  // one per grid point, same n_z, n_u, n_y
  Eigen::MatrixXd V;               // fixed basis n_x × n_z (optional)
  Interpolation interpolation = Interpolation::linear;
  OutOfGrid out_of_grid = OutOfGrid::error;
  std::string options_json;  // everything that produced it (stored as the `options` attribute)
  Warnings warnings;
  // Group names under /points in the model file, one per grid point (empty: "P000", "P001", ...).
  std::vector<std::string> point_ids;

  Eigen::Index nz() const { return points.empty() ? 0 : points.front().nz(); }
  Eigen::Index nu() const { return points.empty() ? 0 : points.front().nu(); }
  Eigen::Index ny() const { return points.empty() ? 0 : points.front().ny(); }
  bool algebraic() const { return !points.empty() && points.front().algebraic(); }
  bool hasBasis() const { return V.size() > 0; }

  // Throws InputError if sizes are inconsistent across points or with the grid.
  void validate() const;

  // Local model interpolated at rho (matrices and trims; W and hsv are left empty) with
  // `interpolation` and `out_of_grid` (lpv/interpolation.h). `outside` (optional) is set when rho
  // lies outside the grid range (clamped or extrapolated: callers should warn).
  LocalModel at(const Eigen::Ref<const Eigen::VectorXd>& rho) const;
  LocalModel at(double rho) const;
  LocalModel at(const Eigen::Ref<const Eigen::VectorXd>& rho, bool* outside) const;

  // Id of grid point j (point_ids[j] or "P%03d").
  std::string pointId(Eigen::Index j) const;
};

}  // namespace snaprom
