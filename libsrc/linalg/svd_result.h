#pragma once
// Result of every SVD in linalg/ (exact, randomized, front end): A ≈ U diag(S) Vᵀ with the
// diagnostics a user needs (method, passes over the data, sketch size, error estimate, warnings).
#include <Eigen/Dense>
#include <string>

#include "core/diagnostics.h"

namespace snaprom {

struct SvdResult {
  Eigen::MatrixXd U;   // m × k, orthonormal columns
  Eigen::VectorXd S;   // k singular values, decreasing
  Eigen::MatrixXd V;   // n × k, orthonormal columns
  std::string method;  // "gesdd", "bdcsvd", "jacobi" or "randomized"
  // Passes over the data: operator products for randomizedSvd (2q + 2, + 1 when the fused final
  // step recomputes Bᵀ = AᵀQ), file reads for streamedRandomizedSvd (io/streamed_operator.h, q + 1).
  long passes = 0;
  Eigen::Index sketch_size = 0;            // l = k + p (randomized), 0 for exact
  Eigen::VectorXd sketch_singular_values;  // all l singular values of QᵀA (randomized)
  double residual_norm_estimate = -1.0;    // estimate of ‖A − U S Vᵀ‖₂ when requested, else −1
  Warnings warnings;
  Timings timings;
  std::string summary() const;
};

}  // namespace snaprom
