#include "gramian/dataset_gramians.h"

#include <Eigen/QR>

#include "core/error.h"
#include "core/parallel_for.h"
#include "core/threading.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

const char* toString(GramianSource s) {
  switch (s) {
    case GramianSource::automatic:
      return "automatic";
    case GramianSource::runs:
      return "runs";
    case GramianSource::identified:
      return "identified";
    case GramianSource::model:
      return "model";
    case GramianSource::impulse_identified:
      return "impulse_identified";
  }
  return "automatic";
}

GramianSource gramianSourceFromString(const std::string& s) {
  if (s == "automatic" || s == "auto") return GramianSource::automatic;
  if (s == "runs" || s == "empirical") return GramianSource::runs;
  if (s == "identified" || s == "identified_model") return GramianSource::identified;
  if (s == "model" || s == "exact") return GramianSource::model;
  if (s == "impulse_identified" || s == "impulse+identified") return GramianSource::impulse_identified;
  throw OptionError("gramian", s, "expected automatic, runs, identified, model or impulse_identified");
}

void DatasetGramianOptions::validate() const {
  impulse.validate();
  initial_state.validate();
  identified.validate();
  model.validate();
}

namespace {

std::vector<std::pair<RunRole, bool>> rolesOf(const GridPoint& p) {
  std::vector<std::pair<RunRole, bool>> out;
  for (const auto& r : p.runs) out.emplace_back(r.role, r.hasStates());
  return out;
}

// Every run with `role` has states, and there is at least one.
bool allWithStates(const std::vector<std::pair<RunRole, bool>>& runs, RunRole role) {
  bool any = false;
  for (const auto& [r, x] : runs)
    if (r == role) {
      if (!x) return false;
      any = true;
    }
  return any;
}

bool pointHasRuns(const GridPoint& p) {
  return pointHasGramianRuns(rolesOf(p));
}

// Directions d_l = (x_0 − x̄)/a_l of the initial-state runs, one column per channel l.
Eigen::MatrixXd directionsOf(const std::vector<const Trajectory*>& runs, const Eigen::VectorXd& xbar,
                             const std::string& what) {
  int p = 0;
  for (const auto* r : runs) p = std::max(p, r->channel + 1);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(xbar.size(), p);
  std::vector<bool> seen(p, false);
  for (const auto* r : runs) {
    if (r->channel < 0)
      throw InputError(what + "/runs/" + r->name + ": initial_state run without a channel (direction index)");
    if (r->amplitude == 0.0)
      throw InputError(what + "/runs/" + r->name + ": initial_state run with amplitude 0");
    if (seen[r->channel]) continue;
    T.col(r->channel) = (r->x.col(0) - xbar) / r->amplitude;
    seen[r->channel] = true;
  }
  return T;
}

// Replaces a factor with more columns than rows by the triangular factor of the same Gramian:
// L Lᵀ = Rᵀ R for the thin QR Lᵀ = Q R, so L̃ = Rᵀ (n_x × n_x). The Hankel singular values and the
// spaces BMD takes from L_c Ũ are invariant under L → L Q, and H = L_cᵀ L_o shrinks to n_x × n_x
// (seed 003 Algorithm 1 line 4 then costs O(n_x³) instead of O(m³)).
void compressFactor(Eigen::MatrixXd& L) {
  if (L.cols() <= L.rows()) return;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(L.transpose());
  L = qr.matrixQR().topRows(L.rows()).triangularView<Eigen::Upper>().transpose();
}

bool pointHasImpulseRuns(const GridPoint& p) {
  return allWithStates(rolesOf(p), RunRole::impulse);
}

Eigen::VectorXd stateTrimOf(const GridPoint& p, const SnapshotSet& s) {
  return (p.trim && p.trim->x.size() == s.nx()) ? p.trim->x : s.trim.x;
}

// L_c of point j from its impulse runs (the runs and impulse_identified sources).
GramianFactorPart impulsePart(const Dataset& dataset, const std::vector<SnapshotSet>& snapshots,
                              std::size_t j, const DatasetGramianOptions& options) {
  const GridPoint& p = dataset.points[j];
  const std::string what = "points/" + p.id;
  if (!pointHasImpulseRuns(p))
    throw InputError(what + ": no impulse runs with states for the controllability factor");
  return factorFromImpulseRuns(p.runsWithRole(RunRole::impulse), stateTrimOf(p, snapshots[j]),
                               options.impulse, what + " impulse runs");
}

// Gramian factors of point j from the source `src` (resolved, not automatic).
GramianFactors pointGramians(const Dataset& dataset, const std::vector<SnapshotSet>& snapshots, std::size_t j,
                             GramianSource src, const DatasetGramianOptions& options) {
  const GridPoint& p = dataset.points[j];
  const SnapshotSet& s = snapshots[j];
  const std::string what = "points/" + p.id;
  GramianFactors g;
  switch (src) {
    case GramianSource::runs: {
      if (!pointHasRuns(p))
        throw InputError(what +
                         ": no impulse runs with states and adjoint/initial_state runs for --gramian runs");
      const Eigen::VectorXd xbar = (p.trim && p.trim->x.size() == s.nx()) ? p.trim->x : s.trim.x;
      const Eigen::VectorXd ybar = (p.trim && p.trim->y.size() == s.ny()) ? p.trim->y : s.trim.y;
      GramianFactorPart c = factorFromImpulseRuns(p.runsWithRole(RunRole::impulse), xbar, options.impulse,
                                                  what + " impulse runs");
      GramianFactorPart o;
      const auto adj = p.runsWithRole(RunRole::adjoint);
      if (observabilityRunsOf(rolesOf(p)) == ObservabilityRuns::adjoint) {
        o = factorFromImpulseRuns(adj, Eigen::VectorXd::Zero(xbar.size()), options.impulse,
                                  what + " adjoint runs");
      } else {
        const auto ini = p.runsWithRole(RunRole::initial_state);
        const Eigen::MatrixXd T = directionsOf(ini, xbar, what);
        o = observabilityFromInitialStateRuns(ini, T, ybar, options.initial_state,
                                              what + " initial-state runs");
      }
      // Compress first: the HSVs of makeGramianFactors then need an n_x × n_x SVD, not m_c × m_o.
      {
        ScopedTimer t(c.timings, "compress");
        compressFactor(c.L);
        compressFactor(o.L);
      }
      g = makeGramianFactors(std::move(c), std::move(o), "runs", options.impulse.check, what);
      break;
    }
    case GramianSource::identified:
      g = gramianFactorsFromIdentifiedModel(s, options.identified, what);
      break;
    case GramianSource::impulse_identified: {
      GramianFactorPart c = impulsePart(dataset, snapshots, j, options);
      compressFactor(c.L);
      GramianFactors id = gramianFactorsFromIdentifiedModel(s, options.identified, what);
      GramianFactorPart o;
      o.L = std::move(id.Lo);
      o.warnings = std::move(id.warnings);
      g = makeGramianFactors(std::move(c), std::move(o), "impulse_identified", options.impulse.check, what);
      break;
    }
    case GramianSource::model: {
      if (!p.model) throw InputError(what + "/model: no stored operators for --gramian model");
      ModelGramianOptions mo = options.model;
      mo.discrete = dataset.dt > 0;
      g = gramianFactorsFromModel(p.model->A, p.model->B, p.model->C, p.model->R, mo, what);
      break;
    }
    case GramianSource::automatic:
      break;
  }
  compressFactor(g.Lc);
  compressFactor(g.Lo);
  return g;
}

}  // namespace

ObservabilityRuns observabilityRunsOf(const std::vector<std::pair<RunRole, bool>>& runs) {
  if (allWithStates(runs, RunRole::adjoint)) return ObservabilityRuns::adjoint;
  if (allWithStates(runs, RunRole::initial_state)) return ObservabilityRuns::initial_state;
  return ObservabilityRuns::none;
}

bool pointHasGramianRuns(const std::vector<std::pair<RunRole, bool>>& runs) {
  return allWithStates(runs, RunRole::impulse) && observabilityRunsOf(runs) != ObservabilityRuns::none;
}

GramianChoice chooseGramianSource(GramianSource requested, bool every_point_has_runs, int identified_order,
                                  bool every_point_has_impulse_runs) {
  GramianChoice c;
  if (requested != GramianSource::automatic) {
    c.used = requested;
    c.reason = std::string("requested: ") + toString(requested);
  } else if (every_point_has_runs) {
    c.used = GramianSource::runs;
    c.reason = "every point has impulse and observability (adjoint or initial-state) runs";
  } else if (every_point_has_impulse_runs) {
    c.used = GramianSource::impulse_identified;
    c.reason =
        "impulse runs but no adjoint/initial-state runs at every point: L_c from the impulse runs, L_o "
        "from an IOROM model identified at each point" +
        (identified_order > 0 ? " (order " + std::to_string(identified_order) + ")"
                              : std::string(" (order max(n_z + 10, 40))"));
  } else {
    c.used = GramianSource::identified;
    c.reason =
        "no impulse/initial-state runs at every point: Gramians of an IOROM model " +
        (identified_order > 0 ? "of order " + std::to_string(identified_order) + " identified at each point"
                              : std::string("of order max(n_z + 10, 40) identified at each point")) +
        (identified_order == 40 ? " (seed authors' route)" : "");
  }
  return c;
}

bool datasetHasGramianRuns(const Dataset& dataset) {
  if (dataset.points.empty()) return false;
  for (const auto& p : dataset.points)
    if (!pointHasRuns(p)) return false;
  return true;
}

bool datasetHasImpulseRuns(const Dataset& dataset) {
  if (dataset.points.empty()) return false;
  for (const auto& p : dataset.points)
    if (!pointHasImpulseRuns(p)) return false;
  return true;
}

GramianChoice gramianSourceForDataset(const Dataset& dataset, const DatasetGramianOptions& options) {
  return chooseGramianSource(options.source, datasetHasGramianRuns(dataset), options.identified.order,
                             datasetHasImpulseRuns(dataset));
}

std::vector<Eigen::MatrixXd> impulseFactorsForDataset(const Dataset& dataset,
                                                      const std::vector<SnapshotSet>& snapshots,
                                                      const DatasetGramianOptions& options) {
  options.validate();
  if (snapshots.size() != dataset.points.size())
    throw InputError("gramians: " + std::to_string(snapshots.size()) + " snapshot sets for " +
                     std::to_string(dataset.points.size()) + " grid points");
  std::vector<Eigen::MatrixXd> out(dataset.points.size());
  parallelFor(out.size(), [&](std::size_t j) {
    GramianFactorPart c = impulsePart(dataset, snapshots, j, options);
    compressFactor(c.L);
    out[j] = std::move(c.L);
  });
  return out;
}

DatasetGramians gramiansForDataset(const Dataset& dataset, const std::vector<SnapshotSet>& snapshots,
                                   const DatasetGramianOptions& options) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  if (snapshots.size() != dataset.points.size())
    throw InputError("gramians: " + std::to_string(snapshots.size()) + " snapshot sets for " +
                     std::to_string(dataset.points.size()) + " grid points");
  DatasetGramians out;
  const GramianChoice choice = gramianSourceForDataset(dataset, options);
  const GramianSource src = choice.used;
  out.used = src;
  out.reason = choice.reason;
  // Points in parallel, each serial (one OpenBLAS thread) and independent: the factors do not
  // depend on the thread count. Warnings are merged and the first error rethrown in point order.
  const std::size_t ng = dataset.points.size();
  out.points.resize(ng);
  parallelFor(ng, [&](std::size_t j) { out.points[j] = pointGramians(dataset, snapshots, j, src, options); });
  for (std::size_t j = 0; j < ng; ++j) {
    for (const auto& w : out.points[j].warnings)
      out.warnings.push_back({w.code, dataset.points[j].id + ": " + w.message});
  }
  return out;
}

}  // namespace snaprom
