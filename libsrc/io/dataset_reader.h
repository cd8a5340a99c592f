#pragma once
// Streaming access to a dataset file (docs/design.md §2.2) without loading its runs: the constructor reads
// and validates the structure (attributes, shapes, sizes, grid), arrays are read later by sample ranges (HDF5
// hyperslabs of the time-major [T+1, n] datasets). readDataset() (io/dataset_file.h) and the streamed
// snapshot operator (io/streamed_operator.h) are built on it.
//
// Validation rules (each violation throws FileError naming file, dataset path, dimension and value):
//   root attrs format = "snaprom-dataset", version = 1, dt ≥ 0 finite; parameter_names (optional);
//   /points/<id> attr rho [n_rho] finite, same n_rho everywhere (= #parameter_names when given),
//   grid sorted (in creation order, else name order) without duplicates; runs/<name>/{x,u,y} rank 2
//   [T+1, n], at least one of them, T+1 ≥ 1, equal T+1 within a run, n_x / n_u / n_y equal across the
//   file (reference: /channels/{states,inputs,outputs} when present, else the first array seen);
//   role ∈ RunRole; trim/x,u,y and model/A,B,R,C,D,P shapes consistent with n_x, n_u, n_y;
//   sweeps/<name>/rho [T+1, n_rho]. NaN / Inf are detected when data are read (sample, column).
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/progress.h"
#include "core/snapshot_set.h"
#include "core/trajectory.h"

namespace snaprom {

namespace h5 {
class File;
}

struct RunInfo {
  std::string name;
  std::string path;  // "points/P000/runs/train" or "sweeps/ramp"
  RunRole role = RunRole::training;
  int channel = -1;
  double amplitude = 0.0;
  Eigen::Index samples = 0;  // T + 1
  bool has_x = false, has_u = false, has_y = false, has_rho = false;
};

struct PointInfo {
  std::string id;
  Eigen::VectorXd rho;
  std::vector<RunInfo> runs;
  std::optional<Trim> trim;  // small: read by the constructor
  bool has_model = false;
  std::map<std::string, std::string> attributes;  // extra string attributes
};

struct DatasetInfo {
  int version = 1;
  double dt = 0.0;
  std::vector<std::string> parameter_names;
  Channels channels;
  std::map<std::string, std::string> attributes;  // extra root string attributes
  std::vector<PointInfo> points;
  std::vector<RunInfo> sweeps;
  Eigen::Index nx = 0, nu = 0, ny = 0;  // 0 when no array of that signal exists
  Eigen::Index nrho = 0;
};

class DatasetReader {
 public:
  // Opens and validates the structure; throws FileError (not HDF5, truncated, wrong format, …).
  explicit DatasetReader(const std::string& path);
  ~DatasetReader();
  DatasetReader(DatasetReader&&) noexcept;
  DatasetReader& operator=(DatasetReader&&) noexcept;

  const std::string& file() const { return path_; }
  const DatasetInfo& info() const { return info_; }
  // Throw InputError naming the id when absent.
  const PointInfo& point(const std::string& id) const;
  const RunInfo& run(const std::string& point_id, const std::string& run_name) const;

  // Samples [first, first + count) of signal 'x', 'u', 'y' (or 'r' for a sweep's rho) of a run into
  // `out` (n × count). Reads only the HDF5 chunks holding them; throws FileError on NaN / Inf with
  // the absolute sample index and column.
  void readSamples(const RunInfo& run, char signal, Eigen::Index first, Eigen::Index count,
                   Eigen::Ref<Eigen::MatrixXd> out) const;
  Eigen::MatrixXd readSamples(const RunInfo& run, char signal, Eigen::Index first, Eigen::Index count) const;

  // State rows [first, first + count) of every sample of a run (count × T+1): the row block one
  // rank of a distributed fit holds (issue 15), one hyperslab of the [T+1, n_x] array. FileError on
  // NaN / Inf naming the sample and the global state index.
  Eigen::MatrixXd readStateRows(const RunInfo& run, Eigen::Index first, Eigen::Index count) const;

  // Whole run (x skipped when states = false).
  Trajectory readRun(const RunInfo& run, bool states = true) const;
  LinearModel readModel(const PointInfo& point) const;  // throws if the point has none

  // Scans every array (runs, sweeps, trims are already checked) in chunks of about `chunk_bytes`
  // for NaN / Inf; throws FileError at the first one. Memory bounded by the chunk.
  void checkFinite(std::size_t chunk_bytes = std::size_t(8) << 20, const Progress& progress = {}) const;

 private:
  std::string path_;
  std::unique_ptr<h5::File> h5_;
  DatasetInfo info_;
};

namespace internal {
// First non-finite entry of a time-major block (n × count, column = sample): throws FileError
// "<path>: NaN at sample <first + k>, column <i>".
void throwIfNonFinite(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& file,
                      const std::string& path, Eigen::Index first_sample, bool time_major = true);
}  // namespace internal

}  // namespace snaprom
