#include "rom/dmdc.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"
#include "linalg/rank_selection.h"

namespace snaprom {

const char* toString(DmdcTruncation t) {
  switch (t) {
    case DmdcTruncation::order_plus_offset:
      return "order_plus_offset";
    case DmdcTruncation::fixed:
      return "fixed";
    case DmdcTruncation::gavish_donoho:
      return "gavish_donoho";
    case DmdcTruncation::at_least_fixed:
      return "at_least_fixed";
  }
  return "order_plus_offset";
}

DmdcTruncation dmdcTruncationFromString(const std::string& s) {
  if (s == "order_plus_offset") return DmdcTruncation::order_plus_offset;
  if (s == "fixed") return DmdcTruncation::fixed;
  if (s == "gavish_donoho") return DmdcTruncation::gavish_donoho;
  if (s == "at_least_fixed") return DmdcTruncation::at_least_fixed;
  throw OptionError("truncation_rule", s,
                    "expected order_plus_offset, fixed, gavish_donoho or at_least_fixed");
}

const char* toString(DmdcOutput o) {
  switch (o) {
    case DmdcOutput::head:
      return "head";
    case DmdcOutput::known_map:
      return "known_map";
    case DmdcOutput::none:
      return "none";
  }
  return "head";
}

DmdcOutput dmdcOutputFromString(const std::string& s) {
  if (s == "head") return DmdcOutput::head;
  if (s == "known_map") return DmdcOutput::known_map;
  if (s == "none") return DmdcOutput::none;
  throw OptionError("output", s, "expected head, known_map or none");
}

void DmdcOptions::validate() const {
  if (order < 0) throw OptionError("order", std::to_string(order), "must be >= 0 (0: Gavish–Donoho on X1)");
  if ((truncation_rule == DmdcTruncation::fixed || truncation_rule == DmdcTruncation::at_least_fixed) &&
      truncation < 1)
    throw OptionError("truncation", std::to_string(truncation),
                      "must be >= 1 with truncation_rule = fixed or at_least_fixed");
  if (truncation_offset < 0)
    throw OptionError("truncation_offset", std::to_string(truncation_offset), "must be >= 0");
  if (!(gd_beta >= 0 && gd_beta <= 1))
    throw OptionError("gd_beta", std::to_string(gd_beta), "must be in [0, 1]");
  if (output == DmdcOutput::known_map && output_C.size() == 0)
    throw OptionError("output", "known_map", "needs output_C (n_y × n_x)");
}

namespace {
int numericalRank(const Eigen::VectorXd& s, Eigen::Index rows, Eigen::Index cols) {
  const double tol = static_cast<double>(std::max(rows, cols)) * std::numeric_limits<double>::epsilon() *
                     (s.size() ? s(0) : 0.0);
  int r = 0;
  while (r < s.size() && s(r) > tol) ++r;
  return r;
}
// Gavish–Donoho unknown-noise rank (linalg/rank_selection.h); gd_beta = 0: aspect ratio of the matrix.
int gavishDonohoRank(const Eigen::VectorXd& s, double gd_beta, Eigen::Index rows, Eigen::Index cols) {
  if (s.size() == 0) return 0;
  RankSelectionOptions o;
  o.rule = RankSelectionOptions::Rule::kGavishDonohoUnknownNoise;
  o.beta_value = gd_beta;
  o.min_rank = 0;
  return static_cast<int>(selectRank(s, rows, cols, o).rank);
}
}  // namespace

DmdcPoint::DmdcPoint(const SnapshotSet& s, const DmdcOptions& options, std::string what, int max_order)
    : s_(s), o_(options), what_(std::move(what)) {
  o_.validate();
  const Eigen::Index nx = s.nx(), nu = s.nu(), np = s.pairs();
  if (np < 1) throw InputError(what_ + ": no snapshot pairs");
  if (!s.X0.allFinite() || !s.X1.allFinite() || !s.U0.allFinite() || !s.U1.allFinite())
    throw InputError(what_ + ": snapshot matrices contain NaN or Inf");
  if (o_.output == DmdcOutput::known_map && (o_.output_C.cols() != nx))
    throw InputError(what_ + ": output_C has " + std::to_string(o_.output_C.cols()) +
                     " columns, expected n_x = " + std::to_string(nx));
  Eigen::MatrixXd Omega(nx + nu * (o_.algebraic ? 2 : 1), np);
  Omega.topRows(nx) = s.X0;
  Omega.middleRows(nx, nu) = s.U0;
  if (o_.algebraic) Omega.bottomRows(nu) = s.U1;
  input_row_norm2_ = Omega.bottomRows(Omega.rows() - nx).rowwise().squaredNorm();
  omega_rows_ = Omega.rows();
  // Every singular value (ranks, Gavish–Donoho, diagnostics); vectors only up to the largest n_z and
  // r̃ a fit can ask for (all of them without a bound or with the Gavish–Donoho rule on Ω).
  const Eigen::Index kO = std::min(Omega.rows(), Omega.cols()), kX = std::min(nx, np);
  Eigen::Index vecO = kO, vecX = kX;
  if (max_order > 0) {
    vecX = std::min<Eigen::Index>(kX, max_order);
    if (o_.truncation_rule != DmdcTruncation::gavish_donoho)
      vecO = std::min<Eigen::Index>(kO, std::max(1, ruleTruncation(max_order)));
  }
  auto svdO = exactSvd(Omega, internal::leadingSvdOptions(vecO, true, true));  // eq. (4)
  omega_.U = std::move(svdO.U);
  omega_.V = std::move(svdO.V);
  omega_.s = std::move(svdO.S);
  omega_.rank = numericalRank(omega_.s, Omega.rows(), Omega.cols());
  auto svdX = exactSvd(s.X1, internal::leadingSvdOptions(vecX, true, false));  // eq. (5)
  x1_.U = std::move(svdX.U);
  x1_.s = std::move(svdX.S);
  x1_.rank = numericalRank(x1_.s, s.X1.rows(), s.X1.cols());
}

int DmdcPoint::ruleTruncation(int nz) const {
  switch (o_.truncation_rule) {
    case DmdcTruncation::order_plus_offset:
      return nz + o_.truncation_offset;
    case DmdcTruncation::fixed:
      return o_.truncation;
    case DmdcTruncation::gavish_donoho:
      return gavishDonohoOmegaRank();
    case DmdcTruncation::at_least_fixed:
      return std::max(nz, o_.truncation);
  }
  return nz + o_.truncation_offset;
}

int DmdcPoint::gavishDonohoOmegaRank() const {
  return gavishDonohoRank(omega_.s, o_.gd_beta, omega_rows_, s_.pairs());
}

int DmdcPoint::gavishDonohoX1Rank() const {
  return gavishDonohoRank(x1_.s, o_.gd_beta, s_.X1.rows(), s_.X1.cols());
}

DmdcLocal DmdcPoint::fit(int nz, RomResult& res) const {
  if (nz == 0) nz = gavishDonohoX1Rank();
  if (nz < 1) throw InputError(what_ + ": DMDc order n_z = " + std::to_string(nz) + " (must be >= 1)");
  if (nz > x1_.rank)
    throw InputError(what_ + ": DMDc order n_z = " + std::to_string(nz) + " exceeds the numerical rank " +
                     std::to_string(x1_.rank) + " of X1 (" + std::to_string(s_.X1.rows()) + " x " +
                     std::to_string(s_.X1.cols()) + ")");
  if (nz > x1_.U.cols())
    throw InputError(what_ + ": DMDc order n_z = " + std::to_string(nz) + " above the " +
                     std::to_string(x1_.U.cols()) + " POD modes this point was factorized for");
  int r = ruleTruncation(nz);
  if (r > omega_.rank) {
    std::ostringstream os;
    os << what_ << ": Ω truncation r̃ = " << r << " exceeds the numerical rank " << omega_.rank
       << " of [X0; U0" << (o_.algebraic ? "; U1" : "") << "]; r̃ = " << omega_.rank << " used";
    res.warnings.push_back({"truncation_clipped", os.str()});
    r = omega_.rank;
  }
  if (r < 1) throw InputError(what_ + ": Ω = [X0; U0; U1] has rank 0");
  if (r > omega_.U.cols())
    throw InputError(what_ + ": Ω truncation r̃ = " + std::to_string(r) + " above the " +
                     std::to_string(omega_.U.cols()) + " singular vectors this point was factorized for");
  if (r <= nz) {
    std::ostringstream os;
    os << what_ << ": Ω truncation r̃ = " << r << " is not larger than n_z = " << nz
       << " (seed 003 Sec. 2.2 asks r̃ > n_z)";
    res.warnings.push_back({"truncation_below_order", os.str()});
  }
  const Eigen::Index nx = s_.nx(), nu = s_.nu(), ny = s_.ny();
  DmdcLocal out;
  // Kept share of every input row: ‖Ω_i Ṽ_r‖² = ‖Ũ_r(i,:) Σ̃_r‖².
  out.input_share_kept.resize(input_row_norm2_.size());
  for (Eigen::Index i = 0; i < input_row_norm2_.size(); ++i) {
    const double kept =
        (omega_.U.row(nx + i).head(r).transpose().cwiseProduct(omega_.s.head(r))).squaredNorm();
    out.input_share_kept(i) = input_row_norm2_(i) > 0 ? std::min(1.0, kept / input_row_norm2_(i)) : 1.0;
  }
  if (out.input_share_kept.size() && out.input_share_kept.minCoeff() < kInputShareWarning) {
    Eigen::Index worst = 0;
    out.input_share_kept.minCoeff(&worst);
    std::ostringstream os;
    os << what_ << ": Ω truncation r̃ = " << r << " keeps only " << out.input_share_kept(worst)
       << " of input row " << (worst < nu ? "U0(" : "U1(") << worst % nu << ") of [X0; U0"
       << (o_.algebraic ? "; U1" : "") << "]: G" << (o_.algebraic ? "/L are" : " is")
       << " not identified for that channel; raise r̃ (truncation_rule fixed or gavish_donoho)";
    res.warnings.push_back({"inputs_truncated", os.str()});
  }
  out.order = nz;
  out.truncation_rank = r;
  out.omega_sv = omega_.s;
  out.x1_sv = x1_.s;
  out.Uhat = x1_.U.leftCols(nz);
  const auto& Uh = out.Uhat;
  // M = Ûᵀ X1 Ṽ Σ̃⁻¹ (n_z × r̃), then the blocks of Ũᵀ (eqs. (6)–(8) right to left).
  const Eigen::MatrixXd M =
      ((Uh.transpose() * s_.X1) * omega_.V.leftCols(r)) * omega_.s.head(r).cwiseInverse().asDiagonal();
  const auto Ut = omega_.U.leftCols(r);
  LocalModel& m = out.model;
  m.F = M * (Ut.topRows(nx).transpose() * Uh);
  m.G = M * Ut.middleRows(nx, nu).transpose();
  if (o_.algebraic) m.L = M * Ut.bottomRows(nu).transpose();
  const Eigen::MatrixXd Z0 = Uh.transpose() * s_.X0;
  // State-equation residual in reduced coordinates.
  {
    const Eigen::MatrixXd Z1 = Uh.transpose() * s_.X1;
    Eigen::MatrixXd pred = m.F * Z0 + m.G * s_.U0;
    if (o_.algebraic) pred += m.L * s_.U1;
    const double n1 = Z1.norm();
    res.regression_residual.push_back(n1 > 0 ? (Z1 - pred).norm() / n1 : 0.0);
  }
  switch (o_.output) {
    case DmdcOutput::head: {
      Eigen::MatrixXd Phi(nz + nu * (o_.algebraic ? 2 : 1), s_.pairs());
      Phi.topRows(nz) = Z0;
      Phi.middleRows(nz, nu) = s_.U0;
      if (o_.algebraic) Phi.bottomRows(nu) = s_.U1;
      const auto ls = leastSquares(s_.Y0, Phi, internal::pinvOptions(o_.regression_rtol));
      m.H = ls.X.leftCols(nz);
      m.D = ls.X.middleCols(nz, nu);
      if (o_.algebraic) m.P = ls.X.rightCols(nu);
      res.regression_rank.push_back(static_cast<int>(ls.rank));
      res.regression_columns.push_back(static_cast<int>(Phi.rows()));
      if (ls.rank < Phi.rows()) {
        std::ostringstream os;
        os << what_ << ": output-head regression is rank deficient (rank " << ls.rank << " of " << Phi.rows()
           << ")";
        res.warnings.push_back({"rank_deficient", os.str()});
      }
      break;
    }
    case DmdcOutput::known_map:
      if (o_.output_C.rows() != ny)
        throw InputError(what_ + ": output_C has " + std::to_string(o_.output_C.rows()) +
                         " rows, expected n_y = " + std::to_string(ny));
      m.H = o_.output_C * Uh;
      m.D = o_.output_D.size() ? o_.output_D : Eigen::MatrixXd::Zero(ny, nu);
      if (o_.algebraic) m.P = o_.output_P.size() ? o_.output_P : Eigen::MatrixXd::Zero(ny, nu);
      break;
    case DmdcOutput::none:
      m.H = Eigen::MatrixXd::Zero(ny, nz);
      m.D = Eigen::MatrixXd::Zero(ny, nu);
      if (o_.algebraic) m.P = Eigen::MatrixXd::Zero(ny, nu);
      break;
  }
  m.xbar = s_.trim.x;
  m.ubar = s_.trim.u;
  m.ybar = s_.trim.y;
  m.zbar = Uh.transpose() * s_.trim.x;
  const double rho = internal::spectralRadius(m.F);
  m.diagnostics["spectral_radius"] = rho;
  m.diagnostics["truncation_rank"] = r;
  if (out.input_share_kept.size()) m.diagnostics["input_share_kept"] = out.input_share_kept.minCoeff();
  res.truncation_rank.push_back(r);
  res.spectral_radius.push_back(rho);
  res.point_singular_values.push_back(omega_.s);
  if (!(rho < 1.0)) {
    std::ostringstream os;
    os << what_ << ": local DMDc model is not Schur stable (spectral radius " << rho << ")";
    res.warnings.push_back({"unstable_local_model", os.str()});
  }
  if (!m.F.allFinite() || !m.G.allFinite() || !m.H.allFinite())
    throw NumericalError(what_ + ": DMDc produced NaN or Inf");
  return out;
}

DmdcLocal fitDmdc(const SnapshotSet& snapshots, const DmdcOptions& options, RomResult* result) {
  RomResult local;
  RomResult& res = result ? *result : local;
  res.method = options.algebraic ? "admdc" : "dmdc";
  res.algebraic = options.algebraic;
  DmdcLocal out;
  {
    ScopedTimer t(res.timings, "dmdc");
    DmdcPoint p(snapshots, options, "point", options.order);
    out = p.fit(options.order, res);
  }
  res.order = out.order;
  return out;
}

}  // namespace snaprom
