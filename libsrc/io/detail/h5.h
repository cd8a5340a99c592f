#pragma once
// Small RAII layer over the HDF5 C library, shared by the dataset file (io/dataset_file.h), the
// streaming reader (io/dataset_reader.h) and the model file (lpv/). Conventions (docs/design.md §2.2, §2.3):
//  * Small matrices are stored in their natural [rows, cols] shape (h5py shows A.shape == (rows, cols),
//    MATLAB h5read shows the transpose, as for every row-major HDF5 writer).
//  * Trajectory arrays are stored time-major [T, n]: the memory of a column-major Eigen n × T matrix,
//    written without a transpose, chunked by time so that a reader can stream sample ranges.
//  * Strings (attributes and string arrays) are variable-length UTF-8, which h5py reads as str and
//    MATLAB h5readatt / h5read read as char / cell arrays. Readers accept fixed-length strings too.
//  * Every failure throws snaprom::FileError(file, object path, cause); HDF5's own error printing is
//    switched off (the library never prints) and the deepest HDF5 error message is added to the cause.
//
// Usage:
//   h5::File f = h5::File::create(path);            // or h5::File::open(path)
//   h5::Group g = f.root().createGroup("points/P000");
//   g.setAttribute("rho", std::vector<double>{30});
//   g.writeMatrix("x", X, h5::Layout::time_major);    // X is n × T
//   Eigen::MatrixXd X2 = g.dataset("x").read(h5::Layout::time_major);
#include <hdf5.h>

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace snaprom::h5 {

// Switches off HDF5's automatic error printing for the whole process (idempotent, thread-safe).
// Called by every File constructor; call it yourself before any other direct HDF5 use.
void silenceErrors();
// The deepest message on the current HDF5 error stack ("" if none), e.g. "truncated file: eof = …".
std::string lastErrorMessage();

// Owns one HDF5 identifier and closes it with the matching H5?close. Move-only.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

enum class Layout {
  natural,     // Eigen r × c  <->  dataset [r, c]        (small matrices, model files)
  time_major,  // Eigen n × T  <->  dataset [T, n]        (trajectories; no transpose)
};

// Everything that carries attributes (groups and datasets): file name and object path for messages.
class Object {
 public:
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }  // "/" or "/points/P000/runs/train/x"
  hid_t id() const { return h_.id(); }

  bool hasAttribute(const std::string& name) const;
  std::vector<std::string> attributeNames() const;  // in creation/name order as HDF5 reports them
  // Writers replace an existing attribute of the same name.
  void setAttribute(const std::string& name, const std::string& value) const;
  void setAttribute(const std::string& name, const char* value) const {
    setAttribute(name, std::string(value));
  }
  void setAttribute(const std::string& name, double value) const;
  void setAttribute(const std::string& name, int value) const;
  void setAttribute(const std::string& name, const std::vector<double>& values) const;  // 1-D [n]
  void setAttribute(const std::string& name, const std::vector<std::string>& values) const;
  // Readers throw FileError naming the attribute when it is missing or of the wrong kind.
  std::string stringAttribute(const std::string& name) const;
  std::vector<std::string> stringsAttribute(const std::string& name) const;  // scalar → 1 entry
  double doubleAttribute(const std::string& name) const;                     // int or float scalar
  long long intAttribute(const std::string& name) const;                     // integer-valued
  std::vector<double> doublesAttribute(const std::string& name) const;       // scalar → 1 entry
  bool isStringAttribute(const std::string& name) const;

  // "file: /path/attr-or-child: " message prefix helpers.
  std::string childPath(const std::string& rel) const;

 protected:
  Object(Handle h, std::string file, std::string path)
      : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)) {}
  Handle h_;
  std::string file_, path_;
};

// An open dataset. read() converts any integer / float type to double.
class DataSet : public Object {
 public:
  std::vector<hsize_t> shape() const;
  int rank() const { return static_cast<int>(shape().size()); }
  bool isNumeric() const;
  bool isString() const;
  // Whole dataset. Rank 2 for matrices (rank 1 is read as an n × 1 column in natural layout and
  // as a 1 × T row in time-major layout); throws on rank > 2 or non-numeric data.
  Eigen::MatrixXd read(Layout layout) const;
  Eigen::VectorXd readVector() const;  // rank 1 (or [n, 1] / [1, n])
  std::vector<std::string> readStrings() const;
  // Time-major rank-2 dataset [T, n]: rows [first, first + count) into out (n × count), a hyperslab
  // read that touches only the chunks holding those samples.
  void readRows(hsize_t first, hsize_t count, Eigen::Ref<Eigen::MatrixXd> out) const;
  // Time-major rank-2 dataset [T, n]: every row, columns [first, first + count) into out
  // (count × T), one hyperslab (a distributed fit's row block of the states, issue 15).
  void readColumns(hsize_t first, hsize_t count, Eigen::Ref<Eigen::MatrixXd> out) const;

 private:
  friend class Group;
  using Object::Object;
};

struct WriteMatrixOptions {
  // Chunk size in rows of the dataset (time samples for time_major). 0: contiguous for small data,
  // else about 1 MiB per chunk (min(rows, max(1, 2^20 / (8·cols)))). Chunking needs rows > 0.
  hsize_t chunk_rows = 0;
  // Deflate level 0 (off, default: fastest, readable everywhere) to 9.
  int compression = 0;
};

class Group : public Object {
 public:
  // True when the (relative, possibly nested "a/b/c") link exists.
  bool exists(const std::string& rel) const;
  bool isGroup(const std::string& rel) const;
  bool isDataSet(const std::string& rel) const;
  // Child names in creation order when the group tracks it (groups made by createGroup do), else
  // in name order.
  std::vector<std::string> children() const;

  Group group(const std::string& rel) const;  // throws FileError "missing group"
  std::optional<Group> groupIfExists(const std::string& rel) const;
  // Creates (with intermediate groups) a group that tracks creation order.
  Group createGroup(const std::string& rel) const;
  DataSet dataset(const std::string& rel) const;  // throws FileError "missing dataset"
  // Reads a numeric dataset, checking its file shape [rows, cols] as h5py shows it (−1 = any) and
  // that every value is finite. Errors: "<path>: shape [3, 4], expected [3, 5] (<rule>)",
  // "<path>: NaN at row 2, column 0" (natural) or "… at sample 7, column 3" (time-major).
  // The model-file reader's one-liner: F = g.readMatrix("F", Layout::natural, nz, nz, "F is [n_z, n_z]").
  Eigen::MatrixXd readMatrix(const std::string& rel, Layout layout, long rows = -1, long cols = -1,
                             const std::string& rule = "") const;

  DataSet writeMatrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& M, Layout layout,
                      const WriteMatrixOptions& options = {}) const;
  DataSet writeVector(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v) const;
  DataSet writeStrings(const std::string& name, const std::vector<std::string>& s) const;

 private:
  friend class File;
  using Object::Object;
};

class File {
 public:
  // Opens read-only. Throws FileError "no such file", "not an HDF5 file", or "cannot open (truncated or
  // corrupt HDF5 file: <HDF5 cause>)".
  static File open(const std::string& path);
  // Creates (truncates) a file. The caller is responsible for atomicity (io/atomic_file.h).
  static File create(const std::string& path);
  // Both File and its root group may be used after the other is gone (HDF5 reference counts).
  Group root() const;
  const std::string& name() const { return name_; }
  hid_t id() const { return h_.id(); }
  // Flushes and closes; errors are thrown (the destructor closes silently).
  void close();

 private:
  File(Handle h, std::string name) : h_(std::move(h)), name_(std::move(name)) {}
  Handle h_;
  std::string name_;
};

// True when `path` starts with the HDF5 signature (cheap check before open()).
bool isHdf5File(const std::string& path);

}  // namespace snaprom::h5
