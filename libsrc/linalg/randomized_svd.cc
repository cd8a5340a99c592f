#include "linalg/randomized_svd.h"

#include <cmath>
#include <sstream>
#include <string>

#include "core/error.h"
#include "linalg/gaussian_sketch.h"

namespace snaprom {

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

void RandomizedSvdOptions::validate() const {
  if (rank < 1) throw OptionError("rank", std::to_string(rank), "must be >= 1");
  if (oversampling < 0) throw OptionError("oversampling", std::to_string(oversampling), "must be >= 0");
  if (power_iterations < 0 || power_iterations > 100)
    throw OptionError("power_iterations", std::to_string(power_iterations), "must be in [0, 100]");
  if (error_estimate_iterations < 0 || error_estimate_iterations > 1000)
    throw OptionError("error_estimate_iterations", std::to_string(error_estimate_iterations),
                      "must be in [0, 1000]");
  if (!(decay_warning_ratio > 0.0 && decay_warning_ratio <= 1.0))
    throw OptionError("decay_warning_ratio", num(decay_warning_ratio), "must be in (0, 1]");
}

Eigen::MatrixXd orthonormalBasis(const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Y);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(Y.rows(), Y.cols());
  qr.householderQ().applyThisOnTheLeft(Q);
  return Q;
}

double residualNormEstimate(const LinearOperator& A, const Eigen::Ref<const Eigen::MatrixXd>& U,
                            const Eigen::Ref<const Eigen::VectorXd>& S,
                            const Eigen::Ref<const Eigen::MatrixXd>& V, int iterations, std::uint64_t seed) {
  // Power iteration on EᵀE, E = A − U S Vᵀ, applied matrix-free: E x = A x − U (S ∘ Vᵀx).
  Eigen::MatrixXd x = gaussianMatrix(A.cols(), 1, seed ^ 0x5DEECE66Dull);
  x /= x.norm();
  Eigen::MatrixXd y(A.rows(), 1), z(A.cols(), 1);
  double est = 0.0;
  for (int it = 0; it < iterations; ++it) {
    A.apply(x, y);
    y.noalias() -= U * (S.asDiagonal() * (V.transpose() * x));
    est = y.norm();
    if (est == 0.0) break;
    A.applyTranspose(y, z);
    z.noalias() -= V * (S.asDiagonal() * (U.transpose() * y));
    const double nz = z.norm();
    if (nz == 0.0) break;
    x = z / nz;
  }
  return est;
}

SvdResult randomizedSvd(const LinearOperator& A, const RandomizedSvdOptions& options) {
  options.validate();
  const Eigen::Index m = A.rows(), n = A.cols(), kmax = std::min(m, n);
  if (kmax == 0)
    throw InputError("randomizedSvd: the operator is empty (" + std::to_string(m) + " x " +
                     std::to_string(n) + ")");
  const Eigen::Index k = options.rank;
  if (k > kmax)
    throw InputError("randomizedSvd: rank " + std::to_string(k) +
                     " exceeds min(m, n) = " + std::to_string(kmax) + " of the " + std::to_string(m) + " x " +
                     std::to_string(n) + " operator");
  const Eigen::Index l = std::min(k + options.oversampling, kmax);
  SvdResult res;
  res.method = "randomized";
  res.sketch_size = l;
  const long passes0 = A.passes();

  Eigen::MatrixXd Q(m, l), Z(n, l);
  {
    ScopedTimer t(res.timings, "sketch");
    const Eigen::MatrixXd Omega = gaussianMatrix(n, l, options.seed);
    A.apply(Omega, Q);  // Y = AΩ, HMT Alg. 4.1 step 2
    if (!Q.allFinite()) throw InputError("randomizedSvd: the operator produced NaN/Inf (A Ω)");
    Q = orthonormalBasis(Q);
  }
  {
    ScopedTimer t(res.timings, "power_iterations");
    for (int it = 0; it < options.power_iterations; ++it) {  // HMT Alg. 4.4
      A.applyTranspose(Q, Z);
      Z = orthonormalBasis(Z);
      A.apply(Z, Q);
      Q = orthonormalBasis(Q);
    }
  }
  {
    ScopedTimer t(res.timings, "project");
    A.applyTranspose(Q, Z);  // Z = AᵀQ = Bᵀ
  }
  {
    ScopedTimer t(res.timings, "small_svd");
    // Bᵀ = Q_b R (Householder), R = U_r Σ V_rᵀ  ⇒  B = V_r Σ (Q_b U_r)ᵀ, so U = Q V_r, V = Q_b U_r.
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Z);
    const Eigen::MatrixXd R = qr.matrixQR().topRows(l).triangularView<Eigen::Upper>();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    if (svd.info() != Eigen::Success)
      throw NumericalError("randomizedSvd: SVD of the projected matrix failed");
    res.sketch_singular_values = svd.singularValues();
    res.S = res.sketch_singular_values.head(k);
    res.U.noalias() = Q * svd.matrixV().leftCols(k);
    Eigen::MatrixXd Vb = Eigen::MatrixXd::Zero(n, k);
    Vb.topRows(l) = svd.matrixU().leftCols(k);
    qr.householderQ().applyThisOnTheLeft(Vb);
    res.V = std::move(Vb);
  }
  res.passes = A.passes() - passes0;
  if (options.error_estimate_iterations > 0) {
    ScopedTimer t(res.timings, "error_estimate");
    res.residual_norm_estimate =
        residualNormEstimate(A, res.U, res.S, res.V, options.error_estimate_iterations, options.seed);
  }
  const Eigen::VectorXd& s = res.sketch_singular_values;
  if (s(0) == 0.0) {
    res.warnings.push_back({"zero_operator", "randomizedSvd: the operator is zero (all singular values 0)"});
  } else if (s(k - 1) <= 1e-14 * s(0)) {
    Eigen::Index r = 0;
    while (r < k && s(r) > 1e-14 * s(0)) ++r;
    res.warnings.push_back({"rank_deficient", "randomizedSvd: numerical rank " + std::to_string(r) +
                                                  " < requested rank " + std::to_string(k) +
                                                  " (sigma_k / sigma_1 = " + num(s(k - 1) / s(0)) + ")"});
  } else if (l > k && s(l - 1) > options.decay_warning_ratio * s(k - 1)) {
    res.warnings.push_back(
        {"not_decayed", "randomizedSvd: sigma_l / sigma_k = " + num(s(l - 1) / s(k - 1)) + " > " +
                            num(options.decay_warning_ratio) + ": flat spectrum beyond rank " +
                            std::to_string(k) +
                            "; trailing triplets may be inaccurate (raise power_iterations)"});
  }
  return res;
}

SvdResult randomizedSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, const RandomizedSvdOptions& options) {
  const DenseOperator op(A);
  return randomizedSvd(op, options);
}

}  // namespace snaprom
