#pragma once
// One MPC controller (seed 003 eq. (24)): condensed prediction (mpc/prediction.h), cost of eq. (23)
// (mpc/mpc_cost.h) and a box-constrained QP on the input deviations, solved by the own active-set
// solver (default, allocation-free per step) or the Ceres backend (cross-check). OSQP-style: built
// once; step() updates the model at the current ρ (or along the known schedule), the linear term
// and the bounds, warm-starts from the shifted previous plan and solves.
#include <Eigen/Dense>
#include <memory>
#include <string>

#include "mpc/box_qp.h"
#include "mpc/ceres_box_qp.h"
#include "mpc/mpc_cost.h"
#include "mpc/prediction.h"

namespace snaprom {

enum class QpBackend { own, ceres };
const char* toString(QpBackend b);
QpBackend qpBackendFromString(const std::string& s);

struct MpcControllerOptions {
  PredictionOptions prediction;
  MpcWeights weights;
  // Absolute bounds on the controlled channels (n_c each; empty: unbounded). Seed 003: |F_s| ≤ 3
  // in normalised units.
  Eigen::VectorXd u_min, u_max;
  QpBackend backend = QpBackend::own;
  // Warm start from the previous plan shifted by one step (last entry repeated); off: from zero.
  bool shift_warm_start = true;
  BoxQpOptions qp;
  CeresBoxQpOptions ceres;

  void validate(Eigen::Index nc) const;
};

struct MpcStepInfo {
  double seconds = 0.0;  // wall time of step(): model update, condensing, QP
  int qp_iterations = 0;
  bool qp_solved = false;
  bool outside_grid = false;    // ρ outside the model's grid (clamped / extrapolated)
  double predicted_cost = 0.0;  // J of eq. (23) at the plan
};

class MpcController {
 public:
  // Keeps a reference to `model`.
  MpcController(const LpvModel& model, MpcControllerOptions options);
  // Any condensed prediction (e.g. the aDMDc bank); options.prediction is then ignored.
  MpcController(std::unique_ptr<PredictionModel> prediction, MpcControllerOptions options);

  const PredictionModel& predictor() const { return *pred_; }
  const MpcCost& cost() const { return cost_; }
  int horizon() const { return pred_->horizon(); }
  Eigen::Index trackedSize() const { return cost_.trackedSize(); }

  // rho: n_rho × 1 (frozen at the current ρ) or n_rho × (N+1) (schedule ρ_{−1}, ρ_0 … ρ_{N−1}).
  // z_prev, u_prev (absolute, n_u), d (disturbance channels n_u × (N+1) absolute, or empty),
  // reference (N·n_t, absolute outputs over the horizon). Writes the absolute controlled inputs u_0
  // (n_c) to u_out.
  const MpcStepInfo& step(const Eigen::Ref<const Eigen::MatrixXd>& rho,
                          const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                          const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                          const Eigen::Ref<const Eigen::MatrixXd>& d,
                          const Eigen::Ref<const Eigen::VectorXd>& reference,
                          Eigen::Ref<Eigen::VectorXd> u_out);

  // Decision of the last step: input deviations ũ_0 … ũ_{N−1} (N·n_c).
  const Eigen::VectorXd& plan() const { return plan_; }
  const MpcStepInfo& lastStep() const { return info_; }
  // Absolute outputs the model predicts for the plan of the last step, ŷ_0 … ŷ_{N−1} (N·n_y).
  const Eigen::VectorXd& predictedOutputs() const { return y_pred_; }

 private:
  MpcControllerOptions options_;
  std::unique_ptr<PredictionModel> pred_;
  MpcCost cost_;
  void init();
  std::unique_ptr<BoxQpSolver> own_;
  std::unique_ptr<CeresBoxQpSolver> ceres_;
  Eigen::VectorXd y_free_, y_pred_, r_dev_, u_prev_dev_, lb_, ub_, plan_, warm_;
  MpcStepInfo info_;
  bool first_ = true;
};

}  // namespace snaprom
