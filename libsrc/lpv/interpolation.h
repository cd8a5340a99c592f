#pragma once
// Interpolation of gridded local models between grid points (docs/design.md §6), entry-wise on every matrix
// and trim:
//  * linear: piecewise linear in 1-D, multilinear on rectilinear (tensor-product) grids;
//  * monotone_cubic: piecewise cubic Hermite with the Fritsch–Carlson monotone slopes in the
//    weighted-harmonic-mean form of Fritsch & Butland (1984), as MATLAB `pchip` and SciPy
//    `PchipInterpolator`; 1-D grids only. Monotone data stay monotone, no overshoot.
// Outside the grid: error (default), clamp to the boundary point, or extrapolate (linear: the
// boundary cell extended; monotone_cubic: boundary value + boundary slope · distance, i.e. C¹).
#include <Eigen/Dense>
#include <vector>

#include "core/grid.h"
#include "lpv/local_model.h"

namespace snaprom {

struct LpvModel;

// Fritsch–Butland/Carlson slopes d_i at sorted distinct abscissae x (n ≥ 2) for every column of Y
// (n × m, one column per interpolated entry). Two points: the secant.
Eigen::MatrixXd pchipSlopes(const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::MatrixXd>& Y);

// Scalar PCHIP interpolant of (x, y) at xq (within [x_0, x_{n−1}]; clamped outside). For tests
// and for callers interpolating one curve.
double pchipInterpolate(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& y, double xq);

// Local model at rho = Σ value_weight_i · M(index_i) + Σ slope_weight_i · dM/dρ(index_i).
// Linear stencils have zero slope weights.
struct InterpolationStencil {
  std::vector<Eigen::Index> index;
  std::vector<double> value_weight;
  std::vector<double> slope_weight;
  bool outside = false;  // rho was outside the grid range (clamped or extrapolated)
  void clear() {
    index.clear();
    value_weight.clear();
    slope_weight.clear();
    outside = false;
  }
};

// Evaluates an LpvModel between grid points. Construction precomputes the PCHIP slopes of every
// entry (monotone_cubic); evaluate() then costs a few axpys per matrix and does not allocate once
// `out` has the right sizes. Keeps a reference to `model`, which must outlive the interpolator.
class LpvInterpolator {
 public:
  // Throws InputError for monotone_cubic on a grid with n_rho > 1, or when the model is invalid.
  explicit LpvInterpolator(const LpvModel& model);

  // Fills `out` (F, G, L, H, D, P, zbar, ubar, ybar, xbar; W as well when with_test_space and the
  // points store W). Returns true when rho lies outside the grid. Throws InputError (policy error).
  bool evaluate(const Eigen::Ref<const Eigen::VectorXd>& rho, LocalModel& out, OutOfGrid policy,
                bool with_test_space = false) const;
  // The weights only (no allocation after the first call with a given stencil size).
  void stencil(const Eigen::Ref<const Eigen::VectorXd>& rho, OutOfGrid policy, InterpolationStencil& s) const;

  const LpvModel& model() const { return model_; }

 private:
  const LpvModel& model_;
  std::vector<double> axis_;        // 1-D grid values
  std::vector<LocalModel> slopes_;  // monotone_cubic: entry-wise dM/dρ at every grid point
  mutable InterpolationStencil scratch_;
};

}  // namespace snaprom
