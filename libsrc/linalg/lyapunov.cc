#include "linalg/lyapunov.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace snaprom {

namespace internal {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

enum class Kind { kContinuous, kDiscrete };

const char* name(Kind k) {
  return k == Kind::kContinuous ? "solveContinuousLyapunov" : "solveDiscreteLyapunov";
}
// The same in the user's terms, for warnings (issue 19).
const char* equationName(Kind k) {
  return k == Kind::kContinuous ? "Lyapunov equation (Gramian)" : "Stein equation (discrete-time Gramian)";
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string formatComplex(std::complex<double> z) {
  std::ostringstream os;
  os.precision(6);
  os << z.real();
  if (z.imag() != 0.0) os << (z.imag() < 0 ? "-" : "+") << std::abs(z.imag()) << "i";
  return os.str();
}

void checkInputs(Kind kind, const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& Q) {
  const std::string who = name(kind);
  if (A.rows() != A.cols())
    throw InputError(who + ": A must be square, got " + std::to_string(A.rows()) + " x " +
                     std::to_string(A.cols()));
  if (Q.rows() != A.rows() || Q.cols() != A.cols())
    throw InputError(who + ": Q must be " + std::to_string(A.rows()) + " x " + std::to_string(A.rows()) +
                     " like A, got " + std::to_string(Q.rows()) + " x " + std::to_string(Q.cols()));
  if (!A.allFinite()) throw InputError(who + ": A has a NaN or Inf entry");
  if (!Q.allFinite()) throw InputError(who + ": Q has a NaN or Inf entry");
}

// Diagonal blocks (start, size) of a real Schur form; 2×2 blocks have a nonzero subdiagonal.
struct Blocks {
  std::vector<Index> start, size;
};

Blocks schurBlocks(const MatrixXd& T) {
  Blocks b;
  const Index n = T.rows();
  for (Index i = 0; i < n;) {
    const Index s = (i + 1 < n && T(i + 1, i) != 0.0) ? 2 : 1;
    b.start.push_back(i);
    b.size.push_back(s);
    i += s;
  }
  return b;
}

std::vector<std::complex<double>> blockEigenvalues(const MatrixXd& T, const Blocks& b) {
  std::vector<std::complex<double>> ev;
  for (std::size_t k = 0; k < b.start.size(); ++k) {
    const Index i = b.start[k];
    if (b.size[k] == 1) {
      ev.emplace_back(T(i, i), 0.0);
    } else {
      // eigenvalues of [[a b];[c d]]: (a+d)/2 ± sqrt(((a−d)/2)² + b c)
      const double a = T(i, i), bb = T(i, i + 1), c = T(i + 1, i), d = T(i + 1, i + 1);
      const double mid = 0.5 * (a + d);
      const std::complex<double> disc = std::sqrt(std::complex<double>(0.25 * (a - d) * (a - d) + bb * c));
      ev.push_back(mid + disc);
      ev.push_back(mid - disc);
    }
  }
  return ev;
}

// vec-form of the block equation: continuous T_ii Z + Z T_jjᵀ, discrete T_ii Z T_jjᵀ − Z.
SmallMatrix kroneckerBlock(Kind kind, const MatrixXd& T, Index i, Index p, Index j, Index q) {
  SmallMatrix K = SmallMatrix::Zero(p * q, p * q);
  const auto Tii = T.block(i, i, p, p);
  const auto Tjj = T.block(j, j, q, q);
  for (Index c = 0; c < q; ++c)
    for (Index d = 0; d < q; ++d)
      for (Index r = 0; r < p; ++r)
        for (Index s = 0; s < p; ++s) {
          double v;
          if (kind == Kind::kContinuous)
            v = (c == d ? Tii(r, s) : 0.0) + (r == s ? Tjj(c, d) : 0.0);  // I⊗T_ii + T_jj⊗I
          else
            v = Tjj(c, d) * Tii(r, s) - ((c == d && r == s) ? 1.0 : 0.0);  // T_jj⊗T_ii − I
          K(c * p + r, d * p + s) = v;
        }
  return K;
}

// Solves the transformed equation for Y (T quasi-upper-triangular, C = Uᵀ Q U):
//   continuous  T Y + Y Tᵀ = −C,   discrete  T Y Tᵀ − Y = −C,
// one block column j at a time from the last (Bartels–Stewart). For column j the equation reads
//   continuous  T Y_j + Y_j T_jjᵀ = −C_j − Σ_{l>j} Y_l T_jlᵀ
//   discrete    T Y_j T_jjᵀ − Y_j = −C_j − T Σ_{l>j} Y_l T_jlᵀ
// which is solved by block back-substitution over the rows, with axpy-style column updates.
MatrixXd solveQuasiTriangular(Kind kind, const MatrixXd& T, const MatrixXd& C, const Blocks& blk) {
  const Index n = T.rows();
  const Index nb = static_cast<Index>(blk.start.size());
  MatrixXd Y = MatrixXd::Zero(n, n);
  // Discrete: Z = T Y, block column by block column. T Σ_{l>j} Y_l T_jlᵀ = Σ_{l>j} Z_l T_jlᵀ, and Z_j
  // comes out of the row sweep of column j (V_j holds the strictly block-upper part of T Y_j), so no
  // n × n × q product with T is needed per block column.
  MatrixXd Z;
  if (kind == Kind::kDiscrete) Z = MatrixXd::Zero(n, n);
  MatrixXd R(n, 2), V(n, 2);
  for (Index jb = nb - 1; jb >= 0; --jb) {
    const Index j = blk.start[jb], q = blk.size[jb];
    const Index tail = n - j - q;
    auto Rj = R.leftCols(q);
    Rj = -C.middleCols(j, q);
    if (tail > 0) {
      // One matrix-vector product per column (q ≤ 2): a matrix product would pack the n × tail block.
      const MatrixXd& S = kind == Kind::kContinuous ? Y : Z;
      for (Index c = 0; c < q; ++c)
        Rj.col(c).noalias() -= S.rightCols(tail) * T.block(j + c, j + q, 1, tail).transpose();
    }
    auto Vj = V.leftCols(q);  // discrete: accumulates Σ_{k>i} T_ik Y_kj
    Vj.setZero();
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2, 2> S = T.block(j, j, q, q).transpose();
    for (Index ib = nb - 1; ib >= 0; --ib) {
      const Index i = blk.start[ib], p = blk.size[ib];
      SmallMatrix rhs = Rj.middleRows(i, p);
      if (kind == Kind::kDiscrete) rhs -= Vj.middleRows(i, p) * S;
      SmallMatrix Zb(p, q);
      if (p == 1 && q == 1) {
        const double k = kind == Kind::kContinuous ? T(i, i) + T(j, j) : T(i, i) * T(j, j) - 1.0;
        Zb(0, 0) = rhs(0, 0) / k;
      } else {
        const SmallMatrix K = kroneckerBlock(kind, T, i, p, j, q);
        const SmallVector z = K.fullPivLu().solve(Eigen::Map<const SmallVector>(rhs.data(), p * q));
        Zb = Eigen::Map<const SmallMatrix>(z.data(), p, q);
      }
      Y.block(i, j, p, q) = Zb;
      // Column axpys instead of a (tall × p)·(p × q) product: a BLAS call per block would dominate.
      if (i > 0) {
        auto target = kind == Kind::kContinuous ? Rj.topRows(i) : Vj.topRows(i);
        const double sign = kind == Kind::kContinuous ? -1.0 : 1.0;
        for (Index c = 0; c < q; ++c)
          for (Index s = 0; s < p; ++s) target.col(c) += (sign * Zb(s, c)) * T.col(i + s).head(i);
      }
    }
    if (kind == Kind::kDiscrete)
      for (Index ib = 0; ib < nb; ++ib) {
        const Index i = blk.start[ib], p = blk.size[ib];
        Z.block(i, j, p, q) = Vj.middleRows(i, p) + T.block(i, i, p, p) * Y.block(i, j, p, q);
      }
  }
  return Y;
}

// Bartels–Stewart on a given real Schur form A = U T Uᵀ (the residual is checked against A itself).
LyapunovResult solveOnSchur(Kind kind, const Eigen::Ref<const MatrixXd>& A, const MatrixXd& T,
                            const MatrixXd& U, const Eigen::Ref<const MatrixXd>& Q,
                            const LyapunovOptions& options, LyapunovResult res,
                            const MatrixXd* factor = nullptr);

LyapunovResult solve(Kind kind, const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& Q,
                     const LyapunovOptions& options) {
  options.validate();
  checkInputs(kind, A, Q);
  LyapunovResult res;
  const Index n = A.rows();
  if (n == 0) {
    res.X.resize(0, 0);
    return res;
  }
  const std::string who = name(kind);

  MatrixXd T, U;
  {
    ScopedTimer t(res.timings, "schur");
    Eigen::RealSchur<MatrixXd> schur(A, true);
    if (schur.info() != Eigen::Success)
      throw NumericalError(who + ": the real Schur decomposition of A (n = " + std::to_string(n) +
                           ") did not converge");
    T = schur.matrixT();
    U = schur.matrixU();
  }
  return solveOnSchur(kind, A, T, U, Q, options, std::move(res));
}

LyapunovResult solveGivenSchur(Kind kind, const RealSchurForm& schur, const Eigen::Ref<const MatrixXd>& A,
                               const Eigen::Ref<const MatrixXd>& Q, bool transposed,
                               const LyapunovOptions& options, const MatrixXd* factor = nullptr) {
  options.validate();
  checkInputs(kind, A, Q);
  const Index n = A.rows();
  if (schur.T.rows() != n || schur.T.cols() != n || schur.U.rows() != n || schur.U.cols() != n)
    throw InputError(std::string(name(kind)) + ": the Schur form is " + std::to_string(schur.T.rows()) +
                     " x " + std::to_string(schur.T.cols()) + " for A of size " + std::to_string(n));
  LyapunovResult res;
  if (n == 0) {
    res.X.resize(0, 0);
    return res;
  }
  if (!transposed) return solveOnSchur(kind, A, schur.T, schur.U, Q, options, std::move(res), factor);
  // Aᵀ = U Tᵀ Uᵀ = (U J)(J Tᵀ J)(U J)ᵀ with J the flip: J Tᵀ J is quasi-upper-triangular again.
  const MatrixXd Tf = schur.T.transpose().reverse();
  const MatrixXd Uf = schur.U.rowwise().reverse();
  const MatrixXd At = A.transpose();
  return solveOnSchur(kind, At, Tf, Uf, Q, options, std::move(res), factor);
}

LyapunovResult solveOnSchur(Kind kind, const Eigen::Ref<const MatrixXd>& A, const MatrixXd& T,
                            const MatrixXd& U, const Eigen::Ref<const MatrixXd>& Q,
                            const LyapunovOptions& options, LyapunovResult res, const MatrixXd* factor) {
  const Index n = A.rows();
  const std::string who = name(kind);
  const Blocks blk = schurBlocks(T);
  const std::vector<std::complex<double>> ev = blockEigenvalues(T, blk);

  // Stability: continuous max Re λ < 0, discrete max |λ| < 1.
  double margin = -std::numeric_limits<double>::infinity();
  std::complex<double> worst;
  for (const auto& l : ev) {
    const double m = kind == Kind::kContinuous ? l.real() : std::abs(l);
    if (m > margin) {
      margin = m;
      worst = l;
    }
  }
  res.spectral_abscissa_or_radius = margin;
  if (options.require_stable) {
    if (kind == Kind::kContinuous && margin >= 0.0)
      throw NumericalError(who + ": A (n = " + std::to_string(n) + ") is not stable: eigenvalue " +
                           formatComplex(worst) + " has Re >= 0");
    if (kind == Kind::kDiscrete && margin >= 1.0)
      throw NumericalError(who + ": A (n = " + std::to_string(n) + ") is not Schur stable: eigenvalue " +
                           formatComplex(worst) + " has |lambda| = " + num(margin) + " >= 1");
  }

  // Unique solvability: λ_i + λ_j ≠ 0 (continuous), λ_i λ_j ≠ 1 (discrete), relative to ‖A‖.
  const double normA = A.norm();
  double sep = std::numeric_limits<double>::infinity();
  std::complex<double> li, lj;
  for (std::size_t a = 0; a < ev.size(); ++a)
    for (std::size_t b = a; b < ev.size(); ++b) {
      const double s = kind == Kind::kContinuous ? std::abs(ev[a] + ev[b]) : std::abs(1.0 - ev[a] * ev[b]);
      if (s < sep) {
        sep = s;
        li = ev[a];
        lj = ev[b];
      }
    }
  res.min_block_separation = sep;
  const double eps = std::numeric_limits<double>::epsilon();
  const double scale = kind == Kind::kContinuous ? std::max(normA, 1e-300) : std::max(1.0, normA * normA);
  if (sep <= 10.0 * n * eps * scale)
    throw NumericalError(
        who + ": singular Schur solve (n = " + std::to_string(n) + "): eigenvalues " + formatComplex(li) +
        " and " + formatComplex(lj) +
        (kind == Kind::kContinuous ? " give lambda_i + lambda_j = " : " give 1 - lambda_i lambda_j = ") +
        num(sep));
  // "Nearly singular" is judged against the eigenvalues' own size (invariant under a change of state
  // coordinates), not ‖A‖_F: a badly scaled state (accelerations next to displacements) makes ‖A‖_F
  // large without bringing λ_i + λ_j or 1 − λ_i λ_j near 0; accuracy is checked by the residual.
  double radius = 0.0;
  for (const auto& l : ev) radius = std::max(radius, std::abs(l));
  const double near_scale =
      kind == Kind::kContinuous ? std::max(radius, 1e-300) : std::max(1.0, radius * radius);
  if (sep <= 1e-8 * near_scale)
    res.warnings.push_back(
        {"ill_conditioned",
         std::string(equationName(kind)) + ": eigenvalues " + formatComplex(li) + " and " +
             formatComplex(lj) + " nearly violate unique solvability (" +
             (kind == Kind::kContinuous ? "|lambda_i + lambda_j| = " : "|1 - lambda_i lambda_j| = ") +
             num(sep) + "): the Gramian is nearly unbounded"});

  const bool q_symmetric = (Q - Q.transpose()).norm() <= 1e-12 * Q.norm();
  if (!q_symmetric && options.symmetrize)
    res.warnings.push_back(
        {"nonsymmetric_q",
         std::string(equationName(kind)) + ": the right-hand side Q is not symmetric (‖Q − Qᵀ‖/‖Q‖ = " +
             num((Q - Q.transpose()).norm() / Q.norm()) + "); the solution is symmetrized"});
  {
    ScopedTimer t(res.timings, "solve");
    // Q = F Fᵀ: Uᵀ Q U = (Uᵀ F)(Uᵀ F)ᵀ costs 2n²m + n²m instead of 4n³.
    MatrixXd C;
    if (factor) {
      const MatrixXd W = U.transpose() * *factor;
      C.noalias() = W * W.transpose();
    } else {
      C.noalias() = U.transpose() * Q * U;
    }
    const MatrixXd Y = solveQuasiTriangular(kind, T, C, blk);
    res.X.noalias() = U * Y * U.transpose();
    if (options.symmetrize) res.X = (0.5 * (res.X + res.X.transpose())).eval();
  }
  {
    ScopedTimer t(res.timings, "residual");
    MatrixXd R(n, n);
    const double nX = res.X.norm(), nQ = Q.norm();
    double denom;
    if (kind == Kind::kContinuous) {
      R.noalias() = A * res.X;
      R.noalias() += res.X * A.transpose();
      R += Q;
      denom = 2.0 * normA * nX + nQ;
    } else {
      const MatrixXd AX = A * res.X;
      R.noalias() = AX * A.transpose();
      R -= res.X;
      R += Q;
      denom = normA * normA * nX + nX + nQ;
    }
    const double nR = R.norm();
    res.relative_residual = nQ > 0 ? nR / nQ : nR;
    res.normalized_residual = denom > 0 ? nR / denom : nR;
  }
  if (!res.X.allFinite()) throw NumericalError(who + ": the solution has NaN/Inf entries");
  if (res.relative_residual > options.residual_warning)
    res.warnings.push_back({"large_residual", std::string(equationName(kind)) + ": relative residual " +
                                                  num(res.relative_residual) + " exceeds " +
                                                  num(options.residual_warning)});
  return res;
}

}  // namespace
}  // namespace internal

void LyapunovOptions::validate() const {
  if (!(residual_warning > 0.0) || !std::isfinite(residual_warning))
    throw OptionError("residual_warning", internal::num(residual_warning), "must be finite and > 0");
}

std::string LyapunovResult::summary() const {
  std::ostringstream os;
  os << "Lyapunov/Stein solve: n = " << X.rows() << ", relative residual " << relative_residual
     << " (normalized " << normalized_residual << "), stability margin " << spectral_abscissa_or_radius
     << ", min separation " << min_block_separation;
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "]: " << w.message;
  return os.str();
}

Eigen::MatrixXd solveContinuousLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                        const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  return internal::solve(internal::Kind::kContinuous, A, Q, LyapunovOptions{}).X;
}
LyapunovResult solveContinuousLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                       const LyapunovOptions& options) {
  return internal::solve(internal::Kind::kContinuous, A, Q, options);
}
Eigen::MatrixXd solveDiscreteLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  return internal::solve(internal::Kind::kDiscrete, A, Q, LyapunovOptions{}).X;
}
LyapunovResult solveDiscreteLyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                     const LyapunovOptions& options) {
  return internal::solve(internal::Kind::kDiscrete, A, Q, options);
}

RealSchurForm realSchurForm(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.rows() != A.cols())
    throw InputError("realSchurForm: A must be square, got " + std::to_string(A.rows()) + " x " +
                     std::to_string(A.cols()));
  if (!A.allFinite()) throw InputError("realSchurForm: A has a NaN or Inf entry");
  RealSchurForm s;
  if (A.rows() == 0) {
    s.T.resize(0, 0);
    s.U.resize(0, 0);
    return s;
  }
  Eigen::RealSchur<Eigen::MatrixXd> schur(A, true);
  if (schur.info() != Eigen::Success)
    throw NumericalError("realSchurForm: the real Schur decomposition of A (n = " + std::to_string(A.rows()) +
                         ") did not converge");
  s.T = schur.matrixT();
  s.U = schur.matrixU();
  return s;
}

Eigen::VectorXcd RealSchurForm::eigenvalues() const {
  const auto ev = internal::blockEigenvalues(T, internal::schurBlocks(T));
  Eigen::VectorXcd v(static_cast<Eigen::Index>(ev.size()));
  for (std::size_t i = 0; i < ev.size(); ++i) v(static_cast<Eigen::Index>(i)) = ev[i];
  return v;
}

LyapunovResult solveContinuousLyapunov(const RealSchurForm& schur, const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& Q, bool transposed,
                                       const LyapunovOptions& options) {
  return internal::solveGivenSchur(internal::Kind::kContinuous, schur, A, Q, transposed, options);
}
LyapunovResult solveDiscreteLyapunov(const RealSchurForm& schur, const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::MatrixXd>& Q, bool transposed,
                                     const LyapunovOptions& options) {
  return internal::solveGivenSchur(internal::Kind::kDiscrete, schur, A, Q, transposed, options);
}

namespace {
LyapunovResult solveFactored(internal::Kind kind, const RealSchurForm& schur,
                             const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::MatrixXd>& F, bool transposed,
                             const LyapunovOptions& options) {
  if (F.rows() != A.rows())
    throw InputError(std::string(internal::name(kind)) + ": the factor F has " + std::to_string(F.rows()) +
                     " rows for A of size " + std::to_string(A.rows()));
  if (!F.allFinite()) throw InputError(std::string(internal::name(kind)) + ": F has a NaN or Inf entry");
  const Eigen::MatrixXd f = F;
  const Eigen::MatrixXd Q = f * f.transpose();
  return internal::solveGivenSchur(kind, schur, A, Q, transposed, options, &f);
}
}  // namespace

LyapunovResult solveContinuousLyapunovFactored(const RealSchurForm& schur,
                                               const Eigen::Ref<const Eigen::MatrixXd>& A,
                                               const Eigen::Ref<const Eigen::MatrixXd>& F, bool transposed,
                                               const LyapunovOptions& options) {
  return solveFactored(internal::Kind::kContinuous, schur, A, F, transposed, options);
}
LyapunovResult solveDiscreteLyapunovFactored(const RealSchurForm& schur,
                                             const Eigen::Ref<const Eigen::MatrixXd>& A,
                                             const Eigen::Ref<const Eigen::MatrixXd>& F, bool transposed,
                                             const LyapunovOptions& options) {
  return solveFactored(internal::Kind::kDiscrete, schur, A, F, transposed, options);
}

PsdFactorResult psdFactorDetailed(const Eigen::Ref<const Eigen::MatrixXd>& X, double rel_tol) {
  if (X.rows() != X.cols())
    throw InputError("psdFactor: X must be square, got " + std::to_string(X.rows()) + " x " +
                     std::to_string(X.cols()));
  if (!(rel_tol >= 0.0 && rel_tol < 1.0))
    throw OptionError("rel_tol", internal::num(rel_tol), "must be in [0, 1)");
  if (!X.allFinite()) throw InputError("psdFactor: X has a NaN or Inf entry");
  PsdFactorResult res;
  const Eigen::Index n = X.rows();
  if (n == 0) {
    res.L.resize(0, 0);
    return res;
  }
  const Eigen::MatrixXd S = 0.5 * (X + X.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  if (es.info() != Eigen::Success) throw NumericalError("psdFactor: eigen-decomposition did not converge");
  // Eigen orders ascending; reverse to decreasing.
  res.eigenvalues = es.eigenvalues().reverse();
  const Eigen::MatrixXd V = es.eigenvectors().rowwise().reverse();
  const double lmax = res.eigenvalues(0);
  res.most_negative = std::min(0.0, res.eigenvalues(n - 1));
  Eigen::Index r = 0;
  if (lmax > 0)
    while (r < n && res.eigenvalues(r) > rel_tol * lmax) ++r;
  res.dropped = n - r;
  res.L = V.leftCols(r) * res.eigenvalues.head(r).cwiseSqrt().asDiagonal();
  if (lmax <= 0 && res.eigenvalues.cwiseAbs().maxCoeff() > 0)
    res.warnings.push_back({"not_psd", "Gramian factor: the Gramian has no positive eigenvalue (largest " +
                                           internal::num(lmax) + "); the factor is empty"});
  else if (lmax > 0 && -res.most_negative > 1e-8 * lmax)
    res.warnings.push_back(
        {"indefinite", "Gramian factor: the Gramian is indefinite beyond round-off (eigenvalue " +
                           internal::num(res.most_negative) + " against the largest " + internal::num(lmax) +
                           "); the negative part is dropped"});
  return res;
}

Eigen::MatrixXd psdFactor(const Eigen::Ref<const Eigen::MatrixXd>& X, double rel_tol) {
  return psdFactorDetailed(X, rel_tol).L;
}

}  // namespace snaprom
