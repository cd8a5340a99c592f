#pragma once
// Optimal (minimum-cost) assignment by the Hungarian method with row/column potentials
// [Kuhn 1955; Munkres 1957; the O(n²m) shortest-augmenting-path form of Jonker & Volgenant 1987].
// Used by modal alignment (seed 001 Sec. 2.2) to permute the modes of grid point i+1 onto those of i.
#include <Eigen/Dense>
#include <vector>

namespace snaprom {

struct AssignmentResult {
  std::vector<Eigen::Index> row_to_col;  // n_rows entries, each a distinct column
  double total_cost = 0.0;
};

// cost is n × m with n ≤ m (every row gets one distinct column), finite entries.
// Throws InputError otherwise.
AssignmentResult solveAssignment(const Eigen::Ref<const Eigen::MatrixXd>& cost);

}  // namespace snaprom
