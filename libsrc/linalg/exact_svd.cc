#include "linalg/exact_svd.h"

#include <Eigen/SVD>
#include <sstream>
#include <string>

#include "core/error.h"

#ifdef EIGEN_USE_LAPACKE
// Eigen bundles the LAPACKE declarations (Eigen/src/misc/lapacke.h) when EIGEN_USE_LAPACKE is set.
#define SNAPROM_HAVE_LAPACKE 1
#endif

namespace snaprom {

void ExactSvdOptions::validate() const {
  if (rank < 0) throw OptionError("rank", std::to_string(rank), "must be >= 0 (0 = all)");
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
  const bool vectors = options.compute_u || options.compute_v;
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
        res.warnings.push_back({"gesdd_failed", "exactSvd: dgesdd returned info = " + std::to_string(info) +
                                                    "; fell back to Eigen BDCSVD"});
        eigenSvd<Eigen::BDCSVD<Eigen::MatrixXd>>(A, vectors, res.U, res.S, res.V);
        res.method = "bdcsvd";
      }
#endif
    } else if (method == M::kBdcSvd) {
      res.method = "bdcsvd";
      eigenSvd<Eigen::BDCSVD<Eigen::MatrixXd>>(A, vectors, res.U, res.S, res.V);
    } else {
      res.method = "jacobi";
      eigenSvd<Eigen::JacobiSVD<Eigen::MatrixXd>>(A, vectors, res.U, res.S, res.V);
    }
  }
  const Eigen::Index k = options.rank > 0 ? options.rank : kmax;
  if (res.S.size() > k) res.S.conservativeResize(k);
  if (options.compute_u && vectors) {
    if (res.U.cols() > k) res.U.conservativeResize(Eigen::NoChange, k);
  } else {
    res.U.resize(0, 0);
  }
  if (options.compute_v && vectors) {
    if (res.V.cols() > k) res.V.conservativeResize(Eigen::NoChange, k);
  } else {
    res.V.resize(0, 0);
  }
  return res;
}

}  // namespace snaprom
