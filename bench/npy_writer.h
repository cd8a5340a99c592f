#pragma once
// A column-major double matrix as a NumPy .npy file (format 1.0, fortran_order), for the Python
// baselines of the benchmarks (read with numpy.load).
#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace snaprom::bench {

inline void writeNpy(const std::filesystem::path& file, const Eigen::MatrixXd& A) {
  std::ostringstream h;
  h << "{'descr': '<f8', 'fortran_order': True, 'shape': (" << A.rows() << ", " << A.cols() << "), }";
  std::string header = h.str();
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::ofstream out(file, std::ios::binary);
  out.write("\x93NUMPY\x01\x00", 8);
  const unsigned short len = static_cast<unsigned short>(header.size());
  out.put(char(len & 0xff));
  out.put(char(len >> 8));
  out << header;
  out.write(reinterpret_cast<const char*>(A.data()), std::streamsize(sizeof(double) * A.size()));
}

}  // namespace snaprom::bench
