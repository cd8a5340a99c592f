#pragma once
// Grid of scheduling-parameter values (docs/design.md §2.1): n_g points of n_rho ≥ 1 entries, stored sorted
// (lexicographically), no duplicates. Interpolation weights are linear in 1-D and multilinear on a
// rectilinear (tensor-product) grid when n_rho > 1.
#include <Eigen/Dense>
#include <string>
#include <utility>
#include <vector>

namespace snaprom {

enum class OutOfGrid { error, clamp, extrapolate };

const char* toString(OutOfGrid policy);
OutOfGrid outOfGridFromString(const std::string& s);

class Grid {
 public:
  Grid() = default;
  // `points` is n_g × n_rho. Throws InputError if unsorted, duplicated, empty or non-finite;
  // `what` prefixes the message (e.g. the file name).
  explicit Grid(Eigen::MatrixXd points, std::vector<std::string> parameter_names = {},
                const std::string& what = "grid");
  // 1-D convenience.
  static Grid fromValues(const std::vector<double>& values, const std::string& name = "rho");

  Eigen::Index size() const { return points_.rows(); }
  Eigen::Index dimension() const { return points_.cols(); }
  const Eigen::MatrixXd& points() const { return points_; }
  Eigen::VectorXd point(Eigen::Index j) const { return points_.row(j).transpose(); }
  double value(Eigen::Index j) const { return points_(j, 0); }  // n_rho = 1
  const std::vector<std::string>& parameterNames() const { return names_; }

  // True for n_rho = 1, or when the points are the full tensor product of per-axis values.
  bool isRectilinear() const;
  // Interpolation weights at rho: (grid index, weight) pairs summing to 1. Out of the grid range
  // it throws (error), projects onto the range (clamp) or extends the boundary cell linearly
  // (extrapolate). `outside` (optional) is set when rho lies outside the range.
  std::vector<std::pair<Eigen::Index, double>> weights(const Eigen::Ref<const Eigen::VectorXd>& rho,
                                                       OutOfGrid policy = OutOfGrid::error,
                                                       bool* outside = nullptr) const;
  std::vector<std::pair<Eigen::Index, double>> weights(double rho, OutOfGrid policy = OutOfGrid::error,
                                                       bool* outside = nullptr) const;
  // Index of the grid point equal to rho (within tol relative to the grid spacing), or -1.
  Eigen::Index find(const Eigen::Ref<const Eigen::VectorXd>& rho, double tol = 1e-9) const;

 private:
  Eigen::MatrixXd points_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> axes_;  // per-axis sorted unique values (rectilinear grids)
};

}  // namespace snaprom
