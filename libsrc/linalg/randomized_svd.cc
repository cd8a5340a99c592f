#include "linalg/randomized_svd.h"

#ifdef __linux__
#include <sys/mman.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <sstream>
#include <string>

#include "core/error.h"
#include "linalg/gaussian_sketch.h"
#include "linalg/skinny_products.h"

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
  if (!(single_precision_min_ratio > 0.0 && single_precision_min_ratio < 1.0))
    throw OptionError("single_precision_min_ratio", num(single_precision_min_ratio), "must be in (0, 1)");
  if (!(fused_condition_limit >= 1.0))
    throw OptionError("fused_condition_limit", num(fused_condition_limit), "must be >= 1 (not NaN)");
  if (!(decay_warning_ratio > 0.0 && decay_warning_ratio <= 1.0))
    throw OptionError("decay_warning_ratio", num(decay_warning_ratio), "must be in (0, 1]");
}

namespace {

// Float copy of a dense matrix. Large buffers are 2 MB aligned and advised as transparent huge
// pages: first-touch page faults otherwise dominate the conversion on virtual machines (measured
// 1.5 s per 160 MB with 4 KB pages vs 0.05 s with huge pages on the bench machine, bench/README.md).
class FloatBuffer {
 public:
  explicit FloatBuffer(std::size_t count) {
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    const std::size_t bytes = std::max<std::size_t>(count, 1) * sizeof(float);
    if (bytes >= kHuge) {
      const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
      data_ = static_cast<float*>(std::aligned_alloc(kHuge, rounded));
#ifdef __linux__
      if (data_) madvise(data_, rounded, MADV_HUGEPAGE);  // advisory; failure only costs time
#endif
    } else {
      data_ = static_cast<float*>(std::malloc(bytes));
    }
    if (!data_) throw std::bad_alloc();
  }
  ~FloatBuffer() {
    std::free(data_);
  }
  FloatBuffer(const FloatBuffer&) = delete;
  FloatBuffer& operator=(const FloatBuffer&) = delete;
  float* data() const {
    return data_;
  }

 private:
  float* data_ = nullptr;
};

// Advises the 2 MB-aligned interior of a large block as transparent huge pages before its first
// touch: on the bench machine's VM a 4 KB first-touch page fault costs ≈ 10 µs (a fresh 20000 × 30
// block: 12 ms, a third of a 20000 × 500 fit), a 2 MB one ≈ 0.6 ms (bench/README.md).
void adviseHugePages(Eigen::MatrixXd& M) {
#ifdef __linux__
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const auto b = reinterpret_cast<std::uintptr_t>(M.data());
  const std::uintptr_t e = b + sizeof(double) * static_cast<std::uintptr_t>(M.size());
  const std::uintptr_t bb = (b + kHuge - 1) & ~(kHuge - 1), ee = e & ~(kHuge - 1);
  if (ee > bb) madvise(reinterpret_cast<void*>(bb), ee - bb, MADV_HUGEPAGE);  // advisory
#else
  (void)M;
#endif
}

// Thin Householder QR Y = Q R (m ≥ l): LAPACK dgeqrf + dorgqr when the build has LAPACKE (blocked,
// BLAS-3), else Eigen's HouseholderQR. R is written when non-null.
void householderQr(const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::MatrixXd& Q, Eigen::MatrixXd* R) {
  const Eigen::Index m = Y.rows(), l = Y.cols();
#ifdef EIGEN_USE_LAPACKE
  Q = Y;
  if (l == 0) {
    if (R) R->resize(0, 0);
    return;
  }
  Eigen::VectorXd tau(l);
  const auto lm = static_cast<lapack_int>(m), ll = static_cast<lapack_int>(l);
  lapack_int info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, lm, ll, Q.data(), lm, tau.data());
  if (info == 0) {
    if (R) *R = Q.topRows(l).triangularView<Eigen::Upper>();
    info = LAPACKE_dorgqr(LAPACK_COL_MAJOR, lm, ll, ll, Q.data(), lm, tau.data());
  }
  if (info != 0)
    throw NumericalError("randomizedSvd: LAPACK Householder QR of a " + std::to_string(m) + " x " +
                         std::to_string(l) + " block failed (info = " + std::to_string(info) + ")");
#else
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Y);
  if (R) *R = qr.matrixQR().topRows(l).triangularView<Eigen::Upper>();
  Q = Eigen::MatrixXd::Identity(m, l);
  qr.householderQ().applyThisOnTheLeft(Q);
#endif
}

}  // namespace

Eigen::MatrixXd orthonormalBasis(const Eigen::Ref<const Eigen::MatrixXd>& Y) {
  Eigen::MatrixXd Q;
  householderQr(Y, Q, nullptr);
  return Q;
}

namespace {

// CholeskyQR2 in place: Q ← Q R⁻¹ with R = R₂ R₁. Returns 0 on success; 1 when the first pass
// broke down (Q unchanged); 2 when the first pass lost too much orthogonality for the second to
// repair (then Q = Q₁ = Y R₁⁻¹ and R = R₁: a basis of the same span to finish by Householder).
int choleskyQr2InPlace(Eigen::Ref<Eigen::MatrixXd> Q, Eigen::MatrixXd& R) {
  const Eigen::Index l = Q.cols();
  if (Q.rows() < l) return 1;
  // Orthogonality loss of the first pass that the second still repairs to O(u): ‖Q₁ᵀQ₁ − I‖_F ≈
  // u·cond(Y)², so this admits cond(Y) up to about 3e7 (Yamamoto et al. 2015, ETNA 44, Thm. 3.2).
  constexpr double kFirstPassOrthogonality = 0.1;
  Eigen::MatrixXd G(l, l), Rp(l, l);
  for (int pass = 0; pass < 2; ++pass) {
    G.setZero();
    G.selfadjointView<Eigen::Lower>().rankUpdate(Q.transpose());  // G = QᵀQ (SYRK)
    if (pass == 1) {
      Eigen::MatrixXd D = G.selfadjointView<Eigen::Lower>();
      D.diagonal().array() -= 1.0;
      if (!(D.norm() <= kFirstPassOrthogonality)) return 2;
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(G);  // G = RᵀR
    if (llt.info() != Eigen::Success) return pass + 1;
    Rp = llt.matrixU();
    if (!(Rp.diagonal().array() > 0.0).all() || !Rp.allFinite()) return pass + 1;
    Rp.triangularView<Eigen::Upper>().solveInPlace<Eigen::OnTheRight>(Q);  // Q ← Q R⁻¹ (TRSM)
    if (pass == 0)
      R = Rp;
    else
      R = Rp.triangularView<Eigen::Upper>() * R;  // Y = Q R₂ R₁
  }
  return 0;
}

}  // namespace

bool choleskyQr2(const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::MatrixXd& Q, Eigen::MatrixXd& R) {
  Q = Y;
  return choleskyQr2InPlace(Q, R) == 0;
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

namespace {

// The algorithm; `dense` (optional) is A in memory for the kernel, `Af` (optional) a float copy of
// A for the range-finder products.
SvdResult randomizedSvdImpl(const LinearOperator& A, const Eigen::Ref<const Eigen::MatrixXd>* dense,
                            const Eigen::Map<const Eigen::MatrixXf>* Af,
                            const RandomizedSvdOptions& options) {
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

  const bool cholesky = options.orthonormalisation == RandomizedSvdOptions::Orthonormalisation::kCholeskyQr2;
  double t_products = 0.0, t_orth = 0.0;
  Eigen::MatrixXd T;  // work block of the orthonormalisations
  // Y ← orth(Y), and R of Y = Q R when requested.
  auto orthonormalise = [&](Eigen::MatrixXd& Y, Eigen::MatrixXd* R) {
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::MatrixXd Rw;
    // In place (no m × l work block to allocate and first-touch); Householder when refused.
    const int status = cholesky ? choleskyQr2InPlace(Y, Rw) : 1;
    if (status != 0) {
      Eigen::MatrixXd Rh;
      householderQr(Y, T, &Rh);
      Y.swap(T);
      Rw = status == 2 ? Eigen::MatrixXd(Rh.triangularView<Eigen::Upper>() * Rw) : Rh;  // Y = Q₁R₁ = Q R_h R₁
    }
    if (R) *R = std::move(Rw);
    t_orth += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  bool single = Af != nullptr;  // range-finder products in float32 (SGEMM)
  long float_passes = 0;
  // In-memory products run with the block padded by zero columns to a multiple of 8: OpenBLAS's
  // GEMM kernels unroll 8 columns, and l = 30 ran at 16 GFLOP/s against 22 GFLOP/s for 32 on the
  // bench machine (bench/README.md), more than the 7 % of extra flops. The zero columns never mix
  // into the others (each output column is A times its own input column).
  constexpr Eigen::Index kUnroll = 8;
  const Eigen::Index lp = (dense || Af) ? (l + kUnroll - 1) / kUnroll * kUnroll : l;
  Eigen::MatrixXd inM, inN, outM, outN;  // persistent padded blocks (no page faults per product)
  Eigen::MatrixXf inMf, inNf, outMf, outNf;
  if (single) {
    inMf = Eigen::MatrixXf::Zero(m, lp);
    inNf = Eigen::MatrixXf::Zero(n, lp);
    outMf.resize(m, lp);
    outNf.resize(n, lp);
  }
  auto product = [&](bool transpose, const Eigen::MatrixXd& X, Eigen::MatrixXd& Y, bool range_finder) {
    const auto t0 = std::chrono::steady_clock::now();
    if (single && range_finder) {
      Eigen::MatrixXf& in = transpose ? inMf : inNf;
      Eigen::MatrixXf& out = transpose ? outNf : outMf;
      in.leftCols(l) = X.cast<float>();
      if (transpose)
        out.noalias() = Af->transpose() * in;
      else
        out.noalias() = *Af * in;
      Y = out.leftCols(l).cast<double>();
      ++float_passes;
    } else if (lp != l) {
      Eigen::MatrixXd& in = transpose ? inM : inN;
      Eigen::MatrixXd& out = transpose ? outN : outM;
      if (in.cols() != lp) {  // on first use: the kernel path never needs them
        in = Eigen::MatrixXd::Zero(X.rows(), lp);
        out.resize(transpose ? n : m, lp);
      }
      in.leftCols(l) = X;
      if (transpose)
        A.applyTranspose(in, out);
      else
        A.apply(in, out);
      Y = out.leftCols(l);
    } else if (transpose) {
      A.applyTranspose(X, Y);
    } else {
      A.apply(X, Y);
    }
    t_products += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  Eigen::MatrixXd Q(m, l), Z(n, l), R;
  adviseHugePages(Q);
  Eigen::MatrixXd Omega;
  {
    ScopedTimer t(res.timings, "sketch");
    Omega = gaussianMatrix(n, l, options.seed);
  }
  const bool kernel = dense && options.native_kernel && skinnyProductsAvailable();
  long kernel_products = 0;
  SkinnyWorkspace workspace;
  // Y = A W and Z = Aᵀ Y: one pass of the kernel, or two products.
  auto fusedStep = [&](const Eigen::MatrixXd& W, Eigen::MatrixXd& Y, Eigen::MatrixXd& Zo) {
    if (kernel) {
      const auto t0 = std::chrono::steady_clock::now();
      skinnyProducts(*dense, W, Y, &Zo, &workspace);
      kernel_products += 2;
      t_products += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } else if (dense) {  // BLAS products of an in-memory matrix (padded, see above)
      product(false, W, Y, false);
      if (!Y.allFinite()) return;
      product(true, Y, Zo, false);
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      A.applyNormal(W, Y, Zo);  // one pass when the operator can (linalg/linear_operator.h)
      t_products += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  auto condition = [](const Eigen::MatrixXd& Rt) {
    const Eigen::VectorXd sr = Eigen::JacobiSVD<Eigen::MatrixXd>(Rt).singularValues();
    return sr(sr.size() - 1) > 0.0 ? sr(0) / sr(sr.size() - 1) : std::numeric_limits<double>::infinity();
  };
  bool fused = options.fused_power_steps && !single;
  double unfused_cond = 0.0;  // cond(Z) that switched the fused steps off (0: never)
  const auto nonFinite = [] { return InputError("randomizedSvd: the operator produced NaN/Inf (A Ω)"); };
  Eigen::MatrixXd W;  // current n × l block: Ω, then orth(AᵀA W)
  if (fused) {
    W.swap(Omega);
  } else {
    product(false, Omega, Q, true);  // Y = AΩ, HMT Alg. 4.1 step 2
    if (!Q.allFinite()) throw nonFinite();
    orthonormalise(Q, single ? &R : nullptr);
  }
  if (single) {
    // Float round-off (≈ 6e-8 ‖A‖) must stay far below the trailing singular values of the sketch.
    const Eigen::VectorXd sr = Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues();
    if (!(sr(sr.size() - 1) >= options.single_precision_min_ratio * sr(0))) {
      single = false;
      res.warnings.push_back(
          {"single_precision_off",
           "randomized SVD: the data span a range too wide for single precision (sigma_l / "
           "sigma_1 of the sketch = " +
               num(sr(sr.size() - 1) / sr(0)) + " < " + num(options.single_precision_min_ratio) +
               "); the power iterations ran in double precision"});
    }
  }
  bool have_bt = false;  // Z holds Bᵀ = AᵀQ for the final Q
  for (int it = 0; it <= options.power_iterations; ++it) {
    const bool last = it == options.power_iterations;
    if (fused) {
      fusedStep(W, Q, Z);  // Q ← Y = A W, Z = AᵀY = AᵀA W
      if (!Q.allFinite()) throw nonFinite();
      if (!Z.allFinite()) throw InputError("randomizedSvd: the operator produced NaN/Inf (Aᵀ A W)");
      if (last) {
        Eigen::MatrixXd Ry;
        orthonormalise(Q, &Ry);  // Y = Q R_y
        if (condition(Ry) * condition(Ry) <= options.fused_condition_limit) {
          Ry.triangularView<Eigen::Upper>().solveInPlace<Eigen::OnTheRight>(Z);  // Bᵀ = AᵀY R_y⁻¹
          have_bt = true;
        }
        break;
      }
      Eigen::MatrixXd Rz;
      orthonormalise(Z, &Rz);
      W.swap(Z);
      const double cz = condition(Rz);
      if (!(cz <= options.fused_condition_limit)) {
        fused = false;
        unfused_cond = cz;
      }
      continue;
    }
    if (W.size() > 0) {  // HMT Alg. 4.4: Q = orth(A W)
      product(false, W, Q, true);
      orthonormalise(Q, nullptr);
    }
    if (last) break;
    product(true, Q, Z, true);  // W = orth(AᵀQ)
    orthonormalise(Z, nullptr);
    W.swap(Z);
  }
  if (!have_bt) product(true, Q, Z, false);  // Z = AᵀQ = Bᵀ, always in double
  // Bᵀ = Q_b R, R = U_r Σ V_rᵀ  ⇒  B = V_r Σ (Q_b U_r)ᵀ, so U = Q V_r, V = Q_b U_r (HMT Alg. 5.1).
  orthonormalise(Z, &R);
  res.timings.emplace_back("products", t_products);
  res.timings.emplace_back("orthonormalise", t_orth);
  {
    ScopedTimer t(res.timings, "small_svd");
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    if (svd.info() != Eigen::Success)
      throw NumericalError("randomizedSvd: SVD of the projected matrix failed");
    res.sketch_singular_values = svd.singularValues();
    res.S = res.sketch_singular_values.head(k);
    res.U.resize(m, k);
    adviseHugePages(res.U);
    res.U.noalias() = Q * svd.matrixV().leftCols(k);
    res.V.noalias() = Z * svd.matrixU().leftCols(k);
  }
  res.passes = A.passes() - passes0 + kernel_products + float_passes + (Af ? 1 : 0);
  if (options.error_estimate_iterations > 0) {
    ScopedTimer t(res.timings, "error_estimate");
    res.residual_norm_estimate =
        residualNormEstimate(A, res.U, res.S, res.V, options.error_estimate_iterations, options.seed);
  }
  const Eigen::VectorXd& s = res.sketch_singular_values;
  if (s(0) == 0.0) {
    res.warnings.push_back(
        {"zero_operator", "randomized SVD: the data are all zero (every singular value is 0)"});
  } else if (s(k - 1) <= 1e-14 * s(0)) {
    Eigen::Index r = 0;
    while (r < k && s(r) > 1e-14 * s(0)) ++r;
    res.warnings.push_back(
        {"rank_deficient", "randomized SVD: the data have numerical rank " + std::to_string(r) +
                               ", fewer than the " + std::to_string(k) +
                               " directions asked for (sigma_k / sigma_1 = " + num(s(k - 1) / s(0)) +
                               "): the extra ones are round-off"});
  } else if (l > k && s(l - 1) > options.decay_warning_ratio * s(k - 1)) {
    res.warnings.push_back(
        {"not_decayed", "randomized SVD: the singular values have not decayed beyond rank " +
                            std::to_string(k) + " (sigma_l / sigma_k = " + num(s(l - 1) / s(k - 1)) + " > " +
                            num(options.decay_warning_ratio) +
                            "): the last singular vectors may be inaccurate (more power iterations help)"});
  }
  if (unfused_cond > 0.0 && (res.warnings.empty() || (res.warnings.back().code != "rank_deficient" &&
                                                      res.warnings.back().code != "zero_operator")))
    res.warnings.push_back(
        {"power_steps_unfused", "randomized SVD: a power iteration was ill-conditioned (condition " +
                                    num(unfused_cond) + " > " + num(options.fused_condition_limit) +
                                    "); the remaining ones re-orthonormalised after every product (slower, "
                                    "as accurate)"});
  return res;
}

}  // namespace

SvdResult randomizedSvd(const LinearOperator& A, const RandomizedSvdOptions& options) {
  options.validate();
  const auto* dense = dynamic_cast<const DenseOperator*>(&A);
  SvdResult res = randomizedSvdImpl(A, dense ? &dense->matrix() : nullptr, nullptr, options);
  if (options.single_precision_iterations)
    res.warnings.push_back({"single_precision_off",
                            "randomized SVD: single-precision iterations need the data in memory; "
                            "they ran in double precision"});
  return res;
}

SvdResult randomizedSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, const RandomizedSvdOptions& options) {
  options.validate();
  const DenseOperator op(A);
  if (!options.single_precision_iterations) return randomizedSvdImpl(op, &A, nullptr, options);
  const auto t0 = std::chrono::steady_clock::now();
  const FloatBuffer buffer(static_cast<std::size_t>(A.rows()) * static_cast<std::size_t>(A.cols()));
  Eigen::Map<Eigen::MatrixXf> Aw(buffer.data(), A.rows(), A.cols());
#pragma omp parallel for schedule(static)
  for (Eigen::Index j = 0; j < A.cols(); ++j) Aw.col(j) = A.col(j).cast<float>();
  const double t_convert = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Eigen::Map<const Eigen::MatrixXf> Af(buffer.data(), A.rows(), A.cols());
  if (!Af.allFinite())
    throw InputError("randomizedSvd: the matrix has entries that are NaN/Inf or overflow float32");
  SvdResult res = randomizedSvdImpl(op, &A, &Af, options);
  res.timings.insert(res.timings.begin(), {"convert_float", t_convert});
  return res;
}

}  // namespace snaprom
