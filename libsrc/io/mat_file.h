#pragma once
// MATLAB .mat files (v5 and v7.3) through matio (docs/design.md §2.4): numeric variables and fields of 1 × 1
// structs ("simOut.cL"), double / single / integer / logical classes converted to double, in MATLAB's
// [rows, cols] shape. Complex, sparse, cell and char data are refused with a clear error. matio's
// own log output is captured, never printed.
#include <Eigen/Dense>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace snaprom {

class MatFile {
 public:
  // Throws FileError "no such file" / "not a MATLAB .mat file".
  explicit MatFile(const std::string& path);
  ~MatFile();
  MatFile(const MatFile&) = delete;
  MatFile& operator=(const MatFile&) = delete;

  const std::string& path() const { return path_; }
  // "v5", "v7.3" or "v4".
  std::string version() const;
  std::vector<std::string> variables() const;  // top-level names
  // `name` is a variable or a dotted path into 1 × 1 structs. Throws FileError naming the missing
  // part and listing what exists ("variable 'simOut.cX' not found: struct simOut has fields cL, …").
  Eigen::MatrixXd read(const std::string& name) const;
  bool has(const std::string& name) const;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

enum class MatClass { double_, single, int32 };

// Writes numeric variables (2-D and N-D), char strings, cells of strings, logical scalars and 1 × 1
// structs of numeric fields (exports, and test files). Not atomic by itself: write into an
// AtomicFile's tempPath() for that. Strings are UTF-8 in, MATLAB's UTF-16 char data out.
class MatWriter {
 public:
  MatWriter(const std::string& path, bool v73 = false);  // throws FileError
  ~MatWriter();
  MatWriter(const MatWriter&) = delete;
  MatWriter& operator=(const MatWriter&) = delete;
  void add(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& M,
           MatClass cls = MatClass::double_);
  // A double array of any rank ≥ 2 from column-major (MATLAB-order) data of prod(dims) entries.
  void addArray(const std::string& name, const std::vector<std::size_t>& dims, const double* data);
  void addString(const std::string& name, const std::string& text);                 // 1 × n char
  void addStrings(const std::string& name, const std::vector<std::string>& texts);  // 1 × n cell
  void addLogical(const std::string& name, bool value);
  void addStruct(const std::string& name, const std::vector<std::pair<std::string, Eigen::MatrixXd>>& fields);
  void close();

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace snaprom
