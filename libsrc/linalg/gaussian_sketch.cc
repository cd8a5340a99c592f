#include "linalg/gaussian_sketch.h"

#include <cmath>

namespace snaprom {

namespace {

// splitmix64 finalizer (Steele, Lea, Flood 2014): a bijective 64-bit mix.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Uniform on (0, 1]: 53 random bits.
double unit(std::uint64_t h) {
  return (static_cast<double>(h >> 11) + 1.0) * 0x1.0p-53;
}

}  // namespace

double gaussianEntry(std::uint64_t seed, std::uint64_t row, std::uint64_t col) {
  const std::uint64_t key =
      mix(mix(seed) ^ mix(row ^ 0xA0761D6478BD642Full)) ^ mix(col + 0xE7037ED1A0B428DBull);
  const double u1 = unit(mix(key)), u2 = unit(mix(key ^ 0x8EBC6AF09C88C6E3ull));
  // Box–Muller: sqrt(−2 ln u1) cos(2π u2)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
}

Eigen::MatrixXd gaussianMatrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed, Eigen::Index row0,
                               Eigen::Index col0) {
  Eigen::MatrixXd M(rows, cols);
  // Threads only for large blocks: a 2000 × 30 sketch takes ≈ 1 ms on one core, less than waking
  // a busy second thread on a loaded machine (bench/README.md).
  const bool parallel = rows * cols >= (Eigen::Index(1) << 17);
#pragma omp parallel for schedule(static) if (parallel)
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i)
      M(i, j) =
          gaussianEntry(seed, static_cast<std::uint64_t>(row0 + i), static_cast<std::uint64_t>(col0 + j));
  return M;
}

}  // namespace snaprom
