// Out-of-core IOROM (rom/out_of_core.h): randomized SVD of the streamed stacked X0 (q + 1 reads),
// projections QᵀX0 and QᵀX1 (one read), regressions of seed 003 eq. (21) per point.
#include <algorithm>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "io/memory_usage.h"
#include "io/streamed_operator.h"
#include "linalg/randomized_svd.h"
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
  const Eigen::Index l = std::min(k + ooc.oversampling, std::min(nx, N));
  const long sum_orders = std::accumulate(orders.begin(), orders.end(), 0L);

  RomSweep sweep;
  sweep.orders = orders;
  // Randomized SVD: Ω, Z (N × l), the sketch, its QR and Q (≈ 3 n_x × l at once), U, V; the
  // projections ΣVᵀ, QᵀX1 and its transpose (N × k each); U0, U1, Y0; the models' V (Σ n_z columns).
  const std::size_t planned = 8 * static_cast<std::size_t>(nx * (4 * l + k + sum_orders) +
                                                           N * (4 * l + 3 * k) + N * (2 * nu + ny) * 2);
  OutOfCoreReport rep = internal::planReport(reader, ooc, planned, N);

  const internal::StreamedPoints sp = internal::streamedPoints(reader, ooc, rep.chunk_columns, sweep.timings);
  StreamedOperatorOptions so;
  so.chunk_columns = rep.chunk_columns;
  const StreamedSnapshotOperator X0(reader, sp.blocks, so);

  RandomizedSvdOptions ro;
  ro.rank = k;
  ro.oversampling = ooc.oversampling;
  ro.power_iterations = ooc.power_iterations;
  ro.seed = ooc.seed;
  SvdResult svd;
  {
    ScopedTimer t(sweep.timings, "pod_basis");
    svd = streamedRandomizedSvd(X0, ro);  // q + 1 reads of X0 (io/streamed_operator.h)
  }
  sweep.warnings.insert(sweep.warnings.end(), svd.warnings.begin(), svd.warnings.end());
  const Eigen::VectorXd& s = svd.sketch_singular_values;
  const double tol = static_cast<double>(std::max(nx, N)) * std::numeric_limits<double>::epsilon() * s(0);
  int numrank = 0;
  while (numrank < s.size() && s(numrank) > tol) ++numrank;
  if (rmax > numrank)
    throw InputError("iorom: order n_z = " + std::to_string(rmax) + " exceeds the numerical rank " +
                     std::to_string(numrank) + " of the stacked snapshot matrix X0 (n_x = " +
                     std::to_string(nx) + ", randomized sketch of " + std::to_string(l) + " columns)");
  Eigen::MatrixXd Z0, Z1;
  {
    ScopedTimer t(sweep.timings, "projection");
    svd.V.resize(0, 0);
    // QᵀX0 and QᵀX1 in one pass (the SVD of X0ᵀ gives X0 P = UΣVᵀ, not QᵀX0 = ΣVᵀ unless the
    // sketch is exact; io/streamed_operator.h).
    Eigen::MatrixXd Z0t, Z1t;
    X0.applyTransposePairs(svd.U, Z0t, Z1t);
    Z0 = Z0t.transpose();
    Z1 = Z1t.transpose();
  }
  const Grid grid = internal::gridOf(reader);
  for (int nz : orders)
    sweep.fits.push_back(
        internal::ioromFromProjections(grid, sp.sets, offsets, svd.U, Z0, Z1, s, options, nz));
  rep.samples_read = X0.samplesRead();
  rep.passes = rep.samples_read / N;
  rep.sketch_singular_values.push_back(s);
  rep.peak_rss_bytes = peakRssBytes();
  if (report) *report = std::move(rep);
  return sweep;
}

}  // namespace snaprom
