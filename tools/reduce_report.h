#pragma once
// The report of `snaprom reduce --report DIR` (issue 7, SPEC §10 "norms and comparisons"), in the style
// of `compare` (libsrc/report: report.md + self-contained report.html + one CSV per table + one SVG per
// figure): pole maps and pole migration over the grid before/after reduction, the pointwise ν-gap
// (seed 000 eq. 33) over frequency at the grid points and the midpoints and its maximum over the grid,
// σ_max Bode plots of full and reduced model (and of their difference) at chosen points, tables of the
// per-point figures, the rate-bounded stability certificate when computed, and a table naming the paper
// and equation every check implements. Also writes the raw data files poles.csv, nu_gap.csv and
// bode_sigma_max.csv.
#include <Eigen/Dense>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/progress.h"
#include "lpv/lpv_model.h"
#include "mor/rate_stability.h"
#include "mor/state_space.h"

namespace snaprom::cli {

struct ReduceReportInput {
  std::string method, dataset, summary;  // summary: the algorithms' summary() lines
  std::vector<std::string> ids;          // point ids of the (kept) grid points
  Grid grid;                             // the (kept) grid
  std::vector<StateSpace> full;          // full-order models at those points
  LpvModel model;                        // the reduced model (one point per grid point)
  double wmin = 0.01, wmax = 1000.0;     // rad/s; discrete time: wmax is capped at π/dt
  Eigen::Index frequencies = 200;
  std::vector<std::string> bode_points;            // ids; empty: first, middle and last point
  const RateStabilityResult* stability = nullptr;  // seed 002 Sec. III-C test of the reduced model
  Progress progress;                               // the frequency sweeps (mor/reduction_check.h)
  std::vector<Eigen::VectorXcd> poles_full;        // optional: eigenvalues of `full`, one per point
  bool refined_grid = false;                       // modal: grid refined by seed 000 Sec. 3.4 step 2
};

// Writes the report into `dir` and returns its headline figures (max ν-gap at grid points and
// midpoints, largest entry jump, unstable frozen reduced models). Throws FileError / InputError.
nlohmann::json writeReduceReport(const ReduceReportInput& in, const std::filesystem::path& dir);

}  // namespace snaprom::cli
