#pragma once
// One recorded run: samples k = 0..n_s of x_k, u_k, y_k at the same time index (docs/design.md §2.1).
// Stored column-major with one column per sample, which is exactly the time-major [T+1, n]
// layout of the dataset file (docs/design.md §2.2).
#include <Eigen/Dense>
#include <string>

namespace snaprom {

enum class RunRole { training, validation, impulse, adjoint, initial_state };

const char* toString(RunRole role);
// Throws InputError naming the value for an unknown role.
RunRole runRoleFromString(const std::string& s);

struct Trajectory {
  std::string name;
  RunRole role = RunRole::training;
  int channel = -1;        // input channel (impulse) or direction index (initial_state); -1 if n/a
  double amplitude = 0.0;  // impulse / perturbation amplitude; 0 if n/a

  Eigen::MatrixXd x;    // n_x × (T+1); may have 0 rows for output-only runs
  Eigen::MatrixXd u;    // n_u × (T+1)
  Eigen::MatrixXd y;    // n_y × (T+1)
  Eigen::MatrixXd rho;  // n_rho × (T+1) for parameter-varying sweeps; empty for frozen points

  Eigen::Index samples() const { return u.cols() > 0 ? u.cols() : (y.cols() > 0 ? y.cols() : x.cols()); }
  bool hasStates() const { return x.rows() > 0 && x.cols() > 0; }
};

}  // namespace snaprom
