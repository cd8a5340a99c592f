#include "io/mat_file.h"

#include <matio.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>

#include "core/error.h"
#include "core/file_checks.h"
#include "core/memory_budget.h"
#include "io/detail/h5.h"

namespace snaprom {

namespace {

thread_local std::string g_last_matio_message;

void captureLog(int /*level*/, char* message) {
  g_last_matio_message = message ? message : "";
}

void initMatio() {
  static std::once_flag once;
  std::call_once(once, [] {
    h5::silenceErrors();  // matio's v7.3 code goes through HDF5
    Mat_LogInitFunc("snaprom", captureLog);
  });
}

std::string lastMatioMessage() {
  std::string m = std::move(g_last_matio_message);
  g_last_matio_message.clear();
  return m.empty() ? "" : " (matio: " + m + ")";
}

struct VarDeleter {
  void operator()(matvar_t* v) const {
    if (v) Mat_VarFree(v);
  }
};
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;

const char* className(matio_classes c) {
  switch (c) {
    case MAT_C_CELL:
      return "cell";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_FUNCTION:
      return "function handle";
    case MAT_C_OPAQUE:
      return "opaque object";
    default:
      return "numeric";
  }
}

template <typename T>
void copyAs(const void* data, std::size_t n, double* out) {
  const T* p = static_cast<const T*>(data);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

Eigen::MatrixXd toMatrix(const matvar_t* v, const std::string& file, const std::string& name) {
  if (v->class_type == MAT_C_SPARSE || v->class_type == MAT_C_CELL || v->class_type == MAT_C_STRUCT ||
      v->class_type == MAT_C_CHAR || v->class_type == MAT_C_OBJECT || v->class_type == MAT_C_FUNCTION ||
      v->class_type == MAT_C_OPAQUE || v->class_type == MAT_C_EMPTY)
    throw FileError(file, name,
                    std::string("is a ") + className(v->class_type) +
                        " variable, expected a real numeric array (double, single or integer)");
  if (v->isComplex) throw FileError(file, name, "is complex, expected a real array");
  std::size_t rows = v->rank >= 1 ? v->dims[0] : 1, cols = 1;
  for (int d = 1; d < v->rank; ++d) {
    if (d >= 2 && v->dims[d] != 1)
      throw FileError(file, name, "has " + std::to_string(v->rank) + " dimensions, expected a 2-D array");
    if (d == 1) cols = v->dims[1];
  }
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  const std::size_t n = rows * cols;
  if (n == 0) return M;
  if (!v->data) throw FileError(file, name, "has no data" + lastMatioMessage());
  switch (v->data_type) {
    case MAT_T_DOUBLE:
      std::memcpy(M.data(), v->data, n * sizeof(double));
      break;
    case MAT_T_SINGLE:
      copyAs<float>(v->data, n, M.data());
      break;
    case MAT_T_INT8:
      copyAs<mat_int8_t>(v->data, n, M.data());
      break;
    case MAT_T_UINT8:
      copyAs<mat_uint8_t>(v->data, n, M.data());
      break;
    case MAT_T_INT16:
      copyAs<mat_int16_t>(v->data, n, M.data());
      break;
    case MAT_T_UINT16:
      copyAs<mat_uint16_t>(v->data, n, M.data());
      break;
    case MAT_T_INT32:
      copyAs<mat_int32_t>(v->data, n, M.data());
      break;
    case MAT_T_UINT32:
      copyAs<mat_uint32_t>(v->data, n, M.data());
      break;
    case MAT_T_INT64:
      copyAs<mat_int64_t>(v->data, n, M.data());
      break;
    case MAT_T_UINT64:
      copyAs<mat_uint64_t>(v->data, n, M.data());
      break;
    default:
      throw FileError(file, name, "has an unsupported data type " + std::to_string(v->data_type));
  }
  return M;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> parts;
  std::size_t a = 0;
  while (true) {
    const std::size_t b = s.find('.', a);
    parts.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return parts;
}

std::string joinNames(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s.empty() ? "<none>" : s;
}

std::vector<std::string> fieldNames(matvar_t* v) {
  std::vector<std::string> out;
  const unsigned n = Mat_VarGetNumberOfFields(v);
  char* const* names = Mat_VarGetStructFieldnames(v);
  for (unsigned i = 0; names && i < n; ++i) out.emplace_back(names[i] ? names[i] : "");
  return out;
}

// Level-5 MAT-file layout (MathWorks "MAT-File Format", ch. 1): a 128-byte header whose bytes 126-127
// are the endian indicator "IM"/"MI", then top-level data elements, each an 8-byte tag (type, byte
// count) followed by that many bytes (miMATRIX padded to 8). matio does not report a short read of the
// data, so a file cut short would import as zeros: every element must lie inside the file.
void checkV5Layout(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return;  // Mat_Open reported the file readable; nothing more to check here
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> guard(f, std::fclose);
  if (std::fseek(f, 0, SEEK_END) != 0) return;
  const long size = std::ftell(f);
  unsigned char head[128];
  if (size < 128 || std::fseek(f, 0, SEEK_SET) != 0 || std::fread(head, 1, 128, f) != 128) return;
  const bool swap = head[126] == 'M' && head[127] == 'I';
  if (!swap && !(head[126] == 'I' && head[127] == 'M')) return;  // not level 5 (v4 / v7.3: not checked here)
  const std::uint16_t version =
      swap ? std::uint16_t(head[124] << 8 | head[125]) : std::uint16_t(head[125] << 8 | head[124]);
  if (version != 0x0100) return;  // v7.3 files have an HDF5 body after the same header
  auto word = [&](const unsigned char* b) {
    return swap ? std::uint32_t(b[0]) << 24 | std::uint32_t(b[1]) << 16 | std::uint32_t(b[2]) << 8 | b[3]
                : std::uint32_t(b[3]) << 24 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[1]) << 8 | b[0];
  };
  long pos = 128;
  for (int k = 1; pos < size; ++k) {
    unsigned char tag[8];
    if (size - pos < 8 || std::fseek(f, pos, SEEK_SET) != 0 || std::fread(tag, 1, 8, f) != 8)
      throw FileError(path, "",
                      "truncated .mat file: element " + std::to_string(k) + " at byte " +
                          std::to_string(pos) + " has an incomplete tag (file size " + std::to_string(size) +
                          " bytes)");
    const std::uint32_t type = word(tag), bytes = word(tag + 4);
    long end = pos + 8 + static_cast<long>(bytes);
    if (type == 14 /* miMATRIX */ && bytes % 8) end += 8 - bytes % 8;
    if (static_cast<long>(bytes) > size - pos - 8)
      throw FileError(path, "",
                      "truncated .mat file: element " + std::to_string(k) + " at byte " +
                          std::to_string(pos) + " declares " + std::to_string(bytes) +
                          " bytes but the file ends after " + std::to_string(size - pos - 8) +
                          " (file cut short or corrupted)");
    pos = end;
  }
}

// Bytes the data of `v` (read by Mat_VarReadInfo: header only) will take once read: numeric and char
// arrays prod(dims) × element size (× 2 when complex), structs and cells the sum over their elements'
// fields, as a double (no overflow). Checked before Mat_VarRead, which allocates the declared size
// without comparing it with the file (a 664-byte file declared 20 GB; found by fuzz_mat).
double declaredBytes(matvar_t* v, int depth = 0) {
  if (!v || depth > 64) return 0.0;
  double count = 1.0;
  for (int i = 0; i < v->rank; ++i) count *= static_cast<double>(v->dims[i]);
  // Header-only reads may leave the fields / cells of a (damaged) struct or cell unread (data null):
  // then only the element count is known.
  // The same when the pointer array is shorter than the declared elements (× fields) need.
  if ((v->class_type == MAT_C_STRUCT || v->class_type == MAT_C_CELL) && !v->data) return count * 8.0;
  if (v->class_type == MAT_C_STRUCT) {
    const unsigned nf = Mat_VarGetNumberOfFields(v);
    if (static_cast<double>(v->nbytes) < count * nf * sizeof(matvar_t*)) return count * 8.0;
    double sum = count * nf * sizeof(void*);
    const double n = std::min(count, 1.0e6);  // headers of at most 10^6 elements are looked at
    for (double j = 0; j < n; ++j)
      for (unsigned f = 0; f < nf; ++f)
        sum += declaredBytes(Mat_VarGetStructFieldByIndex(v, f, static_cast<size_t>(j)), depth + 1);
    return sum;
  }
  if (v->class_type == MAT_C_CELL) {
    if (static_cast<double>(v->nbytes) < count * sizeof(matvar_t*)) return count * 8.0;
    double sum = count * sizeof(void*);
    const double n = std::min(count, 1.0e6);
    for (double j = 0; j < n; ++j) sum += declaredBytes(Mat_VarGetCell(v, static_cast<int>(j)), depth + 1);
    return sum;
  }
  const double element = std::max<double>(1.0, static_cast<double>(Mat_SizeOfClass(v->class_type)));
  return count * element * (v->isComplex ? 2.0 : 1.0);
}

}  // namespace

struct MatFile::Impl {
  mat_t* mat = nullptr;
  // Top-level variables already read: Mat_VarRead of a struct reads all its fields, so importing
  // several fields of one struct reads it once.
  std::map<std::string, VarPtr> cache;
  ~Impl() {
    cache.clear();
    if (mat) Mat_Close(mat);
  }
};

MatFile::MatFile(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  initMatio();
  checkInputFile(path);
  impl_->mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (!impl_->mat) throw FileError(path, "", "not a MATLAB .mat file (v4, v5 or v7.3)" + lastMatioMessage());
  checkV5Layout(path);
}

MatFile::~MatFile() = default;

std::string MatFile::version() const {
  switch (Mat_GetVersion(impl_->mat)) {
    case MAT_FT_MAT73:
      return "v7.3";
    case MAT_FT_MAT5:
      return "v5";
    case MAT_FT_MAT4:
      return "v4";
    default:
      return "unknown";
  }
}

std::vector<std::string> MatFile::variables() const {
  size_t n = 0;
  char** dir = Mat_GetDir(impl_->mat, &n);
  std::vector<std::string> out;
  for (size_t i = 0; dir && i < n; ++i)
    if (dir[i]) out.emplace_back(dir[i]);
  return out;
}

Eigen::MatrixXd MatFile::read(const std::string& name) const {
  const auto parts = split(name);
  if (VarPtr info{Mat_VarReadInfo(impl_->mat, parts[0].c_str())}) {
    try {
      checkMemoryEstimate(declaredBytes(info.get()), "variable '" + parts[0] + "'",
                          "the size its header declares");
    } catch (const InputError& e) {
      throw FileError(path_, name, std::string(e.what()) + " (file corrupted or not a data file)");
    }
  }
  VarPtr top(Mat_VarRead(impl_->mat, parts[0].c_str()));
  if (!top)
    throw FileError(path_, name,
                    "variable '" + parts[0] + "' not found (variables: " + joinNames(variables()) + ")");
  matvar_t* cur = top.get();
  std::string where = parts[0];
  for (std::size_t i = 1; i < parts.size(); ++i) {
    if (cur->class_type != MAT_C_STRUCT)
      throw FileError(path_, name,
                      "'" + where + "' is a " + className(cur->class_type) + " variable, not a struct");
    matvar_t* f = Mat_VarGetStructFieldByName(cur, parts[i].c_str(), 0);
    if (!f)
      throw FileError(
          path_, name,
          "variable '" + name + "' not found: struct " + where + " has fields " + joinNames(fieldNames(cur)));
    cur = f;
    where += "." + parts[i];
  }
  return toMatrix(cur, path_, name);
}

bool MatFile::has(const std::string& name) const {
  try {
    read(name);
    return true;
  } catch (const FileError&) {
    return false;
  }
}

// ------------------------------------------------------------------------------------------ writer

struct MatWriter::Impl {
  mat_t* mat = nullptr;
  ~Impl() {
    if (mat) Mat_Close(mat);
  }
};

MatWriter::MatWriter(const std::string& path, bool v73) : path_(path), impl_(std::make_unique<Impl>()) {
  initMatio();
  impl_->mat = Mat_CreateVer(path.c_str(), nullptr, v73 ? MAT_FT_MAT73 : MAT_FT_MAT5);
  if (!impl_->mat)
    throw FileError(
        path, "", std::string("cannot create ") + (v73 ? "v7.3" : "v5") + " .mat file" + lastMatioMessage());
}

MatWriter::~MatWriter() = default;

namespace {
matvar_t* makeVar(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& M, MatClass cls) {
  size_t dims[2] = {static_cast<size_t>(M.rows()), static_cast<size_t>(M.cols())};
  const Eigen::MatrixXd D = M;
  switch (cls) {
    case MatClass::single: {
      const Eigen::MatrixXf F = D.cast<float>();
      return Mat_VarCreate(name, MAT_C_SINGLE, MAT_T_SINGLE, 2, dims, const_cast<float*>(F.data()), 0);
    }
    case MatClass::int32: {
      const Eigen::Matrix<mat_int32_t, Eigen::Dynamic, Eigen::Dynamic> I =
          D.array().round().cast<mat_int32_t>();
      return Mat_VarCreate(name, MAT_C_INT32, MAT_T_INT32, 2, dims, const_cast<mat_int32_t*>(I.data()), 0);
    }
    case MatClass::double_:
    default:
      return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(D.data()), 0);
  }
}
// MATLAB char data are UTF-16 code units; invalid UTF-8 bytes become U+FFFD.
std::vector<mat_uint16_t> utf16(const std::string& s) {
  std::vector<mat_uint16_t> out;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
    std::uint32_t cp = n == 0 ? c : n == 1 ? (c & 0x1Fu) : n == 2 ? (c & 0x0Fu) : (c & 0x07u);
    bool ok = n >= 0 && i + static_cast<std::size_t>(n) < s.size();
    for (int k = 1; ok && k <= n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      ok = (d >> 6) == 0x2;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    i += static_cast<std::size_t>(n) + 1;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<mat_uint16_t>(0xD800 + (cp >> 10)));
      out.push_back(static_cast<mat_uint16_t>(0xDC00 + (cp & 0x3FF)));
    } else {
      out.push_back(static_cast<mat_uint16_t>(cp));
    }
  }
  return out;
}

matvar_t* makeChar(const char* name, const std::string& text) {
  std::vector<mat_uint16_t> u = utf16(text);
  size_t dims[2] = {1, u.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT16, 2, dims, u.empty() ? nullptr : u.data(), 0);
}

}  // namespace

void MatWriter::addArray(const std::string& name, const std::vector<std::size_t>& dims, const double* data) {
  if (dims.size() < 2) throw FileError(path_, name, "an array needs at least 2 dimensions");
  std::vector<size_t> d(dims.begin(), dims.end());
  VarPtr v(Mat_VarCreate(name.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, static_cast<int>(d.size()), d.data(),
                         const_cast<double*>(data), 0));
  if (!v || Mat_VarWrite(impl_->mat, v.get(), MAT_COMPRESSION_NONE) != 0)
    throw FileError(path_, name, "cannot write variable" + lastMatioMessage());
}

void MatWriter::addString(const std::string& name, const std::string& text) {
  VarPtr v(makeChar(name.c_str(), text));
  if (!v || Mat_VarWrite(impl_->mat, v.get(), MAT_COMPRESSION_NONE) != 0)
    throw FileError(path_, name, "cannot write char variable" + lastMatioMessage());
}

void MatWriter::addStrings(const std::string& name, const std::vector<std::string>& texts) {
  size_t dims[2] = {1, texts.size()};
  // With data = nullptr matio allocates the element pointers; the cell owns what Mat_VarSetCell puts in.
  VarPtr c(Mat_VarCreate(name.c_str(), MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0));
  if (!c) throw FileError(path_, name, "cannot create cell" + lastMatioMessage());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    matvar_t* e = makeChar(nullptr, texts[i]);
    if (!e)
      throw FileError(path_, name, "cannot create cell element " + std::to_string(i) + lastMatioMessage());
    VarPtr old(Mat_VarSetCell(c.get(), static_cast<int>(i), e));  // returns the previous element (none)
  }
  if (Mat_VarWrite(impl_->mat, c.get(), MAT_COMPRESSION_NONE) != 0)
    throw FileError(path_, name, "cannot write cell" + lastMatioMessage());
}

void MatWriter::addLogical(const std::string& name, bool value) {
  size_t dims[2] = {1, 1};
  mat_uint8_t b = value ? 1 : 0;
  VarPtr v(Mat_VarCreate(name.c_str(), MAT_C_UINT8, MAT_T_UINT8, 2, dims, &b, MAT_F_LOGICAL));
  if (!v || Mat_VarWrite(impl_->mat, v.get(), MAT_COMPRESSION_NONE) != 0)
    throw FileError(path_, name, "cannot write logical variable" + lastMatioMessage());
}

void MatWriter::add(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& M, MatClass cls) {
  VarPtr v(makeVar(name.c_str(), M, cls));
  if (!v || Mat_VarWrite(impl_->mat, v.get(), MAT_COMPRESSION_NONE) != 0)
    throw FileError(path_, name, "cannot write variable" + lastMatioMessage());
}

void MatWriter::addStruct(const std::string& name,
                          const std::vector<std::pair<std::string, Eigen::MatrixXd>>& fields) {
  std::vector<const char*> names;
  for (const auto& f : fields) names.push_back(f.first.c_str());
  size_t dims[2] = {1, 1};
  VarPtr s(Mat_VarCreateStruct(name.c_str(), 2, dims, names.data(), static_cast<unsigned>(names.size())));
  if (!s) throw FileError(path_, name, "cannot create struct" + lastMatioMessage());
  for (const auto& f : fields)
    Mat_VarSetStructFieldByName(s.get(), f.first.c_str(), 0, makeVar(nullptr, f.second, MatClass::double_));
  if (Mat_VarWrite(impl_->mat, s.get(), MAT_COMPRESSION_NONE) != 0)
    throw FileError(path_, name, "cannot write struct" + lastMatioMessage());
}

void MatWriter::close() {
  if (impl_->mat && Mat_Close(impl_->mat) != 0) {
    impl_->mat = nullptr;
    throw FileError(path_, "", "cannot close .mat file" + lastMatioMessage());
  }
  impl_->mat = nullptr;
}

}  // namespace snaprom
