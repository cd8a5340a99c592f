// Out-of-core IOROM (rom/out_of_core.h): POD of the streamed stacked X0 by the exact route (streamed
// TSQR, one read) or the iterated one (subspace iteration to svd_tolerance, one read per step),
// projections QᵀX0 and QᵀX1 (one read), regressions of seed 003 eq. (21) per point.
#include <algorithm>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "core/threading.h"
#include "io/memory_usage.h"
#include "io/streamed_operator.h"
#include "rom/out_of_core.h"

namespace snaprom {

namespace internal {

// Fits one order from the projected data of every point (regressions in parallel over the points,
// internal::forEachPoint).
RomFit ioromFromProjections(const Grid& grid, const std::vector<SnapshotSet>& sets,
                            const std::vector<Eigen::Index>& offsets, const Eigen::MatrixXd& Q,
                            const Eigen::MatrixXd& Z0, const Eigen::MatrixXd& Z1,
                            const Eigen::VectorXd& basis_sv, const IoromOptions& o, int nz) {
  RomFit fit;
  RomResult& res = fit.result;
  res.method = "iorom";
  res.order = nz;
  res.algebraic = o.algebraic;
  res.basis_singular_values = basis_sv;
  ScopedTimer timer(res.timings, "regression");
  LpvModel& m = fit.model;
  m.method = "iorom";
  m.grid = grid;
  m.V = Q.leftCols(nz);
  RomData names;
  names.grid = grid;
  m.points.resize(sets.size());
  internal::forEachPoint(
      sets.size(),
      [&](std::size_t j, RomResult& part) {
        const Eigen::Index c0 = offsets[j], np = offsets[j + 1] - offsets[j];
        LocalModel lm =
            internal::regressLocalModel(Z0.block(0, c0, nz, np), Z1.block(0, c0, nz, np), sets[j],
                                        o.algebraic, o.regression_rtol, internal::pointName(names, j), part);
        lm.zbar = m.V.transpose() * sets[j].trim.x;  // z̄_j = Qᵀ x̄_j (seed 003 Sec. 2.3)
        m.points[j] = std::move(lm);
      },
      res);
  m.warnings = res.warnings;
  return fit;
}

}  // namespace internal

RomSweep fitIoromOutOfCore(const DatasetReader& reader, const IoromOptions& options,
                           const std::vector<int>& orders, const OutOfCoreOptions& ooc,
                           OutOfCoreReport* report) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  ooc.validate();
  internal::checkOrders(orders);
  if (options.basis != IoromBasis::stacked)
    throw OptionError("basis", toString(options.basis), "out-of-core IOROM supports the stacked basis only");
  const auto& info = reader.info();
  if (info.points.empty()) throw InputError(reader.file() + ": no grid points");
  const Eigen::Index nx = info.nx, nu = info.nu, ny = info.ny;
  const std::vector<Eigen::Index> pairs = internal::pairsPerPoint(reader, ooc);
  std::vector<Eigen::Index> offsets{0};
  for (Eigen::Index n : pairs) offsets.push_back(offsets.back() + n);
  const Eigen::Index N = offsets.back();
  const int rmax = *std::max_element(orders.begin(), orders.end());
  const Eigen::Index k = std::min<Eigen::Index>(rmax, std::min(nx, N));
  const long sum_orders = std::accumulate(orders.begin(), orders.end(), 0L);

  RomSweep sweep;
  sweep.orders = orders;
  // Common: the projections QᵀX0, QᵀX1 and their transposes (N × k each); U0, U1, Y0; the models'
  // V (Σ n_z columns) and Q. The POD route adds its own working set (internal::exactPodBytes /
  // iteratedPodBytes).
  const std::size_t common =
      8 * static_cast<std::size_t>(nx * (k + sum_orders) + N * 4 * k + N * (2 * nu + ny) * 2);
  const bool exact = internal::chooseExactPod(ooc, nx, currentRssBytes(), common);
  const std::size_t planned =
      common + (exact ? internal::exactPodBytes(nx) : internal::iteratedPodBytes(nx, N, k, ooc.oversampling));
  OutOfCoreReport rep = internal::planReport(reader, ooc, planned, N);

  const internal::StreamedPoints sp = internal::streamedPoints(reader, ooc, rep.chunk_columns, sweep.timings);
  StreamedOperatorOptions so;
  so.chunk_columns = rep.chunk_columns;
  const StreamedSnapshotOperator X0(reader, sp.blocks, so);

  internal::StreamedPod pod;
  {
    ScopedTimer t(sweep.timings, "pod_basis");
    pod = internal::streamedPod(X0, k, exact, ooc);
  }
  internal::recordPod(pod, exact, rep, sweep.warnings, "iorom", ooc);
  const Eigen::VectorXd& s = pod.S;
  if (rmax > pod.numerical_rank)
    throw InputError("iorom: order n_z = " + std::to_string(rmax) + " exceeds the numerical rank " +
                     std::to_string(pod.numerical_rank) + " of the stacked snapshot matrix X0 (n_x = " +
                     std::to_string(nx) + (exact ? ")" : ", " + std::to_string(s.size()) + " Ritz values)"));
  Eigen::MatrixXd Z0, Z1;
  {
    ScopedTimer t(sweep.timings, "projection");
    // QᵀX0 and QᵀX1 in one pass.
    Eigen::MatrixXd Z0t, Z1t;
    X0.applyTransposePairs(pod.U, Z0t, Z1t);
    Z0 = Z0t.transpose();
    Z1 = Z1t.transpose();
  }
  const Grid grid = internal::gridOf(reader);
  for (int nz : orders)
    sweep.fits.push_back(
        internal::ioromFromProjections(grid, sp.sets, offsets, pod.U, Z0, Z1, s, options, nz));
  rep.samples_read = X0.samplesRead();
  rep.passes = rep.samples_read / N;
  rep.peak_rss_bytes = peakRssBytes();
  if (report) *report = std::move(rep);
  return sweep;
}

}  // namespace snaprom
