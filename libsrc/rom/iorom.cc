#include "rom/iorom.h"

#include <Eigen/QR>
#include <algorithm>
#include <limits>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/parallel_for.h"
#include "core/threading.h"
#include "gramian/detail/dense_numerics.h"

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

// R factors of groups of consecutive points, stacked: [R_1; …; R_G] with X0ᵀ = Q̃ [R_1; …; R_G]
// for an orthonormal Q̃, so its singular values and right vectors are those of X0ᵀ. G is the
// largest power of two ≤ min(8, N / (4 n_x)) (each group several times taller than wide; powers of
// two keep the cores evenly busy), and never more than the points.
Eigen::MatrixXd stackedTriangularFactor(const RomData& data, Eigen::Index total) {
  const Eigen::Index nx = data.nx();
  const std::size_t np = data.points.size();
  std::size_t groups = 1;
  while (groups * 2 <= std::min<std::size_t>(8, np) &&
         static_cast<Eigen::Index>(groups * 2) * 4 * nx <= total)
    groups *= 2;
  // Group g holds the points whose first row lies in [g N/G, (g+1) N/G).
  std::vector<std::size_t> first(groups + 1, np);
  {
    Eigen::Index row = 0;
    std::size_t g = 0;
    for (std::size_t j = 0; j < np; ++j) {
      while (g < groups && row >= static_cast<Eigen::Index>(g) * total / static_cast<Eigen::Index>(groups))
        first[g++] = j;
      row += data.points[j].pairs();
    }
  }
  auto stack = [&](std::size_t a, std::size_t b) {
    Eigen::Index rows = 0;
    for (std::size_t j = a; j < b; ++j) rows += data.points[j].pairs();
    Eigen::MatrixXd Xt(rows, nx);
    Eigen::Index c = 0;
    for (std::size_t j = a; j < b; ++j) {
      Xt.middleRows(c, data.points[j].pairs()) = data.points[j].X0.transpose();
      c += data.points[j].pairs();
    }
    return Xt;
  };
  if (groups == 1) return stack(0, np);
  std::vector<Eigen::MatrixXd> R(groups);
  parallelFor(groups, [&](std::size_t g) {
    if (first[g] == first[g + 1]) {  // no point starts in this row range
      R[g].resize(0, nx);
      return;
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(stack(first[g], first[g + 1]));
    const Eigen::Index k = std::min(qr.rows(), nx);
    R[g] = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  });
  Eigen::Index rows = 0;
  for (const auto& Rg : R) rows += Rg.rows();
  Eigen::MatrixXd S(rows, nx);
  Eigen::Index c = 0;
  for (const auto& Rg : R) {
    S.middleRows(c, Rg.rows()) = Rg;
    c += Rg.rows();
  }
  return S;
}

Basis computeBasis(const RomData& data, IoromBasis kind, int r) {
  Basis b;
  const Eigen::Index nx = data.nx();
  // Serial BLAS throughout: the groups' QRs run in parallel, and the bidiagonalization (BLAS-2) gains
  // nothing from a second thread; no spinning OpenBLAS workers are left for the regressions.
  internal::SerialBlas serial;
  if (kind == IoromBasis::stacked) {
    // The POD modes are the right singular vectors of the stacked X0ᵀ (N × n_x, N = Σ n_s), equally
    // of the triangular factor R of X0ᵀ = Q R (Q is never needed). R by a two-level TSQR: the points
    // in a fixed number of consecutive groups (from the sizes only, never the thread count), one
    // Householder QR per group in parallel, then the SVD (its own QR + dgebrd) of the stacked R_g.
    Eigen::Index total = 0;
    for (const auto& s : data.points) total += s.pairs();
    const Eigen::MatrixXd R = stackedTriangularFactor(data, total);
    const Eigen::Index kmax = std::min(total, nx);
    auto svd = exactSvd(R, internal::leadingSvdOptions(std::min<Eigen::Index>(r, kmax), false, true));
    b.sv = std::move(svd.S);
    b.Q = std::move(svd.V);
    const double tol = static_cast<double>(std::max(total, nx)) * std::numeric_limits<double>::epsilon() *
                       (b.sv.size() ? b.sv(0) : 0.0);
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
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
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
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  RomSweep s = fitIoromSweep(data, options, {options.order});
  RomFit f = std::move(s.fits.front());
  f.result.timings.insert(f.result.timings.begin(), s.timings.begin(), s.timings.end());
  return f;
}

}  // namespace snaprom
