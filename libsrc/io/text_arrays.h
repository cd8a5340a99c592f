#pragma once
// Plain array files for the importers (docs/design.md §2.4): CSV / whitespace-separated text with an optional
// header line, and NumPy .npy (format v1/v2/v3 header, little-endian f8 / f4 / i8 / i4 / u1, C or
// Fortran order, 1-D or 2-D). Both return the array in the file's [rows, cols] shape (a 1-D NPY
// array of n entries is n × 1); errors name the file, line / field or header key and value.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace snaprom {

struct CsvOptions {
  // ',' ';' '\t' or ' ' (any run of spaces/tabs). 0 = automatic: ',' if the first data line has a
  // comma, else ';' if it has one, else whitespace.
  char delimiter = 0;
  // 1: the first non-comment line is a header; 0: no header; -1 = automatic (a header when that
  // line has a field that is not a number).
  int header = -1;
  void validate() const;
};

struct CsvTable {
  Eigen::MatrixXd values;           // lines × fields (blank lines and lines starting with '#' skipped)
  std::vector<std::string> header;  // empty without a header
};

CsvTable readCsv(const std::string& path, const CsvOptions& options = {});

Eigen::MatrixXd readNpy(const std::string& path);
// Writes a little-endian f8 array (C order), e.g. for exports and tests.
void writeNpy(const std::string& path, const Eigen::Ref<const Eigen::MatrixXd>& M);

}  // namespace snaprom
