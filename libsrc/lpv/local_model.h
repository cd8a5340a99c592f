#pragma once
// One local (frozen-parameter) reduced model in deviation form (docs/design.md §5, §6):
//   z_{k+1} = F z_k + G ũ_k + L ũ_{k+1},   ỹ_k = H z_k + D ũ_k + P ũ_{k+1},
// with ũ = u − ū and ỹ = y − ȳ. L = P = 0 when the model has no algebraic terms. For continuous-time
// models (dt = 0) F, G, H, D are the usual (A, B, C, D) and L, P are zero.
#include <Eigen/Dense>
#include <map>
#include <string>

namespace snaprom {

struct LocalModel {
  Eigen::MatrixXd F, G, L, H, D, P;
  Eigen::VectorXd zbar;  // reduced trim z̄_j = W_jᵀ x̄_j (BMD) or Qᵀ x̄_j (IOROM); n_z
  Eigen::VectorXd ubar;  // n_u
  Eigen::VectorXd ybar;  // n_y
  Eigen::VectorXd xbar;  // full-order trim, n_x (optional, empty when not stored)
  Eigen::MatrixXd W;     // BMD test space n_x × n_z with Wᵀ V = I (optional)
  Eigen::VectorXd hsv;   // Hankel singular values at this point (optional)
  std::map<std::string, double> diagnostics;  // e.g. spectral_radius, residual

  Eigen::Index nz() const { return F.rows(); }
  Eigen::Index nu() const { return G.cols(); }
  Eigen::Index ny() const { return H.rows(); }
  bool algebraic() const { return L.size() > 0 && P.size() > 0; }
};

}  // namespace snaprom
