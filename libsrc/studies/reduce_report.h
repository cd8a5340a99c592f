#pragma once
// The report of `snaprom reduce --report DIR` (issue 7, docs/design.md §10 "norms and comparisons"), in the
// style of `compare` (libsrc/report: report.md + self-contained report.html + one CSV per table + one SVG per
// figure): pole maps and pole migration over the grid before/after reduction, the pointwise ν-gap
// (seed 000 eq. 33) over frequency at the grid points and the midpoints and its maximum over the grid,
// σ_max Bode plots of full and reduced model (and of their difference) at chosen points, tables of the
// per-point figures, the rate-bounded stability certificate when computed, and a table naming the paper
// and equation every check implements. Also writes the raw data files poles.csv, nu_gap.csv and
// bode_sigma_max.csv.
#include <Eigen/Dense>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/progress.h"
#include "lpv/lpv_model.h"
#include "mor/rate_stability.h"
#include "mor/state_space.h"

namespace snaprom {

// Frequency grid and Bode points of the report (the `reduce --wmin/--wmax/--bode-points` options).
struct ReduceReportOptions {
  // Lowest and highest frequency [rad/s] of the ν-gap and Bode sweeps, logarithmically spaced;
  // discrete time: wmax is capped at the Nyquist frequency π/dt (the report says so).
  double wmin = 0.01, wmax = 1000.0;
  // Number of frequencies: each costs one Hessenberg solve per full model (O(n_x² n_u)).
  Eigen::Index frequencies = 200;
  // Point ids for the σ_max Bode plots; empty: the first, middle and last grid point.
  std::vector<std::string> bode_points;
  // Throws OptionError naming field, value and rule (0 < wmin < wmax finite, frequencies ≥ 1).
  void validate() const;
};

// What the report is written from (the caller's reduction).
struct ReduceReportInput {
  std::string method, dataset, summary;            // summary: the algorithms' summary() lines
  std::vector<std::string> ids;                    // point ids of the (kept) grid points
  Grid grid;                                       // the (kept) grid
  std::vector<StateSpace> full;                    // full-order models at those points
  LpvModel model;                                  // the reduced model (one point per grid point)
  const RateStabilityResult* stability = nullptr;  // seed 002 Sec. III-C test of the reduced model
  std::vector<Eigen::VectorXcd> poles_full;        // optional: eigenvalues of `full`, one per point
  bool refined_grid = false;                       // modal: grid refined by seed 000 Sec. 3.4 step 2
};

// Headline figures of the report.
struct ReduceReportResult {
  double max_nu_gap_grid = 0.0;                      // max over grid points and ω of κ (seed 000 eq. 33)
  std::optional<double> max_nu_gap_mid;              // the same at the midpoints (1-D grids)
  std::optional<double> max_entry_jump;              // largest relative entry jump between neighbours
  Eigen::Index unstable_reduced_points = 0;          // frozen reduced models with poles outside the region
  std::optional<std::string> rate_stability_status;  // when input.stability was given
  std::filesystem::path report;                      // dir / report.html
  // The figures under the keys of `reduce --json`: max_nu_gap_grid, max_nu_gap_mid, max_entry_jump,
  // unstable_reduced_points, rate_stability_status, report.
  nlohmann::json toJson() const;
};

// Writes the report into `dir` (created with its parents) and returns its headline figures. The
// frequency sweeps report progress ("reduction check", done, total; mor/reduction_check.h). Throws
// InputError for inconsistent counts, OptionError for bad options or an unknown Bode point id,
// FileError when a file cannot be written.
ReduceReportResult writeReduceReport(const ReduceReportInput& in, const ReduceReportOptions& options,
                                     const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace snaprom
