#pragma once
// Shared input, result and regression plumbing of the regressors (docs/design.md §5): per-grid-point snapshot
// sets in, an LpvModel plus a RomResult with the diagnostics out. The regression of seed 003
// eqs. (13), (17), (21) — [Ψᵀ X1; Y0] [Ψᵀ X0; U0; U1]⁺ for a test matrix Ψ (Q for IOROM, W_j for BMD)
// — lives here so every method solves it the same way.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/diagnostics.h"
#include "core/grid.h"
#include "core/snapshot_set.h"
#include "lpv/local_model.h"
#include "lpv/lpv_model.h"

namespace snaprom {

// Snapshot sets of every grid point (same n_x, n_u, n_y), in grid order.
struct RomData {
  Grid grid;
  std::vector<SnapshotSet> points;

  Eigen::Index nx() const { return points.empty() ? 0 : points.front().nx(); }
  Eigen::Index nu() const { return points.empty() ? 0 : points.front().nu(); }
  Eigen::Index ny() const { return points.empty() ? 0 : points.front().ny(); }
  // Throws InputError naming the point for inconsistent sizes, NaN/Inf, or a grid/point count
  // mismatch.
  void validate() const;

  // Builds the sets from the dataset's runs with the given role (default training) at every point.
  static RomData fromDataset(const Dataset& dataset, const SnapshotOptions& options,
                             RunRole role = RunRole::training);
};

// Diagnostics of one fit at one order. Per-point vectors are in grid order.
struct RomResult {
  std::string method;
  int order = 0;  // n_z
  bool algebraic = true;
  Eigen::VectorXd basis_singular_values;               // POD of stacked X0 (IOROM), stacked blocks (BMD)
  std::vector<Eigen::VectorXd> point_singular_values;  // HSVs (BMD), SVD of Ω (DMDc) per point
  std::vector<int> truncation_rank;                    // DMDc/aDMDc: r̃ of Ω per point
  std::vector<int> regression_rank;                    // rank used in the least-squares regression
  std::vector<int> regression_columns;                 // number of regressors (full rank value)
  std::vector<double> regression_residual;             // ‖T − ΘΦ‖_F / ‖T‖_F per point
  std::vector<double> spectral_radius;                 // ρ(F_j)
  Warnings warnings;
  Timings timings;

  // One paragraph for the CLI: method, order, ranks, residual range, spectral radii, warnings.
  std::string summary() const;
};

struct RomFit {
  LpvModel model;
  RomResult result;
};

// A sweep over several orders from one set of factorizations (shared timings / warnings here,
// per-order diagnostics in each fit).
struct RomSweep {
  std::vector<int> orders;
  std::vector<RomFit> fits;  // same order as `orders`
  Timings timings;           // shared factorizations
  Warnings warnings;
  std::string summary() const;
};

// Copies the per-point diagnostics of a fit (spectral_radius, regression_residual, regression_rank,
// truncation_rank) into m.points[j].diagnostics, which model files store as /points/<id> attributes.
// Entries already present are kept.
void annotatePointDiagnostics(LpvModel& m, const RomResult& r);

namespace internal {

// Regression of one point (seed 003 eq. (21)): given Z0 = ΨᵀX0, Z1 = ΨᵀX1 (n_z × n_p), returns the
// local model [F G L; H D P] = [Z1; Y0][Z0; U0; U1]⁺ (L, P omitted when !algebraic) with trims
// ubar/ybar from the set. Fills rank / residual / spectral radius of the result at index j and
// warns on rank deficiency and instability.
LocalModel regressLocalModel(const Eigen::Ref<const Eigen::MatrixXd>& Z0,
                             const Eigen::Ref<const Eigen::MatrixXd>& Z1, const SnapshotSet& s,
                             bool algebraic, double rtol, const std::string& what, RomResult& result);

// Runs f(j, part_j) for the points j = 0 … n−1 in parallel (OpenMP), each writing only its own
// RomResult part (and its own outputs), then appends the parts' per-point diagnostics and warnings to
// `result` in grid order: the result does not depend on the thread count. One OpenBLAS thread while
// the points run (core/parallel_for.h). The first exception in grid order is rethrown.
void forEachPoint(std::size_t n, const std::function<void(std::size_t, RomResult&)>& f, RomResult& result);

// Checks 1 <= order and every order the same way for all methods; `what` names the option.
void checkOrders(const std::vector<int>& orders, const std::string& what = "order");

// "P003 (rho = 34)" for messages.
std::string pointName(const RomData& data, std::size_t j);

// One sign per basis column, fixed by the data rather than by the SVD routine: a column v is negated
// when wᵀv < 0 for a fixed weight vector w (entries in [0.5, 1.5) from the row index only). Singular
// vectors are unique up to sign, and LAPACK's signs depend on how many vectors are asked for, so
// without this a sweep (vectors of the largest order) and a single fit of the same order could return
// models that differ by a signature similarity D F D. Predictions are unchanged.
void fixColumnSigns(Eigen::Ref<Eigen::MatrixXd> V);

}  // namespace internal
}  // namespace snaprom
