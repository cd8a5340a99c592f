#include "io/detail/h5.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "core/error.h"
#include "core/file_checks.h"
#include "core/memory_budget.h"

namespace snaprom::h5 {

namespace {

std::string displayPath(const std::string& p) {
  return p == "/" || p.empty() ? "/" : p.substr(1);
}

[[noreturn]] void fail(const std::string& file, const std::string& path, const std::string& what,
                       bool with_hdf5_cause = true) {
  std::string msg = what;
  if (with_hdf5_cause) {
    const std::string cause = lastErrorMessage();
    if (!cause.empty()) msg += " (HDF5: " + cause + ")";
  }
  H5Eclear2(H5E_DEFAULT);
  throw FileError(file, displayPath(path), msg);
}

std::string join(const std::string& base, const std::string& rel) {
  if (rel.empty()) return base;
  if (!rel.empty() && rel.front() == '/') return rel;
  return base == "/" ? "/" + rel : base + "/" + rel;
}

std::vector<std::string> splitPath(const std::string& rel) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : rel) {
    if (c == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

Handle stringType(bool variable, std::size_t size = 0) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.id(), variable ? H5T_VARIABLE : size);
  H5Tset_cset(t.id(), H5T_CSET_UTF8);
  return t;
}

// Reads n strings of a string-typed attribute or dataset (fixed or variable length).
template <typename ReadFn>
std::vector<std::string> readStringData(hid_t file_type, hssize_t n, ReadFn read, const std::string& file,
                                        const std::string& path) {
  std::vector<std::string> out;
  if (H5Tget_class(file_type) != H5T_STRING) fail(file, path, "expected a string", false);
  if (n <= 0) return out;
  if (H5Tis_variable_str(file_type) > 0) {
    std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
    Handle mt = stringType(true);
    H5Tset_cset(mt.id(), H5Tget_cset(file_type));
    if (read(mt.id(), ptrs.data()) < 0) fail(file, path, "cannot read strings");
    for (char* p : ptrs) {
      out.emplace_back(p ? p : "");
      if (p) H5free_memory(p);
    }
  } else {
    const std::size_t size = H5Tget_size(file_type);
    std::vector<char> buf(size * static_cast<std::size_t>(n) + 1, '\0');
    Handle mt = stringType(false, size);
    H5Tset_cset(mt.id(), H5Tget_cset(file_type));
    H5Tset_strpad(mt.id(), H5Tget_strpad(file_type));
    if (read(mt.id(), buf.data()) < 0) fail(file, path, "cannot read strings");
    const bool space = H5Tget_strpad(file_type) == H5T_STR_SPACEPAD;
    for (hssize_t i = 0; i < n; ++i) {
      std::string s(buf.data() + i * size, size);
      while (!s.empty() && (s.back() == '\0' || (space && s.back() == ' '))) s.pop_back();
      const auto z = s.find('\0');
      if (z != std::string::npos) s.resize(z);
      out.push_back(s);
    }
  }
  return out;
}

herr_t walkFirst(unsigned n, const H5E_error2_t* err, void* data) {
  auto* s = static_cast<std::string*>(data);
  if (n == 0 && err && err->desc) *s = err->desc;
  return 0;
}

bool isNumericType(hid_t t) {
  const H5T_class_t c = H5Tget_class(t);
  return c == H5T_INTEGER || c == H5T_FLOAT;
}

}  // namespace

void silenceErrors() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

std::string lastErrorMessage() {
  std::string s;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walkFirst, &s);
  return s;
}

void Handle::reset() {
  if (id_ >= 0 && closer_) closer_(id_);
  id_ = H5I_INVALID_HID;
}

// ------------------------------------------------------------------------------------------ Object

std::string Object::childPath(const std::string& rel) const {
  return displayPath(join(path_, rel));
}

bool Object::hasAttribute(const std::string& name) const {
  return H5Aexists(id(), name.c_str()) > 0;
}

namespace {
herr_t collectAttr(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

Handle openAttribute(const Object& o, const std::string& name) {
  if (H5Aexists(o.id(), name.c_str()) <= 0)
    throw FileError(o.file(), displayPath(o.path()), "missing attribute '" + name + "'");
  Handle a(H5Aopen(o.id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.valid()) fail(o.file(), o.path(), "cannot open attribute '" + name + "'");
  return a;
}

hssize_t attributeSize(const Handle& a) {
  Handle sp(H5Aget_space(a.id()), H5Sclose);
  return H5Sget_simple_extent_npoints(sp.id());
}

void replaceAttribute(const Object& o, const std::string& name) {
  if (H5Aexists(o.id(), name.c_str()) > 0) H5Adelete(o.id(), name.c_str());
}

void writeAttribute(const Object& o, const std::string& name, hid_t type, hid_t space, const void* data) {
  replaceAttribute(o, name);
  Handle a(H5Acreate2(o.id(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || H5Awrite(a.id(), type, data) < 0)
    fail(o.file(), o.path(), "cannot write attribute '" + name + "'");
}
}  // namespace

std::vector<std::string> Object::attributeNames() const {
  std::vector<std::string> names;
  hsize_t idx = 0;
  H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collectAttr, &names);
  return names;
}

void Object::setAttribute(const std::string& name, const std::string& value) const {
  Handle t = stringType(true);
  Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
  const char* p = value.c_str();
  writeAttribute(*this, name, t.id(), sp.id(), &p);
}

void Object::setAttribute(const std::string& name, double value) const {
  Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
  writeAttribute(*this, name, H5T_NATIVE_DOUBLE, sp.id(), &value);
}

void Object::setAttribute(const std::string& name, int value) const {
  Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
  writeAttribute(*this, name, H5T_NATIVE_INT, sp.id(), &value);
}

void Object::setAttribute(const std::string& name, const std::vector<double>& values) const {
  const hsize_t n = values.size();
  Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  writeAttribute(*this, name, H5T_NATIVE_DOUBLE, sp.id(), values.data());
}

void Object::setAttribute(const std::string& name, const std::vector<std::string>& values) const {
  const hsize_t n = values.size();
  Handle t = stringType(true);
  Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  std::vector<const char*> ptrs;
  for (const auto& s : values) ptrs.push_back(s.c_str());
  writeAttribute(*this, name, t.id(), sp.id(), ptrs.data());
}

bool Object::isStringAttribute(const std::string& name) const {
  if (!hasAttribute(name)) return false;
  Handle a = openAttribute(*this, name);
  Handle t(H5Aget_type(a.id()), H5Tclose);
  return H5Tget_class(t.id()) == H5T_STRING;
}

std::vector<std::string> Object::stringsAttribute(const std::string& name) const {
  Handle a = openAttribute(*this, name);
  Handle t(H5Aget_type(a.id()), H5Tclose);
  if (H5Tget_class(t.id()) != H5T_STRING)
    throw FileError(file_, displayPath(path_), "attribute '" + name + "' is not a string");
  return readStringData(
      t.id(), attributeSize(a), [&](hid_t mt, void* buf) { return H5Aread(a.id(), mt, buf); }, file_,
      join(path_, "@" + name));
}

std::string Object::stringAttribute(const std::string& name) const {
  const auto v = stringsAttribute(name);
  if (v.size() != 1)
    throw FileError(file_, displayPath(path_),
                    "attribute '" + name + "' has " + std::to_string(v.size()) + " strings, expected 1");
  return v.front();
}

std::vector<double> Object::doublesAttribute(const std::string& name) const {
  Handle a = openAttribute(*this, name);
  Handle t(H5Aget_type(a.id()), H5Tclose);
  if (!isNumericType(t.id()))
    throw FileError(file_, displayPath(path_), "attribute '" + name + "' is not numeric");
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(attributeSize(a), 0)));
  if (!v.empty() && H5Aread(a.id(), H5T_NATIVE_DOUBLE, v.data()) < 0)
    fail(file_, path_, "cannot read attribute '" + name + "'");
  return v;
}

double Object::doubleAttribute(const std::string& name) const {
  const auto v = doublesAttribute(name);
  if (v.size() != 1)
    throw FileError(file_, displayPath(path_),
                    "attribute '" + name + "' has " + std::to_string(v.size()) + " values, expected 1");
  return v.front();
}

long long Object::intAttribute(const std::string& name) const {
  const double d = doubleAttribute(name);
  if (!std::isfinite(d) || d != std::floor(d))
    throw FileError(file_, displayPath(path_),
                    "attribute '" + name + "' = " + std::to_string(d) + " is not an integer");
  return static_cast<long long>(d);
}

// ------------------------------------------------------------------------------------------ DataSet

std::vector<hsize_t> DataSet::shape() const {
  Handle sp(H5Dget_space(id()), H5Sclose);
  const int r = H5Sget_simple_extent_ndims(sp.id());
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(r, 0)));
  if (r > 0) H5Sget_simple_extent_dims(sp.id(), d.data(), nullptr);
  return d;
}

bool DataSet::isNumeric() const {
  Handle t(H5Dget_type(id()), H5Tclose);
  return isNumericType(t.id());
}

bool DataSet::isString() const {
  Handle t(H5Dget_type(id()), H5Tclose);
  return H5Tget_class(t.id()) == H5T_STRING;
}

Eigen::MatrixXd DataSet::read(Layout layout) const {
  if (!isNumeric()) fail(file_, path_, "expected a numeric array", false);
  const auto d = shape();
  if (d.size() > 2)
    fail(file_, path_, "rank " + std::to_string(d.size()) + ", expected a 1-D or 2-D array", false);
  Eigen::Index r = 1, c = 1;
  if (d.size() == 1) {
    r = static_cast<Eigen::Index>(d[0]);
  } else if (d.size() == 2) {
    r = static_cast<Eigen::Index>(d[0]);
    c = static_cast<Eigen::Index>(d[1]);
  }
  // A declared shape is checked against the machine's memory before allocating (issue 20).
  checkMemoryEstimate(doubleArrayBytes(double(r), double(c)), file_ + ": " + path_,
                      "declared shape " + std::to_string(r) + " x " + std::to_string(c) + " of doubles");
  // File shape [r, c] in row-major order.
  if (layout == Layout::time_major) {
    Eigen::MatrixXd M(c, r);
    if (M.size() > 0 && H5Dread(id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, M.data()) < 0)
      fail(file_, path_, "cannot read");
    return M;
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(r, c);
  if (M.size() > 0 && H5Dread(id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, M.data()) < 0)
    fail(file_, path_, "cannot read");
  return M;
}

Eigen::VectorXd DataSet::readVector() const {
  const auto d = shape();
  const bool ok = d.size() <= 1 || (d.size() == 2 && (d[0] == 1 || d[1] == 1));
  if (!ok)
    fail(file_, path_,
         "shape [" + std::to_string(d[0]) + ", " + std::to_string(d[1]) + "], expected a vector", false);
  Eigen::MatrixXd M = read(Layout::natural);
  return Eigen::Map<Eigen::VectorXd>(M.data(), M.size());
}

std::vector<std::string> DataSet::readStrings() const {
  Handle t(H5Dget_type(id()), H5Tclose);
  Handle sp(H5Dget_space(id()), H5Sclose);
  return readStringData(
      t.id(), H5Sget_simple_extent_npoints(sp.id()),
      [&](hid_t mt, void* buf) { return H5Dread(id(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); }, file_,
      path_);
}

void DataSet::readRows(hsize_t first, hsize_t count, Eigen::Ref<Eigen::MatrixXd> out) const {
  const auto d = shape();
  if (d.size() != 2) fail(file_, path_, "rank " + std::to_string(d.size()) + ", expected 2", false);
  if (first + count > d[0])
    fail(file_, path_,
         "rows [" + std::to_string(first) + ", " + std::to_string(first + count) + ") outside [0, " +
             std::to_string(d[0]) + ")",
         false);
  if (out.rows() != static_cast<Eigen::Index>(d[1]) || out.cols() != static_cast<Eigen::Index>(count))
    fail(file_, path_,
         "output block is " + std::to_string(out.rows()) + "x" + std::to_string(out.cols()) + ", expected " +
             std::to_string(d[1]) + "x" + std::to_string(count),
         false);
  if (count == 0 || d[1] == 0) return;
  Handle fs(H5Dget_space(id()), H5Sclose);
  const hsize_t start[2] = {first, 0}, cnt[2] = {count, d[1]};
  H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, start, nullptr, cnt, nullptr);
  Handle ms(H5Screate_simple(2, cnt, nullptr), H5Sclose);
  if (out.outerStride() == out.rows()) {
    if (H5Dread(id(), H5T_NATIVE_DOUBLE, ms.id(), fs.id(), H5P_DEFAULT, out.data()) < 0)
      fail(file_, path_, "cannot read rows");
  } else {
    Eigen::MatrixXd tmp(out.rows(), out.cols());
    if (H5Dread(id(), H5T_NATIVE_DOUBLE, ms.id(), fs.id(), H5P_DEFAULT, tmp.data()) < 0)
      fail(file_, path_, "cannot read rows");
    out = tmp;
  }
}

void DataSet::readColumns(hsize_t first, hsize_t count, Eigen::Ref<Eigen::MatrixXd> out) const {
  const auto d = shape();
  if (d.size() != 2) fail(file_, path_, "rank " + std::to_string(d.size()) + ", expected 2", false);
  if (first + count > d[1])
    fail(file_, path_,
         "columns [" + std::to_string(first) + ", " + std::to_string(first + count) + ") outside [0, " +
             std::to_string(d[1]) + ")",
         false);
  if (out.rows() != static_cast<Eigen::Index>(count) || out.cols() != static_cast<Eigen::Index>(d[0]))
    fail(file_, path_,
         "output block is " + std::to_string(out.rows()) + "x" + std::to_string(out.cols()) + ", expected " +
             std::to_string(count) + "x" + std::to_string(d[0]),
         false);
  if (count == 0 || d[0] == 0) return;
  Handle fs(H5Dget_space(id()), H5Sclose);
  const hsize_t start[2] = {0, first}, cnt[2] = {d[0], count};
  H5Sselect_hyperslab(fs.id(), H5S_SELECT_SET, start, nullptr, cnt, nullptr);
  Handle ms(H5Screate_simple(2, cnt, nullptr), H5Sclose);
  // The row-major [T, count] buffer is the column-major count × T matrix.
  Eigen::MatrixXd tmp(out.rows(), out.cols());
  if (H5Dread(id(), H5T_NATIVE_DOUBLE, ms.id(), fs.id(), H5P_DEFAULT, tmp.data()) < 0)
    fail(file_, path_, "cannot read columns");
  out = tmp;
}

// ------------------------------------------------------------------------------------------ Group

bool Group::exists(const std::string& rel) const {
  // H5Lexists needs every intermediate link to exist: check component by component.
  const auto parts = splitPath(rel);
  std::string cur;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    cur += (i ? "/" : "") + parts[i];
    if (H5Lexists(id(), cur.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
  }
  return !parts.empty();
}

namespace {
H5I_type_t objectType(hid_t loc, const std::string& rel) {
  Handle o(H5Oopen(loc, rel.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return H5I_BADID;
  }
  return H5Iget_type(o.id());
}
}  // namespace

bool Group::isGroup(const std::string& rel) const {
  return exists(rel) && objectType(id(), rel) == H5I_GROUP;
}

bool Group::isDataSet(const std::string& rel) const {
  return exists(rel) && objectType(id(), rel) == H5I_DATASET;
}

std::vector<std::string> Group::children() const {
  H5G_info_t info;
  if (H5Gget_info(id(), &info) < 0) fail(file_, path_, "cannot list group");
  unsigned flags = 0;
  {
    Handle pl(H5Gget_create_plist(id()), H5Pclose);
    if (pl.valid()) H5Pget_link_creation_order(pl.id(), &flags);
  }
  auto list = [&](H5_index_t index, std::vector<std::string>& out) {
    out.clear();
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const ssize_t n = H5Lget_name_by_idx(id(), ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
      if (n < 0) return false;
      std::string s(static_cast<std::size_t>(n) + 1, '\0');
      H5Lget_name_by_idx(id(), ".", index, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
      s.resize(static_cast<std::size_t>(n));
      out.push_back(s);
    }
    return true;
  };
  std::vector<std::string> out;
  if ((flags & H5P_CRT_ORDER_TRACKED) && list(H5_INDEX_CRT_ORDER, out)) return out;
  H5Eclear2(H5E_DEFAULT);
  if (!list(H5_INDEX_NAME, out)) fail(file_, path_, "cannot list group");
  return out;
}

Group Group::group(const std::string& rel) const {
  const std::string p = join(path_, rel);
  if (!exists(rel)) fail(file_, p, "missing group", false);
  if (!isGroup(rel)) fail(file_, p, "is not a group", false);
  Handle g(H5Gopen2(id(), rel.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail(file_, p, "cannot open group");
  return Group(std::move(g), file_, p);
}

std::optional<Group> Group::groupIfExists(const std::string& rel) const {
  if (!exists(rel)) return std::nullopt;
  return group(rel);
}

Group Group::createGroup(const std::string& rel) const {
  const auto parts = splitPath(rel);
  if (parts.empty()) fail(file_, path_, "empty group name", false);
  Handle cur(H5Gopen2(id(), ".", H5P_DEFAULT), H5Gclose);
  std::string p = path_;
  for (const auto& part : parts) {
    p = join(p, part);
    if (H5Lexists(cur.id(), part.c_str(), H5P_DEFAULT) > 0) {
      Handle g(H5Gopen2(cur.id(), part.c_str(), H5P_DEFAULT), H5Gclose);
      if (!g.valid()) fail(file_, p, "exists and is not a group");
      cur = std::move(g);
    } else {
      Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
      H5Pset_link_creation_order(gcpl.id(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
      Handle g(H5Gcreate2(cur.id(), part.c_str(), H5P_DEFAULT, gcpl.id(), H5P_DEFAULT), H5Gclose);
      if (!g.valid()) fail(file_, p, "cannot create group");
      cur = std::move(g);
    }
  }
  return Group(std::move(cur), file_, p);
}

DataSet Group::dataset(const std::string& rel) const {
  const std::string p = join(path_, rel);
  if (!exists(rel)) fail(file_, p, "missing dataset", false);
  if (!isDataSet(rel)) fail(file_, p, "is not a dataset", false);
  Handle d(H5Dopen2(id(), rel.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) fail(file_, p, "cannot open dataset");
  return DataSet(std::move(d), file_, p);
}

Eigen::MatrixXd Group::readMatrix(const std::string& rel, Layout layout, long rows, long cols,
                                  const std::string& rule) const {
  const DataSet d = dataset(rel);
  const auto shape = d.shape();
  const std::string p = join(path_, rel);
  const std::string why = rule.empty() ? "" : " (" + rule + ")";
  if (shape.size() != 2) fail(file_, p, "rank " + std::to_string(shape.size()) + ", expected 2" + why, false);
  if ((rows >= 0 && static_cast<long>(shape[0]) != rows) ||
      (cols >= 0 && static_cast<long>(shape[1]) != cols))
    fail(file_, p,
         "shape [" + std::to_string(shape[0]) + ", " + std::to_string(shape[1]) + "], expected [" +
             (rows >= 0 ? std::to_string(rows) : std::string("*")) + ", " +
             (cols >= 0 ? std::to_string(cols) : std::string("*")) + "]" + why,
         false);
  Eigen::MatrixXd M = d.read(layout);
  if (!M.allFinite()) {
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      for (Eigen::Index i = 0; i < M.rows(); ++i) {
        const double v = M(i, j);
        if (std::isfinite(v)) continue;
        const std::string kind = std::isnan(v) ? "NaN" : (v > 0 ? "+Inf" : "-Inf");
        if (layout == Layout::time_major)
          fail(file_, p, kind + " at sample " + std::to_string(j) + ", column " + std::to_string(i), false);
        fail(file_, p, kind + " at row " + std::to_string(i) + ", column " + std::to_string(j), false);
      }
  }
  return M;
}

DataSet Group::writeMatrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& M, Layout layout,
                           const WriteMatrixOptions& options) const {
  const std::string p = join(path_, name);
  hsize_t dims[2];
  if (layout == Layout::time_major) {
    dims[0] = static_cast<hsize_t>(M.cols());
    dims[1] = static_cast<hsize_t>(M.rows());
  } else {
    dims[0] = static_cast<hsize_t>(M.rows());
    dims[1] = static_cast<hsize_t>(M.cols());
  }
  Handle sp(H5Screate_simple(2, dims, nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  const hsize_t bytes = dims[0] * dims[1] * sizeof(double);
  const bool chunked = dims[0] > 0 && dims[1] > 0 &&
                       (options.chunk_rows > 0 || options.compression > 0 || bytes > (hsize_t(1) << 16));
  if (chunked) {
    hsize_t rows = options.chunk_rows;
    if (rows == 0) rows = std::max<hsize_t>(1, (hsize_t(1) << 20) / (sizeof(double) * dims[1]));
    const hsize_t chunk[2] = {std::min(rows, dims[0]), dims[1]};
    H5Pset_chunk(dcpl.id(), 2, chunk);
    if (options.compression > 0) {
      H5Pset_shuffle(dcpl.id());
      H5Pset_deflate(dcpl.id(), static_cast<unsigned>(std::min(options.compression, 9)));
    }
  }
  Handle d(H5Dcreate2(id(), name.c_str(), H5T_IEEE_F64LE, sp.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT),
           H5Dclose);
  if (!d.valid()) fail(file_, p, "cannot create dataset");
  if (M.size() > 0) {
    herr_t st;
    if (layout == Layout::time_major) {
      if (M.outerStride() == M.rows()) {
        st = H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, M.data());
      } else {
        const Eigen::MatrixXd tmp = M;
        st = H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, tmp.data());
      }
    } else {
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> tmp = M;
      st = H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, tmp.data());
    }
    if (st < 0) fail(file_, p, "cannot write dataset");
  }
  return DataSet(std::move(d), file_, p);
}

DataSet Group::writeVector(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const std::string p = join(path_, name);
  const hsize_t n = static_cast<hsize_t>(v.size());
  Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle d(H5Dcreate2(id(), name.c_str(), H5T_IEEE_F64LE, sp.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Dclose);
  if (!d.valid()) fail(file_, p, "cannot create dataset");
  const Eigen::VectorXd tmp = v;
  if (n > 0 && H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, tmp.data()) < 0)
    fail(file_, p, "cannot write dataset");
  return DataSet(std::move(d), file_, p);
}

DataSet Group::writeStrings(const std::string& name, const std::vector<std::string>& s) const {
  const std::string p = join(path_, name);
  const hsize_t n = s.size();
  Handle t = stringType(true);
  Handle sp(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle d(H5Dcreate2(id(), name.c_str(), t.id(), sp.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!d.valid()) fail(file_, p, "cannot create dataset");
  std::vector<const char*> ptrs;
  for (const auto& x : s) ptrs.push_back(x.c_str());
  if (n > 0 && H5Dwrite(d.id(), t.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
    fail(file_, p, "cannot write dataset");
  return DataSet(std::move(d), file_, p);
}

// ------------------------------------------------------------------------------------------ File

bool isHdf5File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  if (!in.read(sig, 8)) return false;
  return std::memcmp(sig, "\x89HDF\r\n\x1a\n", 8) == 0;
}

File File::open(const std::string& path) {
  silenceErrors();
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw FileError(path, "", "is a folder, expected an HDF5 file");
  checkInputFile(path);
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw FileError(path, "", "not an HDF5 file (no HDF5 signature)");
  }
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) fail(path, "", "cannot open: truncated or corrupt HDF5 file");
  return File(std::move(f), path);
}

File File::create(const std::string& path) {
  silenceErrors();
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  H5Pset_link_creation_order(fcpl.id(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id(), H5P_DEFAULT), H5Fclose);
  if (!f.valid()) fail(path, "", "cannot create file");
  return File(std::move(f), path);
}

Group File::root() const {
  Handle g(H5Gopen2(h_.id(), "/", H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail(name_, "/", "cannot open root group");
  return Group(std::move(g), name_, "/");
}

void File::close() {
  if (!h_.valid()) return;
  if (H5Fflush(h_.id(), H5F_SCOPE_GLOBAL) < 0) fail(name_, "", "cannot flush file");
  h_.reset();
}

}  // namespace snaprom::h5
