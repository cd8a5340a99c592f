#pragma once
// Why a fitted model predicts well or badly (issue 5: IOROM on the built-in plant). Per method and
// order, separating the three places an error can come from:
//   * the basis: how much of the training states (what a POD basis is built to span) and of the
//     validation states the fixed basis V spans, ‖(I − VVᵀ)(X − x̄)‖_F / ‖X − x̄‖_F;
//   * the regression: one-step residuals ‖T − ΘΦ‖_F/‖T‖_F of seed 003 eq. (21) and the stability
//     of the local models (ρ(F_j));
//   * with the solver's operators stored in the dataset (`plant export-linear`): the error of the
//     same basis with the exact operators, F_j = W_jᵀA_jV, G_j = W_jᵀB_j, L_j = W_jᵀR_j, H_j = C_jV
//     (W_j = V for IOROM: Galerkin; BMD's W_j: Petrov–Galerkin), simulated like the fitted model.
//     When this error is as large as the fitted model's, the basis — not the regression — limits it;
//     and the share of the primary output the projection itself loses on the validation states,
//     ‖c_j(x − V W_jᵀx)‖ / ‖c_j x‖ (c_j the output row of C_j, interpolated along ρ): a basis can
//     span most of the state norm and still miss the few states an output is made of.
#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "core/linear_model.h"
#include "core/trajectory.h"
#include "rom/rom_common.h"
#include "studies/error_metrics.h"
#include "studies/method_sweep.h"

namespace snaprom {

struct ModelDiagnostic {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string method;
  int order = 0;
  double median_residual = kNaN, max_residual = kNaN;  // one-step regression residual over the points
  double max_spectral_radius = kNaN;                   // max_j ρ(F_j)
  int unstable_points = 0;                             // local models with ρ(F_j) ≥ 1
  int points = 0;
  double train_unexplained = kNaN;       // % of the training states outside span(V) (LPV models)
  double validation_unexplained = kNaN;  // % of the validation runs' states outside span(V)
  double exact_projection_error = kNaN;  // median over the cases of the primary-output error (%)
  double output_projection_loss = kNaN;  // % of the primary output lost by x → V W_jᵀ x (operators)
  double fitted_error = kNaN;            // the fitted model's median error on the same cases (%)
};

// A validation run along a parameter trajectory (n_rho × N).
struct DiagnosticCase {
  const Trajectory* run = nullptr;
  Eigen::MatrixXd rho;
};

// Trims of `data` interpolated linearly (clamped) along rho: output trim (n_y × N), state trim
// (n_x × N).
Eigen::MatrixXd outputTrimAlong(const RomData& data, const Eigen::Ref<const Eigen::MatrixXd>& rho);
Eigen::MatrixXd stateTrimAlong(const RomData& data, const Eigen::Ref<const Eigen::MatrixXd>& rho);

// Diagnostics of every sweep at `orders` (orders a sweep did not fit are skipped). `operators`:
// one per point of `training` in grid order, or empty (no exact-projection reference). Runs without
// states contribute no validation_unexplained. `output_lag`: ŷ_k predicts y_{k+lag}.
std::vector<ModelDiagnostic> modelDiagnostics(const std::vector<MethodSweep>& sweeps, const RomData& training,
                                              const std::vector<const LinearModel*>& operators,
                                              const std::vector<DiagnosticCase>& cases,
                                              const std::vector<int>& orders, int primary_output,
                                              int output_lag, const ErrorNormalisation& scale = {});

}  // namespace snaprom
