#include "linalg/exact_svd.h"

#include <Eigen/SVD>
#include <limits>
#include <sstream>
#include <string>

#include "core/error.h"

#ifdef EIGEN_USE_LAPACKE
// Eigen bundles the LAPACKE declarations (Eigen/src/misc/lapacke.h) when EIGEN_USE_LAPACKE is set.
#define SNAPROM_HAVE_LAPACKE 1
// dbdsvdx (LAPACK >= 3.6) is newer than Eigen's bundled LAPACKE header: the Fortran routine
// directly (gfortran ABI: trailing lengths of the character arguments).
extern "C" void dbdsvdx_(const char* uplo, const char* jobz, const char* range, const int* n, const double* d,
                         const double* e, const double* vl, const double* vu, const int* il, const int* iu,
                         int* ns, double* s, double* z, const int* ldz, double* work, int* iwork, int* info,
                         std::size_t, std::size_t, std::size_t);
#endif

namespace snaprom {

void ExactSvdOptions::validate() const {
  if (rank < 0) throw OptionError("rank", std::to_string(rank), "must be >= 0 (0 = all)");
  if (vectors < -1)
    throw OptionError("vectors", std::to_string(vectors), "must be >= 0, or -1 (as many as singular values)");
#ifndef SNAPROM_HAVE_LAPACKE
  if (method == Method::kGesdd) throw OptionError("method", "gesdd", "this build has no LAPACKE; use bdcsvd");
#endif
}

bool lapackAvailable() {
#ifdef SNAPROM_HAVE_LAPACKE
  return true;
#else
  return false;
#endif
}

std::string SvdResult::summary() const {
  std::ostringstream os;
  os.precision(4);
  os << "SVD (" << method << "): " << U.rows() << " x " << V.rows() << ", rank " << S.size();
  if (S.size() > 0) os << ", sigma_1 = " << S(0) << ", sigma_k = " << S(S.size() - 1);
  if (sketch_size > 0) os << ", sketch " << sketch_size << ", " << passes << " passes";
  if (residual_norm_estimate >= 0) os << ", ||A - U S V^T||_2 ~ " << residual_norm_estimate;
  for (const auto& [name, t] : timings) os << ", " << name << " " << t << " s";
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "]: " << w.message;
  return os.str();
}

namespace {

#ifdef SNAPROM_HAVE_LAPACKE
// dgesdd with JOBZ = 'S' (thin U, Vᵀ) or 'N' (values only). Returns LAPACK's info.
int gesdd(const Eigen::Ref<const Eigen::MatrixXd>& A, bool vectors, Eigen::MatrixXd& U, Eigen::VectorXd& S,
          Eigen::MatrixXd& V) {
  const lapack_int m = static_cast<lapack_int>(A.rows()), n = static_cast<lapack_int>(A.cols());
  const lapack_int k = std::min(m, n);
  Eigen::MatrixXd a = A;  // overwritten
  S.resize(k);
  Eigen::MatrixXd vt;
  if (vectors) {
    U.resize(m, k);
    vt.resize(k, n);
  }
  const lapack_int info =
      LAPACKE_dgesdd(LAPACK_COL_MAJOR, vectors ? 'S' : 'N', m, n, a.data(), std::max<lapack_int>(1, m),
                     S.data(), vectors ? U.data() : nullptr, std::max<lapack_int>(1, m),
                     vectors ? vt.data() : nullptr, std::max<lapack_int>(1, k));
  if (vectors && info == 0) V = vt.transpose();
  return static_cast<int>(info);
}

// Singular values of an upper bidiagonal matrix (diagonal d, superdiagonal e; both overwritten) by
// dbdsqr without vectors (dqds). Returns LAPACK's info.
int bidiagonalValues(Eigen::VectorXd& d, Eigen::VectorXd& e) {
  const lapack_int n = static_cast<lapack_int>(d.size());
  double dummy = 0;
  return static_cast<int>(
      LAPACKE_dbdsqr(LAPACK_COL_MAJOR, 'U', n, 0, 0, 0, d.data(), e.data(), &dummy, 1, &dummy, 1, &dummy, 1));
}

// Leading k singular vectors (u: n × k, v: n × k) of the upper bidiagonal (d, e) with singular
// values s (decreasing, from bidiagonalValues). dbdsvdx (bisection and inverse iteration on the
// Golub–Kahan tridiagonal) for the k largest: it turns the index range into a value interval widened
// by O(n ε σ₁) and may write a vector for every σ in it, so it is used only when σ_k stands clear of
// zero and at most a few values crowd it; otherwise, or when it fails, dbdsdc (all vectors).
void bidiagonalVectors(const Eigen::VectorXd& d, const Eigen::VectorXd& e, const Eigen::VectorXd& s, int k,
                       Eigen::MatrixXd& u, Eigen::MatrixXd& v, Warnings& warnings) {
  const int n = static_cast<int>(d.size());
  const double crowd = 1e3 * n * std::numeric_limits<double>::epsilon() * s(0);
  int near = 0;  // values the widened interval [σ_k − crowd, ∞) may catch
  while (near < n && s(near) >= s(k - 1) - crowd) ++near;
  if (s(k - 1) - crowd > 0 && near <= k + 8) {
    const int cols = std::min(n, near + 8) + 1;  // dbdsvdx: "at least NS + 1 columns"
    Eigen::MatrixXd z(2 * n, cols);
    Eigen::VectorXd sx(n), work(14 * n);
    Eigen::VectorXi iwork(12 * n);
    Eigen::VectorXd ee = Eigen::VectorXd::Zero(n);  // dbdsvdx reads n − 1 entries
    ee.head(e.size()) = e;
    const double vl = 0, vu = 0;
    const int il = 1, ldz = 2 * n;
    int ns = 0, info = 0;
    dbdsvdx_("U", "V", "I", &n, d.data(), ee.data(), &vl, &vu, &il, &k, &ns, sx.data(), z.data(), &ldz,
             work.data(), iwork.data(), &info, 1, 1, 1);
    if (info == 0 && ns == k && z.leftCols(k).allFinite()) {
      u = z.topLeftCorner(n, k);
      v = z.bottomLeftCorner(n, k);
      return;
    }
    warnings.push_back(
        {"bdsvdx_failed", "SVD: LAPACK's selected-vector routine (dbdsvdx, info = " + std::to_string(info) +
                              ") gave " + std::to_string(ns) + " of " + std::to_string(k) +
                              " vectors; all vectors were computed instead (slower, same result)"});
  }
  Eigen::VectorXd dd = d;
  Eigen::VectorXd e2 = Eigen::VectorXd::Zero(n);
  e2.head(e.size()) = e;
  Eigen::MatrixXd U(n, n), VT(n, n);
  double q = 0;
  lapack_int iq = 0;
  const lapack_int i2 =
      LAPACKE_dbdsdc(LAPACK_COL_MAJOR, 'U', 'I', n, dd.data(), e2.data(), U.data(), n, VT.data(), n, &q, &iq);
  if (i2 != 0) throw NumericalError("exactSvd: dbdsdc did not converge (info = " + std::to_string(i2) + ")");
  u = U.leftCols(k);
  v = VT.topRows(k).transpose();
}

#endif

template <class Solver>
void eigenSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, bool vectors, Eigen::MatrixXd& U,
              Eigen::VectorXd& S, Eigen::MatrixXd& V) {
  const Solver svd(A, vectors ? (Eigen::ComputeThinU | Eigen::ComputeThinV) : 0);
  if (svd.info() != Eigen::Success) throw NumericalError("exactSvd: Eigen SVD did not converge");
  S = svd.singularValues();
  if (vectors) {
    U = svd.matrixU();
    V = svd.matrixV();
  }
}

}  // namespace

LeadingSvd::LeadingSvd(const Eigen::Ref<const Eigen::MatrixXd>& A) : rows_(A.rows()), cols_(A.cols()) {
  if (!A.allFinite())
    throw InputError("LeadingSvd: the " + std::to_string(rows_) + " x " + std::to_string(cols_) +
                     " matrix has NaN or Inf entries");
  if (A.size() == 0) return;
#ifdef SNAPROM_HAVE_LAPACKE
  // B = A (m >= n) or Aᵀ: always tall, reduced to an upper bidiagonal.
  flip_ = A.rows() < A.cols();
  if (flip_)
    B_ = A.transpose();
  else
    B_ = A;
  const lapack_int m = static_cast<lapack_int>(B_.rows()), n = static_cast<lapack_int>(B_.cols());
  // LAPACK's dgesvd crossover (ilaenv ispec 6: 1.6 n): QR first for a long B.
  qr_ = 10 * static_cast<long>(m) >= 16 * static_cast<long>(n);
  if (qr_) {
    tau_.resize(n);
    const lapack_int info = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, m, n, B_.data(), m, tau_.data());
    if (info != 0) throw NumericalError("exactSvd: dgeqrf returned info = " + std::to_string(info));
    C_ = B_.topRows(n).triangularView<Eigen::Upper>();
  } else {
    C_ = std::move(B_);
    B_.resize(0, 0);
  }
  const lapack_int mc = static_cast<lapack_int>(C_.rows());
  d_.resize(n);
  e_.resize(std::max<lapack_int>(n - 1, 1));
  tauq_.resize(n);
  taup_.resize(n);
  const lapack_int info = LAPACKE_dgebrd(LAPACK_COL_MAJOR, mc, n, C_.data(), mc, d_.data(), e_.data(),
                                         tauq_.data(), taup_.data());
  if (info != 0) throw NumericalError("exactSvd: dgebrd returned info = " + std::to_string(info));
  e_.conservativeResize(n - 1);
  s_ = d_;
  Eigen::VectorXd ework = Eigen::VectorXd::Zero(std::max<lapack_int>(n, 1));
  ework.head(n - 1) = e_;
  if (bidiagonalValues(s_, ework) != 0) throw NumericalError("exactSvd: dbdsqr did not converge");
#else
  Eigen::BDCSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  if (svd.info() != Eigen::Success) throw NumericalError("exactSvd: Eigen SVD did not converge");
  s_ = svd.singularValues();
  B_ = svd.matrixU();
  C_ = svd.matrixV();
#endif
}

void LeadingSvd::vectors(Eigen::Index k, Eigen::MatrixXd* U, Eigen::MatrixXd* V, Warnings* warnings) const {
  if (k < 0 || k > s_.size())
    throw InputError("LeadingSvd: " + std::to_string(k) + " vectors requested of " +
                     std::to_string(s_.size()) + " singular triplets");
  if (U) U->resize(rows_, k);
  if (V) V->resize(cols_, k);
  if (k == 0 || !(U || V)) return;
#ifdef SNAPROM_HAVE_LAPACKE
  Warnings local;
  Eigen::MatrixXd ub, vb;
  bidiagonalVectors(d_, e_, s_, static_cast<int>(k), ub, vb, warnings ? *warnings : local);
  const lapack_int kk = static_cast<lapack_int>(k), n = static_cast<lapack_int>(C_.cols());
  const lapack_int mc = static_cast<lapack_int>(C_.rows());
  Eigen::MatrixXd* left = flip_ ? V : U;  // left vectors of B
  Eigen::MatrixXd* right = flip_ ? U : V;
  if (left) {
    const lapack_int m = qr_ ? static_cast<lapack_int>(B_.rows()) : mc;
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(m, k);
    L.topRows(n) = ub;
    lapack_int info =
        LAPACKE_dormbr(LAPACK_COL_MAJOR, 'Q', 'L', 'N', mc, kk, n, C_.data(), mc, tauq_.data(), L.data(), m);
    if (info == 0 && qr_)
      info = LAPACKE_dormqr(LAPACK_COL_MAJOR, 'L', 'N', m, kk, n, B_.data(), m, tau_.data(), L.data(), m);
    if (info != 0) throw NumericalError("exactSvd: dormbr/dormqr returned info = " + std::to_string(info));
    *left = std::move(L);
  }
  if (right) {
    const lapack_int info =
        LAPACKE_dormbr(LAPACK_COL_MAJOR, 'P', 'L', 'N', n, kk, mc, C_.data(), mc, taup_.data(), vb.data(), n);
    if (info != 0) throw NumericalError("exactSvd: dormbr returned info = " + std::to_string(info));
    *right = std::move(vb);
  }
#else
  (void)warnings;
  if (U) *U = B_.leftCols(k);
  if (V) *V = C_.leftCols(k);
#endif
}

SvdResult exactSvd(const Eigen::Ref<const Eigen::MatrixXd>& A, const ExactSvdOptions& options) {
  options.validate();
  const Eigen::Index m = A.rows(), n = A.cols(), kmax = std::min(m, n);
  if (options.rank > kmax)
    throw InputError("exactSvd: rank " + std::to_string(options.rank) +
                     " exceeds min(m, n) = " + std::to_string(kmax) + " of the " + std::to_string(m) + " x " +
                     std::to_string(n) + " matrix");
  if (!A.allFinite())
    throw InputError("exactSvd: the " + std::to_string(m) + " x " + std::to_string(n) +
                     " matrix has NaN or Inf entries");
  SvdResult res;
  res.passes = 1;
  const Eigen::Index k = options.rank > 0 ? options.rank : kmax;
  if (options.vectors > k)
    throw InputError("exactSvd: vectors = " + std::to_string(options.vectors) + " exceeds the " +
                     std::to_string(k) + " singular values requested of the " + std::to_string(m) + " x " +
                     std::to_string(n) + " matrix");
  const Eigen::Index kvec = options.vectors >= 0 ? options.vectors : k;
  const bool vectors = (options.compute_u || options.compute_v) && kvec > 0;
  using M = ExactSvdOptions::Method;
  M method = options.method;
  if (method == M::kAuto) method = lapackAvailable() ? M::kGesdd : M::kBdcSvd;
  {
    ScopedTimer t(res.timings, "svd");
    if (kmax == 0) {
      res.U.resize(m, 0);
      res.V.resize(n, 0);
      res.S.resize(0);
      res.method = "empty";
    } else if (method == M::kGesdd) {
#ifdef SNAPROM_HAVE_LAPACKE
      res.method = "gesdd";
      const int info = gesdd(A, vectors, res.U, res.S, res.V);
      if (info != 0) {
        res.warnings.push_back(
            {"gesdd_failed", "SVD: LAPACK's dgesdd failed (info = " + std::to_string(info) +
                                 "); computed by Eigen's BDCSVD instead (same result)"});
        eigenSvd<Eigen::BDCSVD<Eigen::MatrixXd>>(A, vectors, res.U, res.S, res.V);
        res.method = "bdcsvd";
      }
#endif
    } else if (method == M::kLeading && lapackAvailable()) {
      res.method = "leading";
      const LeadingSvd f(A);
      res.S = f.singularValues();
      f.vectors(vectors ? kvec : 0, options.compute_u ? &res.U : nullptr,
                options.compute_v ? &res.V : nullptr, &res.warnings);
    } else if (method == M::kBdcSvd || method == M::kLeading) {
      res.method = "bdcsvd";
      eigenSvd<Eigen::BDCSVD<Eigen::MatrixXd>>(A, vectors, res.U, res.S, res.V);
    } else {
      res.method = "jacobi";
      eigenSvd<Eigen::JacobiSVD<Eigen::MatrixXd>>(A, vectors, res.U, res.S, res.V);
    }
  }
  if (res.S.size() > k) res.S.conservativeResize(k);
  if (!options.compute_u)
    res.U.resize(0, 0);
  else if (!vectors)
    res.U.resize(m, 0);
  else if (res.U.cols() > kvec)
    res.U.conservativeResize(Eigen::NoChange, kvec);
  if (!options.compute_v)
    res.V.resize(0, 0);
  else if (!vectors)
    res.V.resize(n, 0);
  else if (res.V.cols() > kvec)
    res.V.conservativeResize(Eigen::NoChange, kvec);
  return res;
}

}  // namespace snaprom
