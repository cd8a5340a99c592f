// Out-of-core BMD (rom/out_of_core.h): seed 003 Algorithm 1 with identified-model Gramian factors
// kept in the r_g coordinates of each point's randomized POD basis Q_j.
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include <unistd.h>

#include "core/error.h"
#include "gramian/dense_numerics.h"
#include "io/memory_usage.h"
#include "io/streamed_operator.h"
#include "linalg/randomized_svd.h"
#include "rom/out_of_core.h"

namespace snaprom {

namespace {

// The per-point bases Q_j (n_x × r_g each) on disk between the two stages of the fit; removed on
// destruction.
class BasisStore {
 public:
  BasisStore(const std::string& dir, Eigen::Index nx, Eigen::Index rg, std::size_t points)
      : nx_(nx), rg_(rg) {
    static std::atomic<int> counter{0};
    const std::filesystem::path base =
        dir.empty() ? std::filesystem::temp_directory_path() : std::filesystem::path(dir);
    path_ = (base / ("snaprom-ooc-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".bin"))
                .string();
    file_.open(path_, std::ios::in | std::ios::out | std::ios::binary | std::ios::trunc);
    if (!file_) throw FileError(path_, "", "cannot create the temporary basis file (set temp_dir)");
    (void)points;
  }
  ~BasisStore() {
    file_.close();
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  BasisStore(const BasisStore&) = delete;
  BasisStore& operator=(const BasisStore&) = delete;

  void put(std::size_t j, const Eigen::MatrixXd& Q) {
    file_.seekp(offset(j));
    file_.write(reinterpret_cast<const char*>(Q.data()), static_cast<std::streamsize>(bytes()));
    if (!file_) throw FileError(path_, "", "cannot write the temporary basis file (disk full?)");
  }
  void get(std::size_t j, Eigen::MatrixXd& Q) {
    Q.resize(nx_, rg_);
    file_.flush();
    file_.seekg(offset(j));
    file_.read(reinterpret_cast<char*>(Q.data()), static_cast<std::streamsize>(bytes()));
    if (!file_) throw FileError(path_, "", "cannot read the temporary basis file");
  }

 private:
  std::size_t bytes() const { return 8 * static_cast<std::size_t>(nx_ * rg_); }
  std::streamoff offset(std::size_t j) const { return static_cast<std::streamoff>(j * bytes()); }
  Eigen::Index nx_, rg_;
  std::string path_;
  std::fstream file_;
};

// What stage 1 keeps per point (all small: r_g rows).
struct PointData {
  Eigen::MatrixXd Z0, Z1;  // Q_jᵀX0_j, Q_jᵀX1_j
  Eigen::VectorXd Qxbar;   // Q_jᵀ x̄_j
  GramianFactors g;        // L_c,r, L_o,r in r_g coordinates, HSVs
  Eigen::MatrixXd U;       // left singular vectors of H_j = L_c,rᵀ L_o,r (Algorithm 1 line 4)
  Eigen::VectorXd s;
  int rank = 0;
};

}  // namespace

RomSweep fitBmdOutOfCore(const DatasetReader& reader, const BmdOptions& options,
                         const IdentifiedGramianOptions& gramian, const std::vector<int>& orders,
                         const OutOfCoreOptions& ooc, OutOfCoreReport* report) {
  options.validate();
  ooc.validate();
  internal::checkOrders(orders);
  const auto& info = reader.info();
  if (info.points.empty()) throw InputError(reader.file() + ": no grid points");
  const int nzmax = *std::max_element(orders.begin(), orders.end());
  IdentifiedGramianOptions go = gramian;
  if (go.order == 0 && go.nz_hint == 0) go.nz_hint = nzmax;
  go.validate();
  const int rg = go.order > 0 ? go.order : std::max(go.nz_hint + 10, 40);
  const Eigen::Index nx = info.nx, nu = info.nu, ny = info.ny;
  const std::size_t ng = info.points.size();
  const std::vector<Eigen::Index> pairs = internal::pairsPerPoint(reader, ooc);
  const Eigen::Index N = std::accumulate(pairs.begin(), pairs.end(), Eigen::Index(0));
  const Eigen::Index npmax = *std::max_element(pairs.begin(), pairs.end());
  const Eigen::Index lg = std::min<Eigen::Index>(rg + ooc.oversampling, std::min(nx, npmax));
  const long sum_orders = std::accumulate(orders.begin(), orders.end(), 0L);
  const Eigen::Index G = static_cast<Eigen::Index>(ng);

  // Stage 1 per point: the randomized SVD (≈ 4 n_x × l plus Q_j); kept: Q_jᵀX0_j, Q_jᵀX1_j, U0,
  // U1, Y0. Stage 2 per order: the stacked blocks and their SVD (≈ 3 n_x × n_z n_g), Q_j, V; the
  // models' W_j (n_x × n_z per point and order).
  const std::size_t planned =
      8 * static_cast<std::size_t>(nx * (4 * lg + 2 * rg + sum_orders * (G + 1) + 3 * nzmax * G) +
                                   npmax * 4 * lg + N * (2 * rg + 2 * (2 * nu + ny)));
  OutOfCoreReport rep = internal::planReport(reader, ooc, planned, npmax);

  RomSweep sweep;
  sweep.orders = orders;
  const internal::StreamedPoints sp = internal::streamedPoints(reader, ooc, rep.chunk_columns, sweep.timings);
  const std::vector<SnapshotSet>& sets = sp.sets;
  StreamedOperatorOptions so;
  so.chunk_columns = rep.chunk_columns;

  BasisStore store(ooc.temp_dir, nx, rg, ng);
  std::vector<PointData> pd(ng);
  RandomizedSvdOptions ro;
  ro.rank = rg;
  ro.oversampling = ooc.oversampling;
  ro.power_iterations = ooc.power_iterations;
  ro.seed = ooc.seed;
  {
    ScopedTimer t(sweep.timings, "identified_gramians");
    for (std::size_t j = 0; j < ng; ++j) {
      const std::string what = "points/" + info.points[j].id;
      const StreamedSnapshotOperator X0(reader, {sp.blocks[j]}, so);
      if (rg > std::min(nx, pairs[j]))
        throw InputError(what + ": identified-model Gramian order r_g = " + std::to_string(rg) +
                         " exceeds min(n_x, pairs) = " + std::to_string(std::min(nx, pairs[j])));
      SvdResult svd = streamedRandomizedSvd(X0, ro);  // POD of X0_j (gramian/model_gramian.h), q + 1 reads
      const Eigen::VectorXd& s = svd.sketch_singular_values;
      const double tol = static_cast<double>(std::max(nx, pairs[j])) * 2.2e-16 * s(0);
      int numrank = 0;
      while (numrank < s.size() && s(numrank) > tol) ++numrank;
      if (rg > numrank)
        throw InputError(what + ": identified-model Gramian order r_g = " + std::to_string(rg) +
                         " exceeds the numerical rank " + std::to_string(numrank) + " of X0 (" +
                         std::to_string(nx) + " x " + std::to_string(pairs[j]) + ", randomized sketch of " +
                         std::to_string(s.size()) + " columns)");
      PointData& p = pd[j];
      svd.V.resize(0, 0);
      Eigen::MatrixXd Z0t, Z1t;
      X0.applyTransposePairs(svd.U, Z0t, Z1t);  // Q_jᵀX0_j, Q_jᵀX1_j in one read
      p.Z0 = Z0t.transpose();
      p.Z1 = Z1t.transpose();
      p.Qxbar = svd.U.transpose() * sp.blocks[j].xbar;
      p.g = gramianFactorsFromProjectedData(p.Z0, p.Z1, sets[j], go, what);
      for (const auto& w : p.g.warnings)
        sweep.warnings.push_back({w.code, info.points[j].id + ": " + w.message});
      // Algorithm 1 lines 4–5, once for all orders (H_j = L_cᵀL_o = L_c,rᵀ Q_jᵀQ_j L_o,r).
      const Eigen::MatrixXd H = p.g.Lc.transpose() * p.g.Lo;
      auto hs = exactSvd(H, internal::bdcSvdOptions(false));
      p.U = std::move(hs.U);
      p.s = std::move(hs.S);
      const double htol = static_cast<double>(std::max(H.rows(), H.cols())) *
                          std::numeric_limits<double>::epsilon() * (p.s.size() ? p.s(0) : 0.0);
      while (p.rank < p.s.size() && p.s(p.rank) > htol) ++p.rank;
      store.put(j, svd.U);
      rep.samples_read += X0.samplesRead();
      rep.sketch_singular_values.push_back(s);
    }
  }

  const Grid grid = internal::gridOf(reader);
  RomData names;
  names.grid = grid;
  Eigen::MatrixXd Qj;
  for (int nz : orders) {
    RomFit fit;
    RomResult& res = fit.result;
    res.method = "bmd";
    res.order = nz;
    res.algebraic = options.algebraic;
    LpvModel& m = fit.model;
    m.method = "bmd";
    m.grid = grid;
    std::vector<Eigen::MatrixXd> Wt(ng);  // (W_j = Q_j Wt_jᵀ)ᵀ in r_g coordinates: nz × r_g
    std::vector<double> biorth(ng);
    {
      ScopedTimer t(res.timings, "projection");
      // Lines 1–9: per-point bases Q_j · sv(L_c,r Ũ) (optionally × HSVs, seed 002 eq. (25)), stacked.
      Eigen::MatrixXd Qbar(nx, nz * G);
      for (std::size_t j = 0; j < ng; ++j) {
        const PointData& p = pd[j];
        if (nz > p.rank)
          throw InputError("bmd: order n_z = " + std::to_string(nz) + " exceeds the rank " +
                           std::to_string(p.rank) + " of H = L_cᵀL_o at point " + std::to_string(j) + " (" +
                           std::to_string(p.s.size()) + " Hankel singular values)");
        Eigen::MatrixXd blk =
            exactSvd(p.g.Lc * p.U.leftCols(nz), internal::bdcSvdOptions(false)).U.leftCols(nz);
        if (options.hsv_weighting) blk = blk * p.s.head(nz).asDiagonal();
        store.get(j, Qj);
        Qbar.middleCols(static_cast<Eigen::Index>(j) * nz, nz).noalias() = Qj * blk;
      }
      // Lines 10–11: fixed basis space.
      auto svd = exactSvd(Qbar, internal::bdcSvdOptions(false));
      Qbar.resize(0, 0);
      m.V = svd.U.leftCols(nz);
      res.basis_singular_values = svd.S;
      // Lines 12–18: test spaces W_j = L_o Q R⁻ᵀ with L_o = Q_j L_o,r.
      for (std::size_t j = 0; j < ng; ++j) {
        const PointData& p = pd[j];
        store.get(j, Qj);
        const Eigen::MatrixXd QtV = Qj.transpose() * m.V;  // r_g × n_z
        Wt[j] = internal::bmdTestSpaceTranspose(p.g.Lo, QtV, j, options, res.warnings);
        biorth[j] = (Wt[j] * QtV - Eigen::MatrixXd::Identity(nz, nz)).cwiseAbs().maxCoeff();
        Eigen::MatrixXd W(nx, nz);
        W.noalias() = Qj * Wt[j].transpose();
        LocalModel lm;
        lm.W = std::move(W);
        m.points.push_back(std::move(lm));
      }
    }
    res.point_singular_values.reserve(ng);
    for (const auto& p : pd) res.point_singular_values.push_back(p.s);
    {
      ScopedTimer t(res.timings, "regression");
      // W_jᵀX_j = Wt_j Q_jᵀX_j from the stage-1 projections; points in parallel, merged in order.
      internal::forEachPoint(
          ng,
          [&](std::size_t j, RomResult& part) {
            const PointData& p = pd[j];
            LocalModel lm =
                internal::regressLocalModel(Wt[j] * p.Z0, Wt[j] * p.Z1, sets[j], options.algebraic,
                                            options.regression_rtol, internal::pointName(names, j), part);
            lm.zbar = Wt[j] * p.Qxbar;  // z̄_j = W_jᵀ x̄_j (seed 003 eq. (19))
            lm.W = std::move(m.points[j].W);
            lm.hsv = p.s;
            lm.diagnostics["biorthogonality_error"] = biorth[j];
            m.points[j] = std::move(lm);
          },
          res);
    }
    m.warnings = res.warnings;
    sweep.fits.push_back(std::move(fit));
  }
  rep.passes = N > 0 ? rep.samples_read / N : 0;
  rep.peak_rss_bytes = peakRssBytes();
  if (report) *report = std::move(rep);
  return sweep;
}

}  // namespace snaprom
