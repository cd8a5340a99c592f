#include "rom/bmd.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "core/threading.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

void BmdOptions::validate() const {
  if (order < 0) throw OptionError("order", std::to_string(order), "must be >= 0 (0: from hsv_threshold)");
  if (order == 0 && !(hsv_threshold > 0 && hsv_threshold < 1))
    throw OptionError("hsv_threshold", std::to_string(hsv_threshold),
                      "must be in (0, 1) when order = 0 (n_z from the Hankel singular values)");
  if (!(test_space_rcond >= 0))
    throw OptionError("test_space_rcond", std::to_string(test_space_rcond), "must be >= 0");
}

int bmdOrderFromHsv(const std::vector<GramianFactors>& gramians, double threshold) {
  int nz = 0;
  for (const auto& g : gramians) {
    if (g.hsv.size() == 0) continue;
    int c = 0;
    for (Eigen::Index i = 0; i < g.hsv.size(); ++i) c += g.hsv(i) > threshold * g.hsv(0) ? 1 : 0;
    nz = std::max(nz, c);
  }
  return nz;
}

namespace {

// Per-point SVD of H_j = L_cᵀ L_o, computed once for all orders (Algorithm 1 lines 4–5).
struct PointFactor {
  Eigen::MatrixXd U;  // m_c × k left singular vectors
  Eigen::VectorXd s;
  int rank = 0;
};

// Every Hankel singular value (ranks, diagnostics, HSV weighting) but only the leading `nzmax` left
// vectors (the largest order fitted).
std::vector<PointFactor> factorHankel(const std::vector<GramianFactors>& gramians, int nzmax) {
  std::vector<PointFactor> out(gramians.size());
  parallelFor(gramians.size(), [&](std::size_t j) {  // independent SVDs, one BLAS thread each
    const GramianFactors& g = gramians[j];
    PointFactor& pf = out[j];
    // The HSVs' own factorization when the factors are unchanged (makeGramianFactors), else H
    // reduced here the same way (exactSvd kLeading).
    std::shared_ptr<const LeadingSvd> f = g.hankelFactorization();
    if (!f) f = std::make_shared<const LeadingSvd>(hankelMatrix(g.Lc, g.Lo));
    pf.s = f->singularValues();
    f->vectors(std::min<Eigen::Index>(nzmax, pf.s.size()), &pf.U, nullptr);
    const double tol = static_cast<double>(std::max(g.Lc.cols(), g.Lo.cols())) *
                       std::numeric_limits<double>::epsilon() * (pf.s.size() ? pf.s(0) : 0.0);
    while (pf.rank < pf.s.size() && pf.s(pf.rank) > tol) ++pf.rank;
  });
  return out;
}

void checkGramians(const std::vector<GramianFactors>& gramians, Eigen::Index nx, std::size_t ng) {
  if (gramians.size() != ng)
    throw InputError("bmd: " + std::to_string(gramians.size()) + " Gramian factor pairs for " +
                     std::to_string(ng) + " grid points");
  for (std::size_t j = 0; j < ng; ++j) {
    const auto& g = gramians[j];
    if (g.Lc.rows() != nx || g.Lo.rows() != nx)
      throw InputError("bmd: Gramian factors of point " + std::to_string(j) + " have " +
                       std::to_string(g.Lc.rows()) + "/" + std::to_string(g.Lo.rows()) +
                       " rows, expected n_x = " + std::to_string(nx));
    if (g.Lc.cols() == 0 || g.Lo.cols() == 0)
      throw InputError("bmd: Gramian factors of point " + std::to_string(j) + " are empty");
    if (!g.Lc.allFinite() || !g.Lo.allFinite())
      throw InputError("bmd: Gramian factors of point " + std::to_string(j) + " contain NaN or Inf");
  }
}

BmdProjection projectionFrom(const std::vector<GramianFactors>& gramians, const std::vector<PointFactor>& pf,
                             int nz, const BmdOptions& o) {
  BmdProjection p;
  const std::size_t ng = gramians.size();
  const Eigen::Index nx = gramians.front().Lc.rows();
  for (std::size_t j = 0; j < ng; ++j) {
    if (nz > pf[j].rank)
      throw InputError("bmd: order n_z = " + std::to_string(nz) + " exceeds the rank " +
                       std::to_string(pf[j].rank) + " of H = L_cᵀL_o at point " + std::to_string(j) + " (" +
                       std::to_string(pf[j].s.size()) + " Hankel singular values)");
    p.hsv.push_back(pf[j].s);
  }
  // Lines 1–9: per-point bases, stacked (seed 002 eq. (25) weights optional).
  Eigen::MatrixXd Qbar(nx, nz * static_cast<Eigen::Index>(ng));
  for (std::size_t j = 0; j < ng; ++j) {
    const Eigen::MatrixXd LcU = gramians[j].Lc * pf[j].U.leftCols(nz);
    Eigen::MatrixXd blk = exactSvd(LcU, internal::leadingSvdOptions(nz)).U;
    if (o.hsv_weighting) blk = blk * pf[j].s.head(nz).asDiagonal();
    Qbar.middleCols(static_cast<Eigen::Index>(j) * nz, nz) = blk;
  }
  // Lines 10–11: fixed basis space.
  auto svd = exactSvd(Qbar, internal::leadingSvdOptions(nz));
  p.V = std::move(svd.U);
  internal::fixColumnSigns(p.V);
  p.basis_singular_values = svd.S;
  // Lines 12–18: parameter-varying test spaces.
  for (std::size_t j = 0; j < ng; ++j) {
    const Eigen::MatrixXd Wt = internal::bmdTestSpaceTranspose(gramians[j].Lo, p.V, j, o, p.warnings);
    p.W.push_back(Wt.transpose());
    p.biorthogonality_error.push_back((Wt * p.V - Eigen::MatrixXd::Identity(nz, nz)).cwiseAbs().maxCoeff());
  }
  return p;
}

RomFit fitOrder(const RomData& data, const std::vector<GramianFactors>& gramians,
                const std::vector<PointFactor>& pf, int nz, const BmdOptions& o) {
  RomFit fit;
  RomResult& res = fit.result;
  res.method = "bmd";
  res.order = nz;
  res.algebraic = o.algebraic;
  BmdProjection p;
  {
    ScopedTimer t(res.timings, "projection");
    p = projectionFrom(gramians, pf, nz, o);
  }
  res.basis_singular_values = p.basis_singular_values;
  res.point_singular_values = p.hsv;
  res.warnings = p.warnings;
  ScopedTimer t(res.timings, "regression");
  LpvModel& m = fit.model;
  m.method = "bmd";
  m.grid = data.grid;
  m.V = p.V;
  m.points.resize(data.points.size());
  internal::forEachPoint(
      data.points.size(),
      [&](std::size_t j, RomResult& part) {
        const auto& s = data.points[j];
        const Eigen::MatrixXd Wt = p.W[j].transpose();
        LocalModel lm = internal::regressLocalModel(Wt * s.X0, Wt * s.X1, s, o.algebraic, o.regression_rtol,
                                                    internal::pointName(data, j), part);
        lm.zbar = Wt * s.trim.x;  // z̄_j = W_jᵀ x̄_j (seed 003 eq. (19))
        lm.W = p.W[j];
        lm.hsv = pf[j].s;
        lm.diagnostics["biorthogonality_error"] = p.biorthogonality_error[j];
        m.points[j] = std::move(lm);
      },
      res);
  m.warnings = res.warnings;
  return fit;
}

}  // namespace

namespace internal {

Eigen::MatrixXd bmdTestSpaceCoefficients(const Eigen::Ref<const Eigen::MatrixXd>& LoTV, std::size_t j,
                                         const BmdOptions& options, Warnings& warnings) {
  const Eigen::Index nz = LoTV.cols();
  if (LoTV.rows() < nz)
    throw InputError("bmd: L_o of point " + std::to_string(j) + " has " + std::to_string(LoTV.rows()) +
                     " columns, fewer than n_z = " + std::to_string(nz));
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(LoTV);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(LoTV.rows(), nz);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(nz).triangularView<Eigen::Upper>();
  const Eigen::VectorXd d = R.diagonal().cwiseAbs();
  const double rcond = d.maxCoeff() > 0 ? d.minCoeff() / d.maxCoeff() : 0.0;
  if (!(rcond > options.test_space_rcond))
    throw NumericalError("bmd: test space of point " + std::to_string(j) +
                         " is singular: L_oᵀV has (diagonal) condition estimate " + std::to_string(rcond) +
                         " (V is nearly unobservable there)");
  if (rcond < 1e-6) {
    std::ostringstream os;
    os << "bmd: test space of point " << j << " is ill-conditioned (rcond of R = " << rcond << ")";
    warnings.push_back({"ill_conditioned_test_space", os.str()});
  }
  // W = L_o Q R⁻ᵀ: K = Q R⁻ᵀ ⇔ Kᵀ = R⁻¹ Qᵀ
  return R.triangularView<Eigen::Upper>().solve(Q.transpose()).transpose();
}

Eigen::MatrixXd bmdTestSpaceTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Lo,
                                      const Eigen::Ref<const Eigen::MatrixXd>& V, std::size_t j,
                                      const BmdOptions& options, Warnings& warnings) {
  const Eigen::MatrixXd LoTV = Lo.transpose() * V;  // m_o × n_z
  const Eigen::MatrixXd K = bmdTestSpaceCoefficients(LoTV, j, options, warnings);
  return K.transpose() * Lo.transpose();  // Wᵀ = R⁻¹ Qᵀ L_oᵀ
}

}  // namespace internal

BmdProjection bmdProjection(const std::vector<GramianFactors>& gramians, int nz, const BmdOptions& options) {
  if (gramians.empty()) throw InputError("bmd: no Gramian factors");
  if (nz < 1) throw OptionError("order", std::to_string(nz), "must be >= 1");
  checkGramians(gramians, gramians.front().Lc.rows(), gramians.size());
  return projectionFrom(gramians, factorHankel(gramians, nz), nz, options);
}

RomSweep fitBmdSweep(const RomData& data, const std::vector<GramianFactors>& gramians,
                     const BmdOptions& options, const std::vector<int>& orders) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  internal::checkOrders(orders);
  data.validate();
  checkGramians(gramians, data.nx(), data.points.size());
  RomSweep sweep;
  sweep.orders = orders;
  std::vector<PointFactor> pf;
  {
    ScopedTimer t(sweep.timings, "hankel_svd");
    pf = factorHankel(gramians, *std::max_element(orders.begin(), orders.end()));
  }
  for (const auto& g : gramians)
    sweep.warnings.insert(sweep.warnings.end(), g.warnings.begin(), g.warnings.end());
  for (int nz : orders) sweep.fits.push_back(fitOrder(data, gramians, pf, nz, options));
  return sweep;
}

RomFit fitBmd(const RomData& data, const std::vector<GramianFactors>& gramians, const BmdOptions& options) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  int nz = options.order;
  if (nz == 0) {
    nz = bmdOrderFromHsv(gramians, options.hsv_threshold);
    if (nz < 1) throw InputError("bmd: no Hankel singular value above the threshold");
  }
  RomSweep s = fitBmdSweep(data, gramians, options, {nz});
  RomFit f = std::move(s.fits.front());
  f.result.timings.insert(f.result.timings.begin(), s.timings.begin(), s.timings.end());
  f.result.warnings.insert(f.result.warnings.begin(), s.warnings.begin(), s.warnings.end());
  f.model.warnings = f.result.warnings;
  return f;
}

}  // namespace snaprom
