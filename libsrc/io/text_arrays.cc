#include "io/text_arrays.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file_checks.h"

namespace snaprom {

void CsvOptions::validate() const {
  if (delimiter != 0 && delimiter != ',' && delimiter != ';' && delimiter != '\t' && delimiter != ' ')
    throw OptionError("delimiter", std::string(1, delimiter), "expected ',', ';', tab or ' ' (whitespace)");
  if (header < -1 || header > 1)
    throw OptionError("header", std::to_string(header), "expected -1 (auto), 0 or 1");
}

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> splitLine(const std::string& line, char delim) {
  std::vector<std::string> out;
  if (delim == ' ' || delim == '\t') {
    std::istringstream is(line);
    std::string f;
    while (is >> f) out.push_back(f);
    return out;
  }
  std::string cur;
  for (char c : line) {
    if (c == delim) {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

CsvTable readCsv(const std::string& path, const CsvOptions& options) {
  options.validate();
  checkInputFile(path);
  std::ifstream in(path);
  if (!in) throw FileError(path, "", missingFileReason(path));
  std::vector<std::pair<std::size_t, std::string>> lines;
  std::string line;
  for (std::size_t no = 1; std::getline(in, line); ++no) {
    if (no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // UTF-8 byte-order mark
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    lines.emplace_back(no, t);
  }
  CsvTable table;
  if (lines.empty()) throw FileError(path, "", "no data lines");
  char delim = options.delimiter;
  if (delim == 0) {
    const std::string& probe = lines.size() > 1 ? lines[1].second : lines[0].second;
    delim = probe.find(',') != std::string::npos ? ',' : (probe.find(';') != std::string::npos ? ';' : ' ');
  }
  std::size_t first = 0;
  {
    const auto fields = splitLine(lines[0].second, delim);
    bool header = options.header == 1;
    if (options.header == -1) {
      double v;
      for (const auto& f : fields)
        if (!parseNumber(f, v)) header = true;
    }
    if (header) {
      table.header = fields;
      for (auto& h : table.header)
        if (h.size() >= 2 && h.front() == '"' && h.back() == '"') h = h.substr(1, h.size() - 2);
      first = 1;
    }
  }
  if (first >= lines.size()) throw FileError(path, "", "header line but no data lines");
  const std::size_t ncols = splitLine(lines[first].second, delim).size();
  if (!table.header.empty() && table.header.size() != ncols)
    throw FileError(path, "",
                    "line " + std::to_string(lines[0].first) + ": header has " +
                        std::to_string(table.header.size()) + " fields, data lines have " +
                        std::to_string(ncols));
  table.values.resize(static_cast<Eigen::Index>(lines.size() - first), static_cast<Eigen::Index>(ncols));
  for (std::size_t i = first; i < lines.size(); ++i) {
    const auto fields = splitLine(lines[i].second, delim);
    if (fields.size() != ncols)
      throw FileError(path, "",
                      "line " + std::to_string(lines[i].first) + ": " + std::to_string(fields.size()) +
                          " fields, expected " + std::to_string(ncols));
    for (std::size_t j = 0; j < ncols; ++j) {
      double v;
      if (!parseNumber(fields[j], v))
        throw FileError(path, "",
                        "line " + std::to_string(lines[i].first) + ", field " + std::to_string(j + 1) +
                            ": '" + fields[j] + "' is not a number");
      table.values(static_cast<Eigen::Index>(i - first), static_cast<Eigen::Index>(j)) = v;
    }
  }
  return table;
}

// ------------------------------------------------------------------------------------------ NPY

namespace {

// Value of `key` in the header dict ("'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }").
std::string headerValue(const std::string& h, const std::string& key, const std::string& path) {
  const auto k = h.find("'" + key + "'");
  if (k == std::string::npos) throw FileError(path, "", "NPY header has no '" + key + "': " + h);
  auto p = h.find(':', k);
  if (p == std::string::npos) throw FileError(path, "", "NPY header: no value for '" + key + "'");
  ++p;
  while (p < h.size() && h[p] == ' ') ++p;
  if (p < h.size() && h[p] == '(') {
    const auto e = h.find(')', p);
    if (e == std::string::npos) throw FileError(path, "", "NPY header: unterminated tuple for '" + key + "'");
    return h.substr(p, e - p + 1);
  }
  if (p < h.size() && h[p] == '\'') {
    const auto e = h.find('\'', p + 1);
    if (e == std::string::npos)
      throw FileError(path, "", "NPY header: unterminated string for '" + key + "'");
    return h.substr(p + 1, e - p - 1);
  }
  auto e = h.find_first_of(",}", p);
  return trim(h.substr(std::min(p, h.size()), e == std::string::npos ? std::string::npos : e - p));
}

template <typename T>
void convert(const std::vector<char>& raw, std::size_t n, double* out) {
  for (std::size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, raw.data() + i * sizeof(T), sizeof(T));
    out[i] = static_cast<double>(v);
  }
}

}  // namespace

Eigen::MatrixXd readNpy(const std::string& path) {
  checkInputFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "", missingFileReason(path));
  char magic[8] = {};
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw FileError(path, "", "not a NumPy .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(magic[6]);
  std::uint32_t hlen = 0;
  if (major == 1) {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2)) throw FileError(path, "", "truncated NPY header");
    hlen = b[0] | (b[1] << 8);
  } else if (major == 2 || major == 3) {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) throw FileError(path, "", "truncated NPY header");
    hlen = b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint32_t(b[3]) << 24);
  } else {
    throw FileError(path, "", "NPY format version " + std::to_string(major) + " not supported (1, 2 or 3)");
  }
  // The header length against what the file holds, before allocating (a v2/v3 length is 32 bits).
  const std::streamoff header_start = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff file_end = in.tellg();
  in.seekg(header_start);
  if (header_start < 0 || file_end < header_start || std::streamoff(hlen) > file_end - header_start)
    throw FileError(path, "",
                    "truncated NPY header: declares " + std::to_string(hlen) + " bytes, the file holds " +
                        std::to_string(static_cast<long long>(file_end - header_start)) + " after the magic");
  std::string header(hlen, '\0');
  if (!in.read(header.data(), hlen)) throw FileError(path, "", "truncated NPY header");
  const std::string descr = headerValue(header, "descr", path);
  const std::string fortran = headerValue(header, "fortran_order", path);
  const std::string shape = headerValue(header, "shape", path);
  if (shape.size() < 2 || shape.front() != '(' || shape.back() != ')')
    throw FileError(path, "", "NPY header: shape '" + shape + "' is not a tuple");
  std::vector<std::size_t> dims;
  {
    std::string s = shape.substr(1, shape.size() - 2);
    std::istringstream is(s);
    std::string tok;
    while (std::getline(is, tok, ',')) {
      tok = trim(tok);
      if (tok.empty()) continue;
      if (tok.find_first_not_of("0123456789") != std::string::npos || tok.size() > 18)
        throw FileError(path, "", "NPY header: shape " + shape + ": '" + tok + "' is not a dimension");
      dims.push_back(std::stoull(tok));
    }
  }
  if (dims.size() > 2)
    throw FileError(
        path, "",
        "shape " + shape + ": " + std::to_string(dims.size()) + " dimensions, expected a 1-D or 2-D array");
  std::size_t size = 0;
  if (descr == "<f8" || descr == "<i8" || descr == "<u8")
    size = 8;
  else if (descr == "<f4" || descr == "<i4" || descr == "<u4")
    size = 4;
  else if (descr == "|u1" || descr == "|i1" || descr == "|b1")
    size = 1;
  else
    throw FileError(path, "",
                    "dtype '" + descr +
                        "' not supported (little-endian f8, f4, i8, i4, u1; big-endian and complex are not)");
  const Eigen::Index rows = dims.empty() ? 1 : static_cast<Eigen::Index>(dims[0]);
  const Eigen::Index cols = dims.size() < 2 ? 1 : static_cast<Eigen::Index>(dims[1]);
  // Declared size against what the file holds, before allocating (a header may declare (1e11, 4)).
  const double declared = double(rows) * double(cols) * double(size);
  const std::streamoff data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const double available = double(in.tellg() - data_start);
  in.seekg(data_start);
  if (declared > available)
    throw FileError(path, "",
                    "truncated data: shape " + shape + " of '" + descr + "' needs " +
                        std::to_string(static_cast<unsigned long long>(declared)) +
                        " bytes, the file holds " + std::to_string(static_cast<long long>(available)) +
                        " after the header");
  const std::size_t n = static_cast<std::size_t>(rows * cols);
  std::vector<char> raw(n * size);
  if (n > 0 && !in.read(raw.data(), static_cast<std::streamsize>(raw.size())))
    throw FileError(path, "",
                    "truncated data: expected " + std::to_string(raw.size()) + " bytes for shape " + shape);
  std::vector<double> flat(n);
  if (descr == "<f8")
    convert<double>(raw, n, flat.data());
  else if (descr == "<f4")
    convert<float>(raw, n, flat.data());
  else if (descr == "<i8")
    convert<std::int64_t>(raw, n, flat.data());
  else if (descr == "<u8")
    convert<std::uint64_t>(raw, n, flat.data());
  else if (descr == "<i4")
    convert<std::int32_t>(raw, n, flat.data());
  else if (descr == "<u4")
    convert<std::uint32_t>(raw, n, flat.data());
  else if (descr == "|i1")
    convert<std::int8_t>(raw, n, flat.data());
  else
    convert<std::uint8_t>(raw, n, flat.data());
  if (fortran == "True") return Eigen::Map<Eigen::MatrixXd>(flat.data(), rows, cols);
  if (fortran != "False")
    throw FileError(path, "", "fortran_order = " + fortran + ", expected True or False");
  return Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(flat.data(), rows,
                                                                                            cols);
}

void writeNpy(const std::string& path, const Eigen::Ref<const Eigen::MatrixXd>& M) {
  std::string h = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(M.rows()) + ", " +
                  std::to_string(M.cols()) + "), }";
  while ((10 + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FileError(path, "", "cannot create file");
  out.write("\x93NUMPY\x01\x00", 8);
  const unsigned char len[2] = {static_cast<unsigned char>(h.size() & 0xff),
                                static_cast<unsigned char>(h.size() >> 8)};
  out.write(reinterpret_cast<const char*>(len), 2);
  out << h;
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> R = M;
  out.write(reinterpret_cast<const char*>(R.data()), static_cast<std::streamsize>(R.size() * sizeof(double)));
  if (!out) throw FileError(path, "", "write failed");
}

}  // namespace snaprom
