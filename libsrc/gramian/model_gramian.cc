#include "gramian/model_gramian.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

void ModelGramianOptions::validate() const {
  if (!(factor_rtol >= 0 && factor_rtol < 1))
    throw OptionError("factor_rtol", std::to_string(factor_rtol), "must be in [0, 1)");
  if (!(negative_tolerance >= 0))
    throw OptionError("negative_tolerance", std::to_string(negative_tolerance), "must be >= 0");
  check.validate();
}

void IdentifiedGramianOptions::validate() const {
  if (order < 0)
    throw OptionError("gramian_order", std::to_string(order), "must be >= 0 (0: max(n_z + 10, 40))");
  if (order == 0 && nz_hint <= 0)
    throw OptionError("gramian_order", "0", "automatic order needs nz_hint > 0");
  model.validate();
}

namespace {
GramianFactorPart factorOf(const Eigen::MatrixXd& X, const ModelGramianOptions& o, const char* which,
                           const std::string& what) {
  GramianFactorPart part;
  double min_ratio = 0;
  part.L = internal::psdFactor(X, o.factor_rtol, &min_ratio);
  if (min_ratio < -o.negative_tolerance) {
    std::ostringstream os;
    os << what << ": " << which << " Gramian is not positive semidefinite (λ_min/λ_max = " << min_ratio
       << "); negative part dropped from the factor";
    part.warnings.push_back({"not_psd", os.str()});
  }
  if (part.L.cols() == 0) throw NumericalError(what + ": " + which + " Gramian is zero or negative definite");
  return part;
}
}  // namespace

GramianFactors gramianFactorsFromModel(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                       const Eigen::Ref<const Eigen::MatrixXd>& C,
                                       const Eigen::Ref<const Eigen::MatrixXd>& R,
                                       const ModelGramianOptions& options, const std::string& what) {
  options.validate();
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || C.cols() != n)
    throw InputError(what + ": A " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) + ", B " +
                     std::to_string(B.rows()) + "x" + std::to_string(B.cols()) + ", C " +
                     std::to_string(C.rows()) + "x" + std::to_string(C.cols()) + " are inconsistent");
  if (R.size() && (R.rows() != n || R.cols() != B.cols()))
    throw InputError(what + ": R is " + std::to_string(R.rows()) + "x" + std::to_string(R.cols()) +
                     ", expected " + std::to_string(n) + "x" + std::to_string(B.cols()));
  if (!A.allFinite() || !B.allFinite() || !C.allFinite() || (R.size() && !R.allFinite()))
    throw InputError(what + ": model matrices contain NaN or Inf");
  Timings timings;
  Eigen::MatrixXd Wc, Wo;
  {
    ScopedTimer t(timings, "lyapunov");
    if (options.discrete) {
      const double rho = internal::spectralRadius(A);
      if (!(rho < 1.0))
        throw NumericalError(what + ": A is not Schur stable (spectral radius " + std::to_string(rho) +
                             " >= 1); the discrete Gramians do not exist");
      if (options.include_R && R.size()) {
        const Eigen::MatrixXd Bh = A * R + B;
        Wc = internal::solveStein(A, Bh * Bh.transpose()) + R * R.transpose();
      } else {
        Wc = internal::solveStein(A, B * B.transpose());
      }
      Wo = internal::solveStein(A.transpose(), C.transpose() * C);
    } else {
      Eigen::ComplexEigenSolver<Eigen::MatrixXd> es(A, false);
      const double re = es.eigenvalues().real().maxCoeff();
      if (!(re < 0))
        throw NumericalError(what + ": A is not Hurwitz (max real part of eigenvalues " + std::to_string(re) +
                             " >= 0); the continuous Gramians do not exist");
      Wc = internal::solveLyapunov(A, B * B.transpose());
      Wo = internal::solveLyapunov(A.transpose(), C.transpose() * C);
    }
  }
  GramianFactorPart c = factorOf(Wc, options, "controllability", what);
  GramianFactorPart o = factorOf(Wo, options, "observability", what);
  c.timings = timings;
  return makeGramianFactors(std::move(c), std::move(o), "model", options.check, what);
}

GramianFactors gramianFactorsFromIdentifiedModel(const SnapshotSet& s,
                                                 const IdentifiedGramianOptions& options,
                                                 const std::string& what) {
  options.validate();
  const int rg = options.order > 0 ? options.order : std::max(options.nz_hint + 10, 40);
  Timings timings;
  SvdResult pod;
  {
    ScopedTimer t(timings, "pod");
    // Every σ for the numerical rank, the leading r_g vectors for the basis.
    const Eigen::Index kmax = std::min(s.X0.rows(), s.X0.cols());
    pod = exactSvd(s.X0, internal::leadingSvdOptions(std::min<Eigen::Index>(rg, kmax)));
  }
  const Eigen::Index maxrank = pod.S.size();
  int numrank = 0;
  const double tol =
      static_cast<double>(std::max(s.X0.rows(), s.X0.cols())) * 2.2e-16 * (maxrank ? pod.S(0) : 0.0);
  while (numrank < maxrank && pod.S(numrank) > tol) ++numrank;
  if (rg > numrank)
    throw InputError(what + ": identified-model Gramian order r_g = " + std::to_string(rg) +
                     " exceeds the numerical rank " + std::to_string(numrank) + " of X0 (" +
                     std::to_string(s.X0.rows()) + " x " + std::to_string(s.X0.cols()) + ")");
  const Eigen::MatrixXd Q = pod.U.leftCols(rg);
  GramianFactors g =
      gramianFactorsFromProjectedData(Q.transpose() * s.X0, Q.transpose() * s.X1, s, options, what);
  g.Lc = Q * g.Lc;  // lift by the POD basis
  g.Lo = Q * g.Lo;
  g.timings.insert(g.timings.begin(), timings.begin(), timings.end());
  return g;
}

GramianFactors gramianFactorsFromProjectedData(const Eigen::Ref<const Eigen::MatrixXd>& Z0,
                                               const Eigen::Ref<const Eigen::MatrixXd>& Z1,
                                               const SnapshotSet& s, const IdentifiedGramianOptions& options,
                                               const std::string& what) {
  options.validate();
  const Eigen::Index rg = Z0.rows();
  if (Z1.rows() != rg || Z0.cols() != s.pairs() || Z1.cols() != s.pairs())
    throw InputError(what + ": projected snapshots are " + std::to_string(Z0.rows()) + "x" +
                     std::to_string(Z0.cols()) + " / " + std::to_string(Z1.rows()) + "x" +
                     std::to_string(Z1.cols()) + ", expected r_g x " + std::to_string(s.pairs()));
  Timings timings;
  const Eigen::Index nu = s.nu();
  Eigen::MatrixXd Phi(rg + nu * (options.algebraic ? 2 : 1), s.pairs());
  Phi.topRows(rg) = Z0;
  Phi.middleRows(rg, nu) = s.U0;
  if (options.algebraic) Phi.bottomRows(nu) = s.U1;
  Eigen::MatrixXd Tg(rg + s.ny(), s.pairs());
  Tg.topRows(rg) = Z1;
  Tg.bottomRows(s.ny()) = s.Y0;
  RegressionResult ls;
  {
    ScopedTimer t(timings, "regression");
    ls = leastSquares(Tg, Phi, internal::pinvOptions(options.regression_rtol));
  }
  const Eigen::MatrixXd F = ls.X.topLeftCorner(rg, rg);
  const Eigen::MatrixXd G = ls.X.block(0, rg, rg, nu);
  const Eigen::MatrixXd H = ls.X.bottomLeftCorner(s.ny(), rg);
  Eigen::MatrixXd Lterm;
  if (options.algebraic && options.include_L_in_gramian) Lterm = ls.X.block(0, rg + nu, rg, nu);
  GramianFactors g = gramianFactorsFromModel(F, G, H, Lterm, options.model,
                                             what + " (identified IOROM, r_g = " + std::to_string(rg) + ")");
  g.source = "identified_model";
  g.timings.insert(g.timings.begin(), timings.begin(), timings.end());
  if (ls.rank < Phi.rows()) {
    std::ostringstream os;
    os << what << ": identified-model regression is rank deficient (rank " << ls.rank << " of " << Phi.rows()
       << ")";
    g.warnings.push_back({"rank_deficient", os.str()});
  }
  return g;
}

}  // namespace snaprom
