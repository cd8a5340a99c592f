#include "rom/iorom.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "gramian/dense_numerics.h"

namespace snaprom {

const char* toString(IoromBasis b) {
  return b == IoromBasis::stacked ? "stacked" : "incremental";
}

IoromBasis ioromBasisFromString(const std::string& s) {
  if (s == "stacked") return IoromBasis::stacked;
  if (s == "incremental") return IoromBasis::incremental;
  throw OptionError("basis", s, "expected stacked or incremental");
}

void IoromOptions::validate() const {
  if (order < 1) throw OptionError("order", std::to_string(order), "must be >= 1");
}

namespace {

// Q (n_x × r) and the singular values of the stacked X0 (or the incremental approximation).
struct Basis {
  Eigen::MatrixXd Q;
  Eigen::VectorXd sv;
  int numerical_rank = 0;
};

Basis computeBasis(const RomData& data, IoromBasis kind, int r) {
  Basis b;
  const Eigen::Index nx = data.nx();
  if (kind == IoromBasis::stacked) {
    // Stacked X0ᵀ (N × n_x, N = Σ n_s): its Householder QR (the long side) is the bulk of the work;
    // its right singular vectors are the POD modes, only the leading r are formed.
    Eigen::Index total = 0;
    for (const auto& s : data.points) total += s.pairs();
    Eigen::MatrixXd Xt(total, nx);
    Eigen::Index c = 0;
    for (const auto& s : data.points) {
      Xt.middleRows(c, s.pairs()) = s.X0.transpose();
      c += s.pairs();
    }
    const Eigen::Index kmax = std::min(Xt.rows(), Xt.cols());
    auto svd = exactSvd(Xt, internal::leadingSvdOptions(std::min<Eigen::Index>(r, kmax), false, true));
    b.sv = std::move(svd.S);
    b.Q = std::move(svd.V);
    const double tol = static_cast<double>(std::max(Xt.rows(), Xt.cols())) *
                       std::numeric_limits<double>::epsilon() * (b.sv.size() ? b.sv(0) : 0.0);
    while (b.numerical_rank < b.sv.size() && b.sv(b.numerical_rank) > tol) ++b.numerical_rank;
  } else {
    Eigen::MatrixXd US(nx, 0);  // Q S of the running truncated SVD
    for (const auto& s : data.points) {
      Eigen::MatrixXd M(nx, US.cols() + s.pairs());
      M << US, s.X0;
      const Eigen::Index keep = std::min<Eigen::Index>(r, std::min(M.rows(), M.cols()));
      const auto svd = exactSvd(M, internal::leadingSvdOptions(keep));
      US = svd.U.leftCols(keep) * svd.S.head(keep).asDiagonal();
      b.Q = svd.U.leftCols(keep);
      b.sv = svd.S;
    }
    const double tol = 1e3 * std::numeric_limits<double>::epsilon() * (b.sv.size() ? b.sv(0) : 0.0);
    while (b.numerical_rank < b.sv.size() && b.sv(b.numerical_rank) > tol) ++b.numerical_rank;
  }
  return b;
}

RomFit fitWithBasis(const RomData& data, const IoromOptions& o, const Basis& b, int nz,
                    const std::vector<Eigen::MatrixXd>& QX0, const std::vector<Eigen::MatrixXd>& QX1) {
  RomFit fit;
  RomResult& res = fit.result;
  res.method = "iorom";
  res.order = nz;
  res.algebraic = o.algebraic;
  res.basis_singular_values = b.sv;
  ScopedTimer timer(res.timings, "regression");
  LpvModel& m = fit.model;
  m.method = "iorom";
  m.grid = data.grid;
  m.V = b.Q.leftCols(nz);
  m.points.resize(data.points.size());
  internal::forEachPoint(
      data.points.size(),
      [&](std::size_t j, RomResult& part) {
        const auto& s = data.points[j];
        LocalModel lm = internal::regressLocalModel(QX0[j].topRows(nz), QX1[j].topRows(nz), s, o.algebraic,
                                                    o.regression_rtol, internal::pointName(data, j), part);
        lm.zbar = m.V.transpose() * s.trim.x;  // z̄_j = Qᵀ x̄_j (seed 003 Sec. 2.3)
        m.points[j] = std::move(lm);
      },
      res);
  m.warnings = res.warnings;
  return fit;
}

}  // namespace

RomSweep fitIoromSweep(const RomData& data, const IoromOptions& options, const std::vector<int>& orders) {
  options.validate();
  internal::checkOrders(orders);
  data.validate();
  RomSweep sweep;
  sweep.orders = orders;
  const int rmax = *std::max_element(orders.begin(), orders.end());
  Basis b;
  {
    ScopedTimer t(sweep.timings, "pod_basis");
    b = computeBasis(data, options.basis, rmax);
  }
  if (rmax > b.numerical_rank)
    throw InputError("iorom: order n_z = " + std::to_string(rmax) + " exceeds the numerical rank " +
                     std::to_string(b.numerical_rank) +
                     " of the stacked snapshot matrix X0 (n_x = " + std::to_string(data.nx()) + ")");
  std::vector<Eigen::MatrixXd> QX0, QX1;
  {
    ScopedTimer t(sweep.timings, "projection");
    for (const auto& s : data.points) {
      QX0.push_back(b.Q.transpose() * s.X0);
      QX1.push_back(b.Q.transpose() * s.X1);
    }
  }
  for (int nz : orders) sweep.fits.push_back(fitWithBasis(data, options, b, nz, QX0, QX1));
  return sweep;
}

RomFit fitIorom(const RomData& data, const IoromOptions& options) {
  RomSweep s = fitIoromSweep(data, options, {options.order});
  RomFit f = std::move(s.fits.front());
  f.result.timings.insert(f.result.timings.begin(), s.timings.begin(), s.timings.end());
  return f;
}

}  // namespace snaprom
