#include "rom/out_of_core.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "io/memory_usage.h"

namespace snaprom {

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

namespace internal {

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
