#pragma once
// Checks of a reduced gridded LPV model against the full-order grid (seed 000 Sec. 4, Figs. 11–12):
// pointwise ν-gap (seed 000 eq. 33) between full and reduced models at the grid points and at the
// midpoints between neighbours (full models linearly interpolated entry-wise — meaningful when the full
// grid shares one state coordinate system, as linearisations of one simulator do; reduced models by
// LpvModel::at), largest relative jump of reduced matrix entries between neighbours (continuity), and
// frozen-point poles (pole migration) before and after reduction.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/progress.h"
#include "lpv/lpv_model.h"
#include "mor/state_space.h"

namespace snaprom {

struct ReductionCheck {
  Eigen::VectorXd omega;                            // rad/s
  Eigen::MatrixXd nu_gap_grid;                      // n_ω × n_g: κ(full_k(jω), reduced_k(jω))
  Eigen::MatrixXd nu_gap_mid;                       // n_ω × (n_g − 1) at the midpoints (1-D grids)
  Eigen::VectorXd max_nu_gap_grid, max_nu_gap_mid;  // max over ω
  Eigen::VectorXd entry_jump;                       // per step: max |Δ[F G; H D]| / max |[F G; H D]|
  std::vector<Eigen::VectorXcd> poles_full, poles_reduced;  // per grid point
  // Per grid point, per ω: the frequency responses the grid ν-gap was computed from (for Bode plots).
  std::vector<std::vector<Eigen::MatrixXcd>> response_full, response_reduced;
  std::string summary() const;
};

// The grid points and midpoints run in parallel (core/parallel_for.h; results independent of the
// thread count); progress reports ("reduction check", done, total) count finished models. poles_full,
// when given (one vector per grid point, e.g. from the reduction), saves the eigenvalue problems of
// the full models. Throws InputError for mismatched counts.
ReductionCheck checkReduction(const std::vector<StateSpace>& full, const Grid& grid, const LpvModel& reduced,
                              const Eigen::Ref<const Eigen::VectorXd>& omega, const Progress& progress = {},
                              const std::vector<Eigen::VectorXcd>* poles_full = nullptr);

}  // namespace snaprom
