#pragma once
// Small readers for the third-party reference data used by the mor tests (never copied into the
// repo): SLICOT example .dat files, the mAEWing2 text matrices and NICONET MATLAB v5 files (matio).
#include <matio.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mor/state_space.h"

namespace snaprom::test {

// All numbers after the first two lines of a SLICOT example data file.
inline std::vector<double> slicotNumbers(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    for (auto& ch : tok)
      if (ch == 'D' || ch == 'd') ch = 'E';
    v.push_back(std::stod(tok));
  }
  return v;
}

// Row-wise A (n×n), B (n×m), C (p×n) and, when with_d, D (p×m).
inline StateSpace slicotSystem(const std::filesystem::path& file, int n, int m, int p, bool with_d) {
  const std::vector<double> v = slicotNumbers(file);
  std::size_t pos = 0;
  auto read = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = v.at(pos++);
    return M;
  };
  StateSpace g;
  g.A = read(n, n);
  g.B = read(n, m);
  g.C = read(p, n);
  g.D = with_d ? read(p, m) : Eigen::MatrixXd::Zero(p, m);
  return g;
}

inline Eigen::MatrixXd readTextMatrix(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> r;
    double x;
    while (ls >> x) r.push_back(x);
    if (!r.empty()) rows.push_back(r);
  }
  Eigen::MatrixXd M(rows.size(), rows.empty() ? 0 : rows[0].size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j) M(i, j) = rows[i][j];
  return M;
}

// mAEWing2 model at speed V ∈ {18, 23, 28, 33} (continuous time).
inline StateSpace maewing2(const std::filesystem::path& dir, int V) {
  const std::string s = std::to_string(V);
  StateSpace g;
  g.A = readTextMatrix(dir / ("A_V" + s + ".txt"));
  g.B = readTextMatrix(dir / ("B_V" + s + ".txt"));
  g.C = readTextMatrix(dir / ("C_V" + s + ".txt"));
  g.D = readTextMatrix(dir / ("D_V" + s + ".txt"));
  return g;
}

namespace detail {
inline double matElement(const void* data, matio_types t, std::size_t i) {
  switch (t) {
    case MAT_T_DOUBLE:
      return static_cast<const double*>(data)[i];
    case MAT_T_SINGLE:
      return static_cast<const float*>(data)[i];
    case MAT_T_UINT8:
      return static_cast<const std::uint8_t*>(data)[i];  // cast, never negate as uint8
    case MAT_T_INT8:
      return static_cast<const std::int8_t*>(data)[i];
    case MAT_T_INT32:
      return static_cast<const std::int32_t*>(data)[i];
    case MAT_T_UINT32:
      return static_cast<const std::uint32_t*>(data)[i];
    case MAT_T_INT16:
      return static_cast<const std::int16_t*>(data)[i];
    case MAT_T_UINT16:
      return static_cast<const std::uint16_t*>(data)[i];
    case MAT_T_INT64:
      return double(static_cast<const std::int64_t*>(data)[i]);
    case MAT_T_UINT64:
      return double(static_cast<const std::uint64_t*>(data)[i]);
    default:
      throw std::runtime_error("unsupported MAT data type");
  }
}
inline matio_types classToType(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE:
      return MAT_T_DOUBLE;
    case MAT_C_SINGLE:
      return MAT_T_SINGLE;
    case MAT_C_UINT8:
      return MAT_T_UINT8;
    case MAT_C_INT8:
      return MAT_T_INT8;
    case MAT_C_INT32:
      return MAT_T_INT32;
    case MAT_C_UINT32:
      return MAT_T_UINT32;
    case MAT_C_INT16:
      return MAT_T_INT16;
    case MAT_C_UINT16:
      return MAT_T_UINT16;
    case MAT_C_INT64:
      return MAT_T_INT64;
    case MAT_C_UINT64:
      return MAT_T_UINT64;
    default:
      throw std::runtime_error("unsupported MAT class");
  }
}
}  // namespace detail

// A 2-D real variable of a MATLAB v5 file as a dense double matrix (sparse and integer/logical
// storage converted; empty matrix when the variable is absent).
inline Eigen::MatrixXd readMatVariable(const std::filesystem::path& file, const std::string& name) {
  mat_t* mat = Mat_Open(file.c_str(), MAT_ACC_RDONLY);
  if (!mat) throw std::runtime_error("cannot open " + file.string());
  matvar_t* v = Mat_VarRead(mat, name.c_str());
  if (!v) {
    Mat_Close(mat);
    return Eigen::MatrixXd();
  }
  if (v->rank != 2 || v->isComplex) {
    Mat_VarFree(v);
    Mat_Close(mat);
    throw std::runtime_error(file.string() + ": " + name + " is not a real 2-D matrix");
  }
  const std::size_t r = v->dims[0], c = v->dims[1];
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(r, c);
  if (v->class_type == MAT_C_SPARSE) {
    const auto* sp = static_cast<const mat_sparse_t*>(v->data);
    for (std::size_t j = 0; j + 1 < static_cast<std::size_t>(sp->njc); ++j)
      for (auto k = sp->jc[j]; k < sp->jc[j + 1]; ++k)
        M(sp->ir[k], j) =
            v->isLogical && sp->data == nullptr ? 1.0 : detail::matElement(sp->data, v->data_type, k);
  } else {
    const matio_types t = detail::classToType(v->class_type);
    for (std::size_t j = 0; j < c; ++j)
      for (std::size_t i = 0; i < r; ++i) M(i, j) = detail::matElement(v->data, t, i + r * j);
  }
  Mat_VarFree(v);
  Mat_Close(mat);
  return M;
}

inline StateSpace niconet(const std::filesystem::path& file) {
  StateSpace g;
  g.A = readMatVariable(file, "A");
  g.B = readMatVariable(file, "B");
  g.C = readMatVariable(file, "C");
  g.D = readMatVariable(file, "D");
  if (g.D.size() == 0) g.D = Eigen::MatrixXd::Zero(g.C.rows(), g.B.cols());
  return g;
}

}  // namespace snaprom::test
