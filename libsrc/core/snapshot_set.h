#pragma once
// Snapshot matrices of one grid point (seed 003 eq. (3), docs/design.md §2.1):
//   X0 = [x_0 − x̄ … x_{n−1} − x̄], X1 = [x_1 − x̄ … x_n − x̄], U0, U1 likewise, Y0 = [y_{0+lag} − ȳ …].
// Several runs are concatenated pair by pair, never across the boundary between two runs.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "core/trajectory.h"

namespace snaprom {

// Equilibrium (trim) values of one grid point.
struct Trim {
  Eigen::VectorXd x, u, y;
};

// How each trim is obtained: from the file, the first sample of the (first) run, or the column
// mean of X0 over all runs of the point (the seed authors' code uses `mean` for the state),
// or zero (data are already deviations).
enum class TrimSource { file, first, mean, zero };
const char* toString(TrimSource s);
TrimSource trimSourceFromString(const std::string& s);

struct SnapshotOptions {
  // Trims. `file` falls back to an InputError when the point has no stored trim.
  TrimSource state_trim = TrimSource::file;
  TrimSource input_trim = TrimSource::file;
  TrimSource output_trim = TrimSource::file;
  // 0: Y0 column k holds y_k; 1: Y0 column k holds y_{k+1} (simulators recording y one step
  // after x, the seed authors' convention). Either way each run of n samples gives n − 1 pairs.
  int output_lag = 0;
  // Drop the first `skip` samples of every run (transients). Default none.
  int skip = 0;

  // Throws OptionError naming the field.
  void validate() const;
};

struct SnapshotSet {
  Eigen::MatrixXd X0, X1, U0, U1, Y0;     // n_x × n_p, n_x × n_p, n_u × n_p, n_u × n_p, n_y × n_p
  Trim trim;                              // the trims that were subtracted
  std::vector<Eigen::Index> run_offsets;  // first column of each run, plus the total at the end
  std::vector<std::string> run_names;

  Eigen::Index pairs() const { return U0.cols(); }
  Eigen::Index nx() const { return X0.rows(); }
  Eigen::Index nu() const { return U0.rows(); }
  Eigen::Index ny() const { return Y0.rows(); }

  // Builds the set from runs of one grid point. `file_trim` is the trim stored in the file (may be
  // null). `what` names the point in error messages. Throws InputError on inconsistent sizes,
  // runs shorter than 2 samples, or a `file` trim that is absent.
  static SnapshotSet build(const std::vector<const Trajectory*>& runs, const Trim* file_trim,
                           const SnapshotOptions& options, const std::string& what = "point");
  static SnapshotSet build(const std::vector<Trajectory>& runs, const Trim* file_trim,
                           const SnapshotOptions& options, const std::string& what = "point");
};

}  // namespace snaprom
