#include "rom/out_of_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "io/memory_usage.h"
#include "linalg/exact_svd.h"

namespace snaprom {

const char* toString(OutOfCoreSvdRoute r) {
  switch (r) {
    case OutOfCoreSvdRoute::exact:
      return "exact";
    case OutOfCoreSvdRoute::iterated:
      return "iterated";
    case OutOfCoreSvdRoute::automatic:
      break;
  }
  return "automatic";
}

OutOfCoreSvdRoute outOfCoreSvdRouteFromString(const std::string& s) {
  if (s == "automatic" || s == "auto") return OutOfCoreSvdRoute::automatic;
  if (s == "exact") return OutOfCoreSvdRoute::exact;
  if (s == "iterated") return OutOfCoreSvdRoute::iterated;
  throw OptionError("svd-route", s, "expected automatic, exact or iterated");
}

std::size_t inMemoryFitBytes(const DatasetReader& r, RunRole role) {
  std::size_t all = 0, train = 0;
  const std::size_t per = static_cast<std::size_t>(r.info().nx + r.info().nu + r.info().ny);
  for (const auto& p : r.info().points)
    for (const auto& run : p.runs) {
      all += static_cast<std::size_t>(run.samples) * per;
      if (run.role == role)
        train += static_cast<std::size_t>(run.samples) * static_cast<std::size_t>(r.info().nx);
    }
  return 8 * (all + 4 * train);
}

void OutOfCoreOptions::validate() const {
  if (!(svd_tolerance > 0 && svd_tolerance < 1))
    throw OptionError("svd_tolerance", std::to_string(svd_tolerance), "must be in (0, 1)");
  if (max_svd_passes < 1) throw OptionError("max_svd_passes", std::to_string(max_svd_passes), "must be >= 1");
  if (chunk_columns < 0)
    throw OptionError("chunk_columns", std::to_string(chunk_columns), "must be >= 0 (0: from memory_limit)");
  if (max_chunk_columns < 1)
    throw OptionError("max_chunk_columns", std::to_string(max_chunk_columns), "must be >= 1");
  if (oversampling < 0) throw OptionError("oversampling", std::to_string(oversampling), "must be >= 0");
  if (power_iterations < 0 || power_iterations > 100)
    throw OptionError("power_iterations", std::to_string(power_iterations), "must be in [0, 100]");
  snapshot.validate();
}

std::string OutOfCoreReport::summary() const {
  std::ostringstream os;
  os << "out-of-core: chunks of " << chunk_columns << " columns (" << formatBytes(chunk_bytes) << "), "
     << passes << " passes, " << samples_read << " state samples read (dataset states "
     << formatBytes(dataset_bytes) << "); working set ~" << formatBytes(planned_bytes) << " + baseline "
     << formatBytes(baseline_bytes) << "; peak RSS " << formatBytes(peak_rss_bytes);
  if (memory_limit > 0) os << " (limit " << formatBytes(memory_limit) << ")";
  if (!svd_route.empty()) {
    os << "; POD " << svd_route << ", " << svd_passes << " reads";
    if (svd_route == "iterated")
      os << ", residual estimate " << svd_residual << (svd_converged ? "" : " (NOT converged)");
  }
  if (!gramian_source.empty()) {
    os << "; Gramians: " << gramian_source;
    if (gramian_source == "runs") os << " (" << gramian_run_passes << " read of the Gramian runs)";
    os << ", " << factor_passes << " row-block passes over the stored factors (" << row_block_rows
       << " rows per block)";
  }
  return os.str();
}

Eigen::Index chooseChunkColumns(const OutOfCoreOptions& o, Eigen::Index nx, std::size_t planned,
                                std::size_t baseline, Eigen::Index total_columns) {
  const Eigen::Index cap = std::max<Eigen::Index>(1, std::min(o.max_chunk_columns, total_columns));
  if (o.chunk_columns > 0) return std::min(o.chunk_columns, std::max<Eigen::Index>(total_columns, 1));
  if (o.memory_limit == 0) return std::min<Eigen::Index>(256, cap);
  const std::size_t column = 8 * static_cast<std::size_t>(std::max<Eigen::Index>(nx, 1));
  const std::size_t need = baseline + planned + column;
  if (need > o.memory_limit)
    throw InputError("memory limit " + formatBytes(o.memory_limit) + " is below the ~" + formatBytes(need) +
                     " the out-of-core fit needs (baseline RSS " + formatBytes(baseline) + " + working set " +
                     formatBytes(planned) + " + one column of n_x = " + std::to_string(nx) +
                     "); raise --memory-limit");
  const std::size_t cols = (o.memory_limit - baseline - planned) / column;
  return std::max<Eigen::Index>(1, std::min<Eigen::Index>(static_cast<Eigen::Index>(cols), cap));
}

bool readerHasGramianRuns(const DatasetReader& reader) {
  if (reader.info().points.empty()) return false;
  for (const auto& p : reader.info().points) {
    std::vector<std::pair<RunRole, bool>> roles;
    for (const auto& r : p.runs) roles.emplace_back(r.role, r.has_x);
    if (!pointHasGramianRuns(roles)) return false;
  }
  return true;
}

namespace internal {

std::size_t exactPodBytes(Eigen::Index nx) {
  // TSQR buffer (2 n_x × n_x) and its QR copy, R, the SVD of R (copies and V): ≈ 8 n_x².
  return 64 * static_cast<std::size_t>(nx) * static_cast<std::size_t>(nx);
}

std::size_t iteratedPodBytes(Eigen::Index nx, Eigen::Index N, Eigen::Index k, Eigen::Index p) {
  const auto l = static_cast<std::size_t>(k + std::max(p, k));  // streamedPod's block
  // Q, Z, orth(Z) and the Ritz product (n_x × l each); X and its SVD (N × l, twice).
  return 8 * l * (4 * static_cast<std::size_t>(nx) + 3 * static_cast<std::size_t>(N));
}

bool chooseExactPod(const OutOfCoreOptions& ooc, Eigen::Index nx, std::size_t baseline, std::size_t other) {
  const std::size_t exact = exactPodBytes(nx);
  const std::size_t column = 8 * static_cast<std::size_t>(nx);
  const bool fits = ooc.memory_limit > 0
                        ? baseline + other + exact + ooc.reserve_bytes + column <= ooc.memory_limit
                        : exact <= ooc.exact_svd_bytes;
  if (ooc.svd_route == OutOfCoreSvdRoute::exact && !fits)
    throw InputError("out-of-core: the exact POD route (streamed TSQR, n_x = " + std::to_string(nx) +
                     ") needs ~" + formatBytes(exact) + " on top of the baseline RSS " +
                     formatBytes(baseline) + " and the working set " + formatBytes(other) +
                     (ooc.memory_limit > 0 ? ", above the memory limit " + formatBytes(ooc.memory_limit)
                                           : ", above exact_svd_bytes " + formatBytes(ooc.exact_svd_bytes)) +
                     "; use the iterated route (--svd-route iterated) or raise --memory-limit");
  if (ooc.svd_route == OutOfCoreSvdRoute::exact) return true;
  if (ooc.svd_route == OutOfCoreSvdRoute::iterated) return false;
  return fits;
}

StreamedPod streamedPod(const StreamedSnapshotOperator& X0, Eigen::Index k, bool exact,
                        const OutOfCoreOptions& ooc) {
  StreamedPod pod;
  const Eigen::Index nx = X0.rows(), N = X0.cols();
  const long before = X0.passes();
  if (exact) {
    // The in-memory IOROM's arithmetic (rom/iorom.cc): R of X0ᵀ, then its SVD; POD modes = V of R.
    const Eigen::MatrixXd R = X0.transposeTriangularFactor(nx);
    ExactSvdOptions so;
    so.method = ExactSvdOptions::Method::kLeading;
    so.vectors = std::min<Eigen::Index>(k, std::min(R.rows(), nx));
    so.compute_u = false;
    so.compute_v = true;
    SvdResult svd = exactSvd(R, so);
    pod.U = std::move(svd.V);
    pod.S = std::move(svd.S);
  } else {
    SubspaceIterationOptions so;
    so.rank = k;
    // Each step shrinks the angle by ≈ σ_{l+1}/σ_k (squared for the fused pair of products): a block
    // of twice the rank converges in a few steps where l = k + 10 may need hundreds.
    so.oversampling = std::max<Eigen::Index>(ooc.oversampling, k);
    so.tolerance = ooc.svd_tolerance;
    so.max_passes = ooc.max_svd_passes;
    so.seed = ooc.seed;
    SubspaceIterationResult it = streamedSubspaceIteration(X0, so);
    pod.U = std::move(it.U);
    pod.S = std::move(it.S);
    pod.residual = it.residual;
    pod.converged = it.converged;
  }
  pod.passes = X0.passes() - before;
  const double tol = static_cast<double>(std::max(nx, N)) * std::numeric_limits<double>::epsilon() *
                     (pod.S.size() ? pod.S(0) : 0.0);
  while (pod.numerical_rank < pod.S.size() && pod.S(pod.numerical_rank) > tol) ++pod.numerical_rank;
  return pod;
}

void recordPod(const StreamedPod& pod, bool exact, OutOfCoreReport& rep, Warnings& warnings,
               const std::string& what, const OutOfCoreOptions& ooc) {
  rep.svd_route = exact ? "exact" : "iterated";
  rep.svd_passes += pod.passes;
  if (!exact) {
    rep.svd_residual = std::max(rep.svd_residual, pod.residual);
    if (!pod.converged) {
      rep.svd_converged = false;
      std::ostringstream os;
      os << what << ": the iterated POD did not converge in " << pod.passes << " reads (residual estimate "
         << pod.residual << " > svd_tolerance " << ooc.svd_tolerance
         << "): the basis, and the predictions, differ from the exact POD's; raise the oversampling, "
            "the memory limit (exact route) or max_svd_passes";
      warnings.push_back({"pod_not_converged", os.str()});
    }
  }
  rep.sketch_singular_values.push_back(pod.S);
}

// Pairs per point of the runs with the role, after `skip`.
std::vector<Eigen::Index> pairsPerPoint(const DatasetReader& reader, const OutOfCoreOptions& ooc) {
  std::vector<Eigen::Index> out;
  for (const auto& p : reader.info().points) {
    Eigen::Index n = 0;
    for (const auto& r : p.runs)
      if (r.role == ooc.role) n += std::max<Eigen::Index>(r.samples - ooc.snapshot.skip - 1, 0);
    out.push_back(n);
  }
  return out;
}

std::size_t stateBytes(const DatasetReader& reader, const OutOfCoreOptions& ooc) {
  std::size_t n = 0;
  for (const auto& p : reader.info().points)
    for (const auto& r : p.runs)
      if (r.role == ooc.role) n += static_cast<std::size_t>(r.samples);
  return 8 * n * static_cast<std::size_t>(reader.info().nx);
}

Grid gridOf(const DatasetReader& reader) {
  const auto& info = reader.info();
  Eigen::MatrixXd g(info.points.size(), info.nrho);
  for (std::size_t i = 0; i < info.points.size(); ++i) g.row(i) = info.points[i].rho.transpose();
  return Grid(g,
              info.parameter_names.size() == static_cast<std::size_t>(info.nrho) ? info.parameter_names
                                                                                 : std::vector<std::string>{},
              "dataset grid");
}

std::vector<SnapshotSet> stateFreeSnapshotSets(const DatasetReader& reader, const OutOfCoreOptions& ooc,
                                               const std::vector<Eigen::VectorXd>& xbar) {
  const auto& pts = reader.info().points;
  if (xbar.size() != pts.size())
    throw InputError("out-of-core: " + std::to_string(xbar.size()) + " state trims for " +
                     std::to_string(pts.size()) + " points");
  // The state trim comes from the streamed operator (file / first / mean of X0); everything else
  // exactly as SnapshotSet::build does it for the in-memory fits.
  SnapshotOptions so = ooc.snapshot;
  so.state_trim = TrimSource::zero;
  std::vector<SnapshotSet> out;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const PointInfo& p = pts[j];
    std::vector<Trajectory> runs;
    for (const auto& r : p.runs)
      if (r.role == ooc.role) runs.push_back(reader.readRun(r, false));
    if (runs.empty()) throw InputError("points/" + p.id + ": no runs with role '" + toString(ooc.role) + "'");
    Trim file_trim;
    const Trim* ft = nullptr;
    if (p.trim) {
      file_trim = *p.trim;
      file_trim.x.resize(0);
      ft = &file_trim;
    }
    SnapshotSet s = SnapshotSet::build(runs, ft, so, "points/" + p.id);
    s.trim.x = xbar[j];
    out.push_back(std::move(s));
  }
  return out;
}

OutOfCoreReport planReport(const DatasetReader& reader, const OutOfCoreOptions& ooc, std::size_t planned,
                           Eigen::Index max_columns) {
  OutOfCoreReport rep;
  rep.memory_limit = ooc.memory_limit;
  rep.baseline_bytes = currentRssBytes();
  rep.dataset_bytes = stateBytes(reader, ooc);
  rep.planned_bytes = planned + ooc.reserve_bytes;
  const Eigen::Index nx = reader.info().nx;
  // A chunk never spans two runs (io/streamed_operator.h), so the longest run caps it.
  Eigen::Index longest = 1;
  for (const auto& p : reader.info().points)
    for (const auto& r : p.runs)
      if (r.role == ooc.role) longest = std::max<Eigen::Index>(longest, r.samples - ooc.snapshot.skip - 1);
  rep.chunk_columns =
      chooseChunkColumns(ooc, nx, rep.planned_bytes, rep.baseline_bytes, std::min(max_columns, longest));
  rep.chunk_bytes = 8 * static_cast<std::size_t>(nx * rep.chunk_columns);
  return rep;
}

StreamedPoints streamedPoints(const DatasetReader& reader, const OutOfCoreOptions& ooc,
                              Eigen::Index chunk_columns, Timings& timings) {
  StreamedPoints sp;
  StreamedOperatorOptions so;
  so.chunk_columns = chunk_columns;
  {
    ScopedTimer t(timings, "trims");
    sp.blocks = StreamedSnapshotOperator::blocksFor(reader, {}, ooc.snapshot, {ooc.role}, so);
  }
  std::vector<Eigen::VectorXd> xbar;
  for (const auto& b : sp.blocks) xbar.push_back(b.xbar);
  sp.sets = stateFreeSnapshotSets(reader, ooc, xbar);
  return sp;
}

}  // namespace internal
}  // namespace snaprom
