#pragma once
// Dense LTI system (A, B, C, D) in continuous (dt = 0) or discrete time, the common currency of the
// model-based reduction code (docs/design.md §10), with frequency-response evaluation through a Hessenberg
// form (O(n²) per frequency after one O(n³) reduction) and the bilinear map used by the discrete H∞ norm.
#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "core/dataset.h"
#include "lpv/local_model.h"

namespace snaprom {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  double dt = 0.0;  // 0: continuous time

  Eigen::Index nx() const { return A.rows(); }
  Eigen::Index nu() const { return B.cols(); }
  Eigen::Index ny() const { return C.rows(); }
  bool continuous() const { return dt == 0.0; }

  // Throws InputError naming `what`, the matrix and its size when the sizes do not fit or an entry
  // is not finite. An empty D is replaced by zeros.
  void validate(const std::string& what = "system");
};

// A solver model x_{k+1} = A x_k + B u_k + R u_{k+1}, y_k = C x_k + D u_k (docs/plant.md §2.5) with R ≠ 0 is
// rewritten exactly in the state ξ = x − R u: ξ_{k+1} = A ξ_k + (B + A R) u_k, y_k = C ξ_k + (D + C R) u_k
// (same transfer function C(zI − A)⁻¹(B + zR) + D). P ≠ 0 (y depending on u_{k+1}) is refused.
StateSpace fromLinearModel(const LinearModel& m, double dt, const std::string& what = "model");
// Continuous or discrete reduced model of an LPV grid point (L, P must be empty).
StateSpace fromLocalModel(const LocalModel& m, double dt);

// G₁ − G₂ (order n₁ + n₂); both must have the same n_u, n_y and dt.
StateSpace difference(const StateSpace& g1, const StateSpace& g2);

// σ-shifted system G(s + σ) (seed 001 eq. 7): A − σI. Discrete time: G((1 + σ) z), i.e. A / (1 + σ)
// and B / (1 + σ), so that poles of modulus < 1 + σ become stable.
StateSpace shifted(const StateSpace& g, double sigma);

// Continuous system with the same H∞ norm as the discrete g under z = (1 + s)/(1 − s):
// Ac = (A + I)⁻¹(A − I), Bc = √2 (A + I)⁻¹B, Cc = √2 C (A + I)⁻¹, Dc = D − C(A + I)⁻¹B.
// A point s = jω maps to z = e^{jθ}, θ = 2 atan ω. Throws NumericalError if −1 is an eigenvalue.
StateSpace bilinearToContinuous(const StateSpace& g);

// Largest real part (continuous) or modulus (discrete) of the eigenvalues of A.
double spectralAbscissaOrRadius(const StateSpace& g);

// Evaluates G(jω) (continuous) or G(e^{jω dt}) (discrete) at many frequencies: A = Q H Qᵀ once,
// then one Hessenberg solve per frequency.
class FrequencyResponse {
 public:
  explicit FrequencyResponse(const StateSpace& g);
  // G at the complex point s (continuous) or z (discrete) directly.
  Eigen::MatrixXcd atPoint(std::complex<double> s) const;
  // G at angular frequency ω [rad/s] (continuous: s = jω; discrete: z = e^{jω dt}).
  Eigen::MatrixXcd at(double omega) const;
  // G at each of the frequencies [rad/s], in their order (the Hessenberg form is shared).
  std::vector<Eigen::MatrixXcd> at(const Eigen::Ref<const Eigen::VectorXd>& omega) const;
  // Largest singular value of G at ω.
  double sigmaMax(double omega) const;

 private:
  struct Workspace;
  Eigen::MatrixXcd solve(std::complex<double> s, Workspace& ws) const;
  // Row-major: the elimination in atPoint works along rows.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H_;
  Eigen::MatrixXd Bt_, Ct_, D_;
  double dt_ = 0.0;
};

// Largest singular value of a frequency-response value G (0 for an empty G).
double sigmaMax(const Eigen::Ref<const Eigen::MatrixXcd>& G);

// Bode data: magnitude |G_ij| and phase arg G_ij [rad] per frequency; entry (i, j) of output i,
// input j is stored in column i + n_y · j.
struct BodeData {
  Eigen::VectorXd omega;      // rad/s
  Eigen::MatrixXd magnitude;  // n_ω × (n_y n_u)
  Eigen::MatrixXd phase;      // n_ω × (n_y n_u), unwrapped along ω
  Eigen::MatrixXd sigma_max;  // n_ω × 1, largest singular value
};
BodeData bode(const StateSpace& g, const Eigen::Ref<const Eigen::VectorXd>& omega);

// n logarithmically spaced values from lo to hi (both > 0).
Eigen::VectorXd logspace(double lo, double hi, Eigen::Index n);

}  // namespace snaprom
