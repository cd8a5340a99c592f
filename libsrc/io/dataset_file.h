#pragma once
// Dataset files (docs/design.md §2.2): the HDF5 form of the in-memory snaprom::Dataset (core/dataset.h).
//
//   /                      attrs format = "snaprom-dataset", version = 1, dt, parameter_names [n_rho],
//                          plus Dataset::attributes as string attributes
//   /channels/{states,inputs,outputs,state_units,input_units,output_units,parameter_units}
//                          string arrays (optional)
//   /points/<id>           attrs rho [n_rho] + GridPoint::attributes (strings)
//     trim/x [n_x], trim/u [n_u], trim/y [n_y]                         (optional)
//     runs/<name>          attrs role, channel (int), amplitude (double)
//       x [T+1, n_x], u [T+1, n_u], y [T+1, n_y]                        time-major, chunked by time
//     model/A,B,R,C,D,P    natural [rows, cols]                         (optional)
//   /sweeps/<name>         attrs role; rho [T+1, n_rho], x, u, y
//
// Writes are atomic (io/atomic_file.h). Reads validate the structure (io/dataset_reader.h lists the
// rules) and every value (NaN / Inf with sample and column); errors are FileError naming the file,
// the dataset path, the dimension and the value.
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/progress.h"

namespace snaprom {

struct WriteOptions {
  // Deflate level 0–9 (0 = off, the default: fastest, and h5py / MATLAB read either).
  int compression = 0;
  // Chunk rows (samples) of trajectory arrays; 0 = min(T+1, max(1, 1 MiB / (8·n))).
  long chunk_rows = 0;
  // Check the dataset before writing (validateDataset); off only to produce bad files in tests.
  bool check_data = true;
  // Files that must not be overwritten (checkOutputPath); e.g. the importer's source files.
  std::vector<std::string> inputs;
  // Called after each array; may throw to cancel (the temporary file is then removed).
  Progress progress;

  void validate() const;  // throws OptionError naming the field
};

struct ReadOptions {
  bool states = true;               // false: skip x arrays of runs and sweeps (Trajectory::x has 0 rows)
  std::vector<std::string> points;  // ids to read (in file order); empty = all. Unknown id → FileError
  bool models = true;               // read model/ groups
  bool sweeps = true;               // read /sweeps
};

// Throws InputError (paths as in the file, prefixed by `what`) when the in-memory dataset breaks a
// rule of the file format: ids, grid order, sizes, empty runs, non-finite values.
void validateDataset(const Dataset& d, const std::string& what = "dataset");

// Writes atomically to `path` (temporary file `<path>.tmp.<pid>` + rename). Point ids / run names
// left empty become P000, P001, … / run0, run1, ….
void writeDataset(const Dataset& d, const std::string& path, const WriteOptions& options = {});

Dataset readDataset(const std::string& path, const ReadOptions& options = {});

}  // namespace snaprom
