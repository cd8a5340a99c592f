#pragma once
// Seeded Gaussian test matrices for randomized sketches (Halko, Martinsson, Tropp 2011, §4.1).
// Counter-based: entry (i, j) is a pure function of (seed, i, j) (splitmix64 hash + Box–Muller), so
// any block can be generated on its own (streamed or blocked sketches) and the result does not
// depend on the thread count or the order of generation. No global RNG state.
#include <Eigen/Dense>
#include <cstdint>

namespace snaprom {

// Standard normal N(0, 1) sample number (row, col) of the stream `seed`.
double gaussianEntry(std::uint64_t seed, std::uint64_t row, std::uint64_t col);

// rows × cols block whose entry (i, j) is gaussianEntry(seed, row0 + i, col0 + j). Filled with
// OpenMP over columns (blocks of ≥ 2^17 entries); bit-identical for any thread count.
Eigen::MatrixXd gaussianMatrix(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed,
                               Eigen::Index row0 = 0, Eigen::Index col0 = 0);

}  // namespace snaprom
