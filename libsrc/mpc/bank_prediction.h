#pragma once
// Condensed prediction of the parametric aDMDc bank (seed 003 Sec. 2.2 and 4.4): n_g local models,
// each in its own POD coordinates, run in parallel with the same input; the output is interpolated,
//   ŷ_k = Σ_j w_j(ρ_k) (ȳ_j + H_j z_{j,k} + D_j(u_k − ū_j) + P_j(u_{k+1} − ū_j)),
//   z_{j,k} = F_j z_{j,k−1} + G_j(u_{k−1} − ū_j) + L_j(u_k − ū_j),
// with linear weights w_j in ρ (1-D grids; interpolating outputs is interpolating the lifted states
// through a linear output map). Θ = Σ_j w_j(ρ_k) Θ_j row block by row block (Θ_j precomputed); the
// free response needs every member with a non-zero weight over the horizon, and advance() moves all
// n_g member states each sample — the cost seed 003 reports as an order of magnitude over BMD/IOROM.
// Decision variables ũ_k = u_k − ū(ρ_k), ū(ρ) = Σ_j w_j ū_j; ỹ relative to ȳ(ρ) = Σ_j w_j ȳ_j.
// The member state vector is the n_z·n_g stack [z_1; …; z_{n_g}].
#include <Eigen/Dense>
#include <vector>

#include "core/grid.h"
#include "lpv/local_model.h"
#include "mpc/prediction.h"

namespace snaprom {

class BankPredictor : public PredictionModel {
 public:
  // grid: 1-D, one value per member. Outside the grid the weights are clamped (policy clamp) or
  // InputError (error). Allocates everything here.
  BankPredictor(const Grid& grid, std::vector<LocalModel> members, PredictionOptions options,
                OutOfGrid policy = OutOfGrid::clamp);

  int horizon() const override { return N_; }
  Eigen::Index ny() const override { return ny_; }
  Eigen::Index nu() const override { return nu_; }
  Eigen::Index nc() const override { return nc_; }
  Eigen::Index stateSize() const override { return nz_ * ng_; }
  Eigen::Index members() const { return ng_; }
  const std::vector<int>& controlled() const override { return ch_.list; }
  bool freeze(const Eigen::Ref<const Eigen::VectorXd>& rho) override;
  bool schedule(const Eigen::Ref<const Eigen::MatrixXd>& rho) override;
  const Eigen::MatrixXd& theta() const override { return theta_; }
  void freeResponse(const Eigen::Ref<const Eigen::VectorXd>& z_prev,
                    const Eigen::Ref<const Eigen::VectorXd>& u_prev,
                    const Eigen::Ref<const Eigen::MatrixXd>& d, Eigen::Ref<Eigen::VectorXd> y_free) override;
  const Eigen::VectorXd& ybar() const override { return ybar_; }
  const Eigen::VectorXd& ubar() const override { return ubar_; }
  const Eigen::VectorXd& ubarPrev() const override { return ubar_prev_; }

  // One sample of every member: z ← F_j z + G_j(u − ū_j) + L_j(u_next − ū_j) (stacked, in place).
  void advance(Eigen::Ref<Eigen::VectorXd> z, const Eigen::Ref<const Eigen::VectorXd>& u,
               const Eigen::Ref<const Eigen::VectorXd>& u_next);
  // Interpolated output Σ_j w_j(ρ) ŷ_j for the stacked member states z (absolute).
  void output(double rho, const Eigen::Ref<const Eigen::VectorXd>& z,
              const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& u_next,
              Eigen::Ref<Eigen::VectorXd> y);

 private:
  bool weights(double rho, int k);  // fills w_.col(k); true when outside
  void combine();

  std::vector<double> axis_;
  std::vector<LocalModel> m_;
  std::vector<Eigen::MatrixXd> theta_j_;
  PredictionOptions options_;
  OutOfGrid policy_;
  int N_;
  Eigen::Index nz_, nu_, ny_, nc_, ng_;
  internal::ControlledChannels ch_;
  Eigen::MatrixXd w_;  // n_g × (N+1): weights of ρ_{−1}, ρ_0 … ρ_{N−1}
  Eigen::MatrixXd theta_;
  Eigen::VectorXd ybar_, ubar_, ubar_prev_, du_, du_next_, yk_;
  internal::FreeResponseWork work_;
};

}  // namespace snaprom
