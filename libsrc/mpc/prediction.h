#pragma once
// Condensed MPC prediction of an LPV reduced model (seed 003 eq. (20) unrolled over N_c steps):
//   Ỹ = Θ V + ỹ_free,   Ỹ = [ỹ_0; …; ỹ_{N−1}],   V = [ũ_0; …; ũ_{N−1}] (controlled channels only),
// so that the cost of eq. (23) becomes a QP in V (mpc/mpc_cost.h).
//
// Timing. At MPC step t the controller knows the reduced state z_{−1} := z_{t−1}, the applied input
// u_{−1} := u_{t−1} and ρ_{−1} := ρ_{t−1}; it chooses u_0 … u_{N−1} (u_k := u_{t+k}). Because the
// models have a feed-through of the *next* input (L, P: the no-penetration condition of the plant is
// algebraic at k+1), ỹ_0 = y_t already depends on u_0 and u_1. With models M_k at ρ_k (frozen: every
// M_k = M(ρ_t); schedule: M(ρ_{t+k}) along the known speed schedule) and ū_k := ū(ρ_k):
//   z_k = F_{k−1} z_{k−1} + G_{k−1}(u_{k−1} − ū_{k−1}) + L_{k−1}(u_k − ū_{k−1}) + (z̄_{k−1} − z̄_k),
//   ỹ_k = y_k − ȳ_k = H_k z_k + D_k(u_k − ū_k) + P_k(u_{k+1} − ū_k),       k = 0 … N−1,
// exactly as lpv/lpv_simulator.h (both deviations of a step w.r.t. the trim of that step's point).
// The decision variables are the input deviations ũ_k = u_k − ū_k of the controlled channels (not
// increments: the input bounds of seed 003 (24c) stay simple boxes, the increments enter the cost
// through MΔ). The input after the horizon, needed by L_{N−1}… and P_{N−1}, is held: u_N := u_{N−1}
// (TailInput::hold, as the LPV simulator's last sample) or set to the trim (TailInput::trim).
// Non-controlled channels are measured disturbances with given values over the horizon (default:
// held at u_{−1}).
//
// Per-step use does not allocate for 1-D grids and linear interpolation: construct once, then
// freeze()/schedule() and freeResponse() each step.
#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "lpv/interpolation.h"
#include "lpv/local_model.h"
#include "lpv/lpv_model.h"
#include "mpc/condensing.h"

namespace snaprom {

enum class TailInput { hold, trim };

struct PredictionOptions {
  // N_c, the number of predicted samples and of decision inputs (seed 003 Sec. 4.4: 10).
  int horizon = 10;
  // Model input channels the MPC decides (indices into 0 … n_u−1); empty: all channels.
  std::vector<int> controlled;
  // u_N after the horizon: hold the last decision (default) or the trim.
  TailInput tail = TailInput::hold;

  // Throws OptionError naming the field, the value and the rule (nu: the model's n_u).
  void validate(Eigen::Index nu) const;
};

// What the cost and the controller need from a condensed prediction (LPV model: Predictor; aDMDc
// bank: BankPredictor in mpc/bank_prediction.h).
class PredictionModel {
 public:
  virtual ~PredictionModel() = default;
  virtual int horizon() const = 0;
  virtual Eigen::Index ny() const = 0;
  virtual Eigen::Index nu() const = 0;
  virtual Eigen::Index nc() const = 0;
  virtual Eigen::Index stateSize() const = 0;  // length of z_prev in freeResponse()
  virtual const std::vector<int>& controlled() const = 0;
  virtual bool freeze(const Eigen::Ref<const Eigen::VectorXd>& rho) = 0;
  virtual bool schedule(const Eigen::Ref<const Eigen::MatrixXd>& rho) = 0;
  virtual const Eigen::MatrixXd& theta() const = 0;
  virtual void freeResponse(const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                            const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                            const Eigen::Ref<const Eigen::MatrixXd>& d,
                            Eigen::Ref<Eigen::VectorXd> y_free) = 0;
  virtual const Eigen::VectorXd& ybar() const = 0;
  virtual const Eigen::VectorXd& ubar() const = 0;
  virtual const Eigen::VectorXd& ubarPrev() const = 0;
};

class Predictor : public PredictionModel {
 public:
  // Keeps a reference to `model` (must outlive the predictor). Allocates all workspaces.
  Predictor(const LpvModel& model, PredictionOptions options = {});

  int horizon() const override { return N_; }
  Eigen::Index nz() const { return nz_; }
  Eigen::Index ny() const override { return ny_; }
  Eigen::Index nu() const override { return nu_; }
  Eigen::Index nc() const override { return nc_; }  // controlled channels
  Eigen::Index stateSize() const override { return nz_; }
  const std::vector<int>& controlled() const override { return ch_.list; }

  // Frozen-parameter prediction: ρ_{−1} = ρ_0 = … = ρ_{N−1} = rho. Returns true if rho lies outside
  // the grid (clamped / extrapolated per the model's policy; error policy throws InputError).
  // A frozen model is shift-invariant, so Θ is block Toeplitz and is built from the N Markov
  // blocks (O(N n_z² n_c) instead of O(N² n_z² n_c)); freezing at the ρ of the previous freeze()
  // keeps Θ and the trims.
  bool freeze(const Eigen::Ref<const Eigen::VectorXd>& rho) override;
  bool freeze(double rho);
  // Along a known schedule: rho is n_rho × (N+1), columns ρ_{−1}, ρ_0, …, ρ_{N−1}.
  bool schedule(const Eigen::Ref<const Eigen::MatrixXd>& rho) override;

  // Θ: (N·n_y) × (N·n_c), block (k, j) = ∂ỹ_k/∂ũ_j. Valid after freeze()/schedule().
  const Eigen::MatrixXd& theta() const override { return theta_; }
  // ỹ_free (N·n_y) for V = 0 from z_{−1} (n_z), u_{−1} (n_u, absolute) and the disturbance channels
  // d (n_u × (N+1) absolute, columns k = 0 … N; rows of controlled channels ignored; an empty matrix
  // holds u_{−1}). Includes every trim offset of the schedule.
  void freeResponse(const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                    const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                    const Eigen::Ref<const Eigen::MatrixXd>& d, Eigen::Ref<Eigen::VectorXd> y_free) override;
  // Stacked output trims ȳ(ρ_k) (N·n_y; absolute outputs = Ỹ + ybar) and controlled input trims
  // ū(ρ_k) (N·n_c; absolute inputs = V + ubar) of the current schedule; ū(ρ_{−1}) of the controlled
  // channels (for Δũ_0 = ũ_0 − ũ_{−1}).
  const Eigen::VectorXd& ybar() const override { return ybar_; }
  const Eigen::VectorXd& ubar() const override { return ubar_; }
  const Eigen::VectorXd& ubarPrev() const override { return ubar_prev_; }
  // Local model of horizon step k (−1 … N−1) for the current schedule.
  const LocalModel& model(int k) const { return *slot_[static_cast<std::size_t>(k + 1)]; }

  // State z_{k+1} and output ỹ_k of one step of eq. (20) for full absolute inputs — the
  // step-by-step reference the condensed form reproduces (used by tests and the export example).
  static void step(const LocalModel& from, const LocalModel& to, const Eigen::Ref<const Eigen::VectorXd>& z,
                   const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& u_next, Eigen::Ref<Eigen::VectorXd> z_next);

 private:
  void buildTheta();
  void buildThetaFrozen();
  void stackTrims();

  const LpvModel& model_;
  PredictionOptions options_;
  int N_;
  Eigen::Index nz_, nu_, ny_, nc_;
  internal::ControlledChannels ch_;
  std::unique_ptr<LpvInterpolator> interp_;
  std::vector<LocalModel> models_;       // N+1 interpolated models (schedule) or 1 (frozen)
  std::vector<const LocalModel*> slot_;  // slot_[k+1] = model of step k
  Eigen::MatrixXd theta_, Z_, Znext_, markov_, hmarkov_;
  Eigen::VectorXd ybar_, ubar_, ubar_prev_, rho1_, frozen_rho_;
  bool frozen_valid_ = false, frozen_outside_ = false;
  internal::FreeResponseWork work_;
  Eigen::MatrixXd dhold_;
};

}  // namespace snaprom
