#pragma once
// Exact linear operators of a full-order solver at one grid point (docs/plant.md §2.5, docs/design.md §2.2
// model/):
//   x_{k+1} = A x_k + B u_k + R u_{k+1},  y_k = C x_k + D u_k + P u_{k+1}
// (continuous time when dt = 0 and R, P empty). R and P may be empty (treated as zero).
// One definition for the whole project: the dataset files and the solvers share it.
#include <Eigen/Dense>

namespace snaprom {

struct LinearModel {
  Eigen::MatrixXd A, B, R, C, D, P;
  double dt = 0.0;  // sample time of the operators (0: continuous or not recorded)

  Eigen::Index nx() const { return A.rows(); }
  Eigen::Index nu() const { return B.cols(); }
  Eigen::Index ny() const { return C.rows(); }
};

}  // namespace snaprom
