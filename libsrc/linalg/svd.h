#pragma once
// SVD front end (docs/design.md §3): chooses the exact thin SVD below a size threshold and the randomized
// SVD above it, for a dense matrix or a matrix-free operator.
#include <Eigen/Dense>
#include <cstddef>

#include "linalg/exact_svd.h"
#include "linalg/linear_operator.h"
#include "linalg/randomized_svd.h"
#include "linalg/svd_result.h"

namespace snaprom {

struct SvdOptions {
  enum class Method { kAuto, kExact, kRandomized };
  // kAuto: exact when min(m, n) ≤ exact_below, when the sketch would not be much narrower than
  // the matrix (4 (k + p) ≥ min(m, n): randomized work ∝ (2q+2)·m·n·l vs exact ∝ m·n·min(m,n)),
  // or when rank = 0 (all triplets); randomized otherwise.
  Method method = Method::kAuto;
  // Number of triplets k; 0 = all min(m, n) (exact only).
  Eigen::Index rank = 0;
  Eigen::Index exact_below = 200;
  // An operator is materialised (A·I, m·n doubles) for the exact SVD only up to this many entries.
  std::size_t max_dense_entries = std::size_t(1) << 28;  // 2 GiB of doubles
  // Options of the randomized SVD; its `rank` is overridden by `rank` above.
  RandomizedSvdOptions randomized;
  // Options of the exact SVD; its `rank` is overridden by `rank` above.
  ExactSvdOptions exact;
  void validate() const;
};

// Which method svd() would use for an m × n problem.
SvdOptions::Method chooseSvdMethod(Eigen::Index m, Eigen::Index n, const SvdOptions& options);

SvdResult svd(const Eigen::Ref<const Eigen::MatrixXd>& A, const SvdOptions& options);
// Operator version: the exact path materialises A (throws InputError when m·n > max_dense_entries).
SvdResult svd(const LinearOperator& A, const SvdOptions& options);

}  // namespace snaprom
