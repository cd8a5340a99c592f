#pragma once
// Cost of seed 003 eq. (23) over the horizon, condensed with the prediction Ỹ = Θ V + ỹ_free
// (mpc/prediction.h):
//   J(V) = Σ_k ‖ỹ_k − r_k‖²_N + ‖ũ_k‖²_M + ‖Δũ_k‖²_{MΔ},  Δũ_k = ũ_k − ũ_{k−1}  (ũ_{−1} applied)
//        = ½ VᵀH V + fᵀV + c,
//   H = 2(ΘₜᵀN̄Θₜ + M̄ + SᵀM̄ΔS),  f = 2(ΘₜᵀN̄(ỹ_free,t − r) − [MΔ ũ_{−1}; 0; …]),
// with Θₜ the rows of the tracked outputs, N̄, M̄, M̄Δ block diagonal and S the block difference
// matrix. r is in the coordinates of ỹ (reference minus ȳ(ρ_k)). update*() do not allocate.
#include <Eigen/Dense>
#include <vector>

#include "mpc/prediction.h"

namespace snaprom {

struct MpcWeights {
  // Tracked output channels (indices into the model's n_y outputs); empty: all outputs.
  std::vector<int> outputs;
  // N (n_t × n_t), M and MΔ (n_c × n_c), symmetric; N, MΔ ⪰ 0, M + MΔ ≻ 0 is not required but
  // H must be positive definite (it is whenever M ≻ 0). Seed 003 Sec. 4.4, lift tracking: N = 1300,
  // M = 10, MΔ = 0.1 (normalised input); bending: N = 13000.
  Eigen::MatrixXd N, M, M_delta;

  // Scalar weights times identity for n_t tracked outputs and n_c controlled inputs.
  static MpcWeights scalar(std::vector<int> outputs, double n, double m, double m_delta, Eigen::Index nt,
                           Eigen::Index nc);
  // Throws OptionError naming the field and the expected size / rule.
  void validate(Eigen::Index ny, Eigen::Index nc) const;
};

class MpcCost {
 public:
  // Keeps a reference to `predictor`. Allocates all workspaces.
  MpcCost(const PredictionModel& predictor, MpcWeights weights);

  Eigen::Index size() const { return n_; }          // N·n_c decision variables
  Eigen::Index trackedSize() const { return nt_; }  // n_t
  const std::vector<int>& trackedOutputs() const { return outputs_; }

  // After Predictor::freeze()/schedule(): H from Θ.
  void updateHessian();
  // y_free (N·n_y, from Predictor::freeResponse), r (N·n_t, ỹ coordinates), u_prev_dev = ũ_{−1}
  // (n_c). Sets f and c.
  void updateLinear(const Eigen::Ref<const Eigen::VectorXd>& y_free,
                    const Eigen::Ref<const Eigen::VectorXd>& r,
                    const Eigen::Ref<const Eigen::VectorXd>& u_prev_dev);

  const Eigen::MatrixXd& hessian() const { return H_; }
  const Eigen::VectorXd& linear() const { return f_; }
  double constant() const { return c_; }
  // ½VᵀHV + fᵀV + c, i.e. J of eq. (23) for the decision V (allocation-free).
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& V) const;

 private:
  const PredictionModel& pr_;
  MpcWeights w_;
  std::vector<int> outputs_;
  int N_;
  Eigen::Index n_, nt_, nc_, ny_;
  Eigen::MatrixXd H_, theta_t_, ntheta_;
  Eigen::VectorXd f_, e_, ne_;
  mutable Eigen::VectorXd hv_;
  double c_ = 0.0;
};

}  // namespace snaprom
