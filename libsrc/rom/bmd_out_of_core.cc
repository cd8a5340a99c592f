// Out-of-core BMD (rom/out_of_core.h): seed 003 Algorithm 1 on Gramian factors stored by row blocks
// in a temporary file, with every Gramian source of the in-memory fit (gramian/dataset_gramians.h).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/threading.h"
#include "gramian/detail/dense_numerics.h"
#include "io/memory_usage.h"
#include "io/streamed_operator.h"
#include "rom/out_of_core.h"

namespace snaprom {

namespace {

// n_x × m matrices in a temporary file, each laid out by row blocks of `rb` rows: block b (rows
// r0 … r0 + nr) is the nr × m column-major matrix at offset base + r0 · m. Columns arrive in any
// order (writeColumns: one contiguous nr × c piece per block), rows are read block by block.
// Removed on destruction.
class FactorStore {
 public:
  struct Entry {
    std::size_t base = 0;  // in doubles
    Eigen::Index cols = 0;
  };
  FactorStore(const std::string& dir, Eigen::Index nx, Eigen::Index rb)
      : nx_(nx), rb_(std::max<Eigen::Index>(rb, 1)) {
    static std::atomic<int> counter{0};
    const std::filesystem::path base =
        dir.empty() ? std::filesystem::temp_directory_path() : std::filesystem::path(dir);
    path_ = (base / ("snaprom-ooc-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".bin"))
                .string();
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0600);
    if (fd_ < 0) throw FileError(path_, "", "cannot create the temporary factor file (set temp_dir)");
  }
  ~FactorStore() {
    ::close(fd_);
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  FactorStore(const FactorStore&) = delete;
  FactorStore& operator=(const FactorStore&) = delete;

  Eigen::Index rowBlock() const { return rb_; }
  Entry allocate(Eigen::Index cols) {
    Entry e{next_, cols};
    next_ += static_cast<std::size_t>(nx_) * static_cast<std::size_t>(cols);
    return e;
  }
  // Columns [col, col + C.cols()) of the matrix (C is n_x × c). Each column's piece of a block is
  // contiguous on both sides (column-major C, column-major blocks): written straight from C, no copy.
  void writeColumns(const Entry& e, Eigen::Index col, const Eigen::Ref<const Eigen::MatrixXd>& C) {
    for (Eigen::Index r0 = 0; r0 < nx_; r0 += rb_) {
      const Eigen::Index nr = std::min(rb_, nx_ - r0);
      for (Eigen::Index i = 0; i < C.cols(); ++i)
        io(true, e.base + static_cast<std::size_t>(r0 * e.cols + (col + i) * nr),
           const_cast<double*>(&C.coeffRef(r0, i)), nr);
    }
  }
  void readRows(const Entry& e, Eigen::Index r0, Eigen::Index nr, Eigen::MatrixXd& out) {
    out.resize(nr, e.cols);
    io(false, e.base + static_cast<std::size_t>(r0 * e.cols), out.data(), out.size());
  }
  Eigen::MatrixXd readAll(const Entry& e) {
    Eigen::MatrixXd M(nx_, e.cols), b;
    for (Eigen::Index r0 = 0; r0 < nx_; r0 += rb_) {
      const Eigen::Index nr = std::min(rb_, nx_ - r0);
      readRows(e, r0, nr, b);
      M.middleRows(r0, nr) = b;
    }
    return M;
  }

 private:
  void io(bool write, std::size_t offset, double* data, Eigen::Index count) {
    auto* p = reinterpret_cast<char*>(data);
    std::size_t left = 8 * static_cast<std::size_t>(count);
    auto off = static_cast<off_t>(8 * offset);
    while (left > 0) {
      const ssize_t n = write ? ::pwrite(fd_, p, left, off) : ::pread(fd_, p, left, off);
      if (n <= 0)
        throw FileError(path_, "",
                        write ? "cannot write the temporary factor file (disk full?)"
                              : "cannot read the temporary factor file");
      p += n;
      off += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  Eigen::Index nx_, rb_;
  std::size_t next_ = 0;
  std::string path_;
  int fd_ = -1;
};

// Visits the row blocks of one or two stored factors of the same n_x: f(r0, nr, A_b, B_b).
template <typename F>
void forEachRowBlock(FactorStore& store, Eigen::Index nx, const FactorStore::Entry& a,
                     const FactorStore::Entry* b, long& passes, F&& f) {
  Eigen::MatrixXd A, B;
  for (Eigen::Index r0 = 0; r0 < nx; r0 += store.rowBlock()) {
    const Eigen::Index nr = std::min(store.rowBlock(), nx - r0);
    store.readRows(a, r0, nr, A);
    if (b) store.readRows(*b, r0, nr, B);
    f(r0, nr, A, B);
  }
  ++passes;
}

// What the fit keeps of each point between the stages (all but W small).
struct PointData {
  FactorStore::Entry Lc, Lo, M;  // the factors, and L_c Ũ (n_x × n_z,max)
  Eigen::VectorXd s;             // Hankel singular values
  int rank = 0;
};

// Receives the columns of one factor chunk by chunk and stores them, or — when the factor has more
// columns than rows and `compress` — reduces them by a streamed TSQR of Lᵀ to L̃ = Rᵀ (n_x × n_x,
// the same Gramian L̃L̃ᵀ = LLᵀ), as the in-memory fit's compressFactor (gramian/dataset_gramians.cc).
class FactorSink {
 public:
  FactorSink(FactorStore& store, Eigen::Index nx, Eigen::Index cols, bool compress, Eigen::Index buffer)
      : store_(store), compress_(compress && cols > nx) {
    if (compress_)
      acc_.emplace(nx, std::max<Eigen::Index>(buffer, 1));
    else
      entry_ = store.allocate(cols);
  }
  void add(const Eigen::Ref<const Eigen::MatrixXd>& C) {
    if (compress_)
      acc_->add(C.transpose());
    else
      store_.writeColumns(entry_, col_, C);
    col_ += C.cols();
  }
  FactorStore::Entry finish() {
    if (compress_) {
      const Eigen::MatrixXd Lt = acc_->result().transpose();  // n_x × min(m, n_x)
      acc_.reset();
      entry_ = store_.allocate(Lt.cols());
      store_.writeColumns(entry_, 0, Lt);
    }
    return entry_;
  }

 private:
  FactorStore& store_;
  bool compress_;
  std::optional<TriangularAccumulator> acc_;
  FactorStore::Entry entry_;
  Eigen::Index col_ = 0;
};

// Streams the runs' states into `sink` as the columns (x_k − x̄) · scale of a factor
// (gramian/impulse_gramian.h), recording their decay; returns the reads' sample count.
long streamImpulseFactor(const DatasetReader& reader, const std::vector<const RunInfo*>& runs,
                         const std::vector<Trajectory>& meta, const Eigen::VectorXd& xbar,
                         const ImpulseGramianOptions& opts, const std::string& what, Eigen::Index chunk,
                         FactorSink& sink, GramianFactorPart& part) {
  std::vector<const Trajectory*> mp;
  for (const auto& t : meta) mp.push_back(&t);
  const std::vector<double> scales = impulseRunScales(mp, opts, what);
  const Eigen::Index nx = xbar.size();
  Eigen::MatrixXd buf;
  long read = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunInfo& r = *runs[i];
    Eigen::VectorXd norms(r.samples);
    for (Eigen::Index k = 0; k < r.samples; k += chunk) {
      const Eigen::Index c = std::min(chunk, r.samples - k);
      buf.resize(nx, c);
      reader.readSamples(r, 'x', k, c, buf);
      buf = (buf.colwise() - xbar) * scales[i];
      norms.segment(k, c) = buf.colwise().norm().transpose();
      sink.add(buf);
      read += c;
    }
    recordImpulseRunDecay(norms, meta[i], opts, what, part);
  }
  return read;
}

}  // namespace

RomSweep fitBmdOutOfCore(const DatasetReader& reader, const BmdOptions& options,
                         const DatasetGramianOptions& gramian, const std::vector<int>& orders,
                         const OutOfCoreOptions& ooc, OutOfCoreReport* report) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  ooc.validate();
  gramian.validate();
  internal::checkOrders(orders);
  const auto& info = reader.info();
  if (info.points.empty()) throw InputError(reader.file() + ": no grid points");
  const int nzmax = *std::max_element(orders.begin(), orders.end());
  IdentifiedGramianOptions go = gramian.identified;
  if (go.order == 0 && go.nz_hint == 0) go.nz_hint = nzmax;
  const GramianChoice choice = chooseGramianSource(gramian.source, readerHasGramianRuns(reader), go.order);
  const GramianSource src = choice.used;
  if (src == GramianSource::impulse_identified)
    throw InputError(reader.file() +
                     ": --gramian impulse_identified is not available out of core (in memory "
                     "only); use --gramian identified or runs");
  const int rg = go.order > 0 ? go.order : std::max(go.nz_hint + 10, 40);
  const Eigen::Index nx = info.nx, nu = info.nu, ny = info.ny;
  const std::size_t ng = info.points.size();
  const Eigen::Index G = static_cast<Eigen::Index>(ng);
  const std::vector<Eigen::Index> pairs = internal::pairsPerPoint(reader, ooc);
  const Eigen::Index N = std::accumulate(pairs.begin(), pairs.end(), Eigen::Index(0));
  const Eigen::Index npmax = *std::max_element(pairs.begin(), pairs.end());
  const long sum_orders = std::accumulate(orders.begin(), orders.end(), 0L);

  // Columns of the factors per point (before any work, so that the plan can refuse).
  std::vector<Eigen::Index> mc(ng, 0), mo(ng, 0);
  std::vector<ObservabilityRuns> obs(ng, ObservabilityRuns::none);
  for (std::size_t j = 0; j < ng; ++j) {
    const PointInfo& p = info.points[j];
    const std::string what = "points/" + p.id;
    if (src == GramianSource::runs) {
      std::vector<std::pair<RunRole, bool>> roles;
      for (const auto& r : p.runs) roles.emplace_back(r.role, r.has_x);
      if (!pointHasGramianRuns(roles))
        throw InputError(what +
                         ": no impulse runs with states and adjoint/initial_state runs for --gramian runs");
      obs[j] = observabilityRunsOf(roles);
      Eigen::Index init_samples = -1;
      for (const auto& r : p.runs) {
        if (r.role == RunRole::impulse) mc[j] += r.samples;
        if (obs[j] == ObservabilityRuns::adjoint && r.role == RunRole::adjoint) mo[j] += r.samples;
        if (obs[j] == ObservabilityRuns::initial_state && r.role == RunRole::initial_state &&
            init_samples < 0)
          init_samples = r.samples;
      }
      if (obs[j] == ObservabilityRuns::initial_state) mo[j] = ny * init_samples;
    } else if (src == GramianSource::model) {
      if (!p.has_model) throw InputError(what + "/model: no stored operators for --gramian model");
      mc[j] = mo[j] = nx;  // at most n_x columns after the eigen-factorization
    } else {
      if (rg > std::min(nx, pairs[j]))
        throw InputError(what + ": identified-model Gramian order r_g = " + std::to_string(rg) +
                         " exceeds min(n_x, pairs) = " + std::to_string(std::min(nx, pairs[j])));
      mc[j] = mo[j] = rg;
    }
  }
  // Run factors wider than n_x are compressed to n_x columns while they stream (FactorSink), as in
  // memory, when the TSQR's ≈ 32 n_x² bytes fit: H_j is then n_x × n_x instead of m_c × m_o.
  const std::size_t tsqr_bytes = internal::exactPodBytes(nx) / 2;
  const std::size_t square = 8 * static_cast<std::size_t>(nx) * static_cast<std::size_t>(nx);
  const bool compress =
      src == GramianSource::runs &&
      (ooc.memory_limit > 0
           ? currentRssBytes() + tsqr_bytes + 3 * square + ooc.reserve_bytes <= ooc.memory_limit
           : tsqr_bytes <= ooc.exact_svd_bytes);
  const std::vector<Eigen::Index> mc_raw = mc, mo_raw = mo;
  if (compress)
    for (std::size_t j = 0; j < ng; ++j) {
      mc[j] = std::min(mc[j], nx);
      mo[j] = std::min(mo[j], nx);
    }
  const Eigen::Index mcmax = *std::max_element(mc.begin(), mc.end());
  const Eigen::Index momax = *std::max_element(mo.begin(), mo.end());
  // Working set: H and its factorization (≈ 3 m_c × m_o), L_c Ũ (n_x × n_z,max) and its SVD, the
  // stacked blocks and their SVD (≈ 3 n_x × n_z n_g), V, the models' W_j (n_x × Σ n_z per point);
  // per point L_oᵀV and K (m_o × Σ n_z), the projections W_jᵀX (2 N_j × Σ n_z); U0, U1, Y0; the
  // source's own: stored operators (≈ 6 n_x²), the POD for identified models, T_d for
  // initial-state runs. The row blocks reuse the chunk's budget (row_block_bytes).
  std::size_t planned = 8 * static_cast<std::size_t>(
                                3 * mcmax * momax + nx * (3 * nzmax + 3 * nzmax * G + sum_orders * (G + 1)) +
                                momax * 2 * sum_orders + npmax * 4 * sum_orders + N * 2 * (2 * nu + ny));
  bool exact_pod = false;
  if (src == GramianSource::model)
    planned += 48 * static_cast<std::size_t>(nx) * static_cast<std::size_t>(nx);
  if (src == GramianSource::runs)
    planned += 8 * static_cast<std::size_t>(nx * 16) + (compress ? tsqr_bytes : 0);
  if (src == GramianSource::identified) {
    exact_pod = internal::chooseExactPod(ooc, nx, currentRssBytes(), planned + ooc.reserve_bytes);
    planned += (exact_pod ? internal::exactPodBytes(nx)
                          : internal::iteratedPodBytes(nx, npmax, rg, ooc.oversampling)) +
               8 * static_cast<std::size_t>(npmax * 4 * rg + nx * 2 * rg);
  }
  OutOfCoreReport rep = internal::planReport(reader, ooc, planned, npmax);
  rep.gramian_source = toString(src);
  rep.gramian_reason = choice.reason;
  // Half the chunk's budget: a row-block pass holds the blocks of L_c and L_o and BLAS packing buffers
  // of the same order (measured: the whole budget overshot a 64 MiB limit by 4 MB).
  const std::size_t rb_bytes = ooc.row_block_bytes > 0 ? ooc.row_block_bytes : rep.chunk_bytes / 2;
  const Eigen::Index rb = std::clamp<Eigen::Index>(
      static_cast<Eigen::Index>(rb_bytes /
                                (8 * static_cast<std::size_t>(std::max<Eigen::Index>(mcmax + momax, 1)))),
      1, std::max<Eigen::Index>(nx, 1));
  rep.row_block_rows = rb;

  RomSweep sweep;
  sweep.orders = orders;
  const internal::StreamedPoints sp = internal::streamedPoints(reader, ooc, rep.chunk_columns, sweep.timings);
  const std::vector<SnapshotSet>& sets = sp.sets;
  StreamedOperatorOptions so;
  so.chunk_columns = rep.chunk_columns;

  FactorStore store(ooc.temp_dir, nx, rb);
  std::vector<PointData> pd(ng);
  long gramian_samples = 0, gramian_total = 0;
  {
    ScopedTimer t(sweep.timings, std::string("gramians_") + toString(src));
    for (std::size_t j = 0; j < ng; ++j) {
      const PointInfo& p = info.points[j];
      const std::string what = "points/" + p.id;
      PointData& d = pd[j];
      Warnings pw;
      // 1. The factors into the store (the in-memory sources, gramian/dataset_gramians.cc).
      if (src == GramianSource::runs) {
        const Eigen::VectorXd xbar = (p.trim && p.trim->x.size() == nx) ? p.trim->x : sp.blocks[j].xbar;
        const Eigen::VectorXd ybar = (p.trim && p.trim->y.size() == ny) ? p.trim->y : sets[j].trim.y;
        std::vector<const RunInfo*> imp, ob;
        std::vector<Trajectory> imp_meta, ob_meta;
        const RunRole orole =
            obs[j] == ObservabilityRuns::adjoint ? RunRole::adjoint : RunRole::initial_state;
        for (const auto& r : p.runs) {
          if (r.role == RunRole::impulse) {
            imp.push_back(&r);
            imp_meta.push_back(reader.readRun(r, false));
            gramian_total += r.samples;
          } else if (r.role == orole) {
            ob.push_back(&r);
            ob_meta.push_back(reader.readRun(r, false));
            if (orole == RunRole::adjoint) gramian_total += r.samples;
          }
        }
        GramianFactorPart c, o;
        FactorSink csink(store, nx, mc_raw[j], compress, nx);
        gramian_samples += streamImpulseFactor(reader, imp, imp_meta, xbar, gramian.impulse,
                                               what + " impulse runs", rep.chunk_columns, csink, c);
        d.Lc = csink.finish();
        FactorSink osink(store, nx, mo_raw[j], compress, nx);
        if (orole == RunRole::adjoint) {
          gramian_samples +=
              streamImpulseFactor(reader, ob, ob_meta, Eigen::VectorXd::Zero(nx), gramian.impulse,
                                  what + " adjoint runs", rep.chunk_columns, osink, o);
        } else {
          // L_o = T_d Ψᵀ (gramian/initial_state_gramian.h): directions d_l = (x_0 − x̄)/a_l from the
          // first sample of the first run of each channel, Ψᵀ from the outputs (no states needed).
          int np = 0;
          for (const auto& t : ob_meta) np = std::max(np, t.channel + 1);
          Eigen::MatrixXd T = Eigen::MatrixXd::Zero(nx, np);
          std::vector<bool> seen(np, false);
          for (std::size_t i = 0; i < ob.size(); ++i) {
            const Trajectory& t = ob_meta[i];
            if (t.channel < 0)
              throw InputError(what + "/runs/" + t.name +
                               ": initial_state run without a channel (direction index)");
            if (t.amplitude == 0.0)
              throw InputError(what + "/runs/" + t.name + ": initial_state run with amplitude 0");
            if (seen[t.channel]) continue;
            T.col(t.channel) = (reader.readSamples(*ob[i], 'x', 0, 1).col(0) - xbar) / t.amplitude;
            seen[t.channel] = true;
            ++gramian_samples;
          }
          for (Eigen::Index l = 0; l < np; ++l) {
            const double n = T.col(l).norm();
            if (std::abs(n - 1.0) > 1e-8)
              throw InputError(what + " initial-state runs: direction " + std::to_string(l) + " has norm " +
                               std::to_string(n) + ", expected 1");
          }
          std::vector<const Trajectory*> op;
          for (const auto& t : ob_meta) op.push_back(&t);
          o = observabilityFromInitialStateRuns(op, Eigen::MatrixXd::Identity(np, np), ybar,
                                                gramian.initial_state, what + " initial-state runs");
          const Eigen::MatrixXd& PsiT = o.L;  // p × n_y T
          for (Eigen::Index k = 0; k < PsiT.cols(); k += rep.chunk_columns) {
            const Eigen::Index cc = std::min(rep.chunk_columns, PsiT.cols() - k);
            osink.add(T * PsiT.middleCols(k, cc));
          }
        }
        d.Lo = osink.finish();
        mc[j] = d.Lc.cols;
        mo[j] = d.Lo.cols;
        pw.insert(pw.end(), c.warnings.begin(), c.warnings.end());
        pw.insert(pw.end(), o.warnings.begin(), o.warnings.end());
      } else {
        GramianFactors g;
        // One BLAS thread, as the in-memory fit computes every point's Gramians (parallelFor in
        // gramian/dataset_gramians.cc): the Bartels–Stewart solution of a Stein equation with ρ(A)
        // near 1 differs by ≈ 1e-10 between BLAS thread counts (measured on the typical section),
        // which the basis of a near-degenerate HSV pair amplifies.
        SerialBlas serial;
        if (src == GramianSource::model) {
          const LinearModel lm = reader.readModel(p);
          ModelGramianOptions mopt = gramian.model;
          mopt.discrete = info.dt > 0;
          g = gramianFactorsFromModel(lm.A, lm.B, lm.C, lm.R, mopt, what);
        } else {
          // Identified model on the POD of X0_j (gramian/model_gramian.h), exact or iterated.
          const StreamedSnapshotOperator X0(reader, {sp.blocks[j]}, so);
          internal::StreamedPod pod = internal::streamedPod(X0, rg, exact_pod, ooc);
          internal::recordPod(pod, exact_pod, rep, sweep.warnings, what, ooc);
          if (rg > pod.numerical_rank)
            throw InputError(what + ": identified-model Gramian order r_g = " + std::to_string(rg) +
                             " exceeds the numerical rank " + std::to_string(pod.numerical_rank) +
                             " of X0 (" + std::to_string(nx) + " x " + std::to_string(pairs[j]) + ")");
          Eigen::MatrixXd Z0t, Z1t;
          X0.applyTransposePairs(pod.U, Z0t, Z1t);  // Q_jᵀX0_j, Q_jᵀX1_j in one read
          rep.samples_read += X0.samplesRead();
          g = gramianFactorsFromProjectedData(Z0t.transpose(), Z1t.transpose(), sets[j], go, what);
          g.Lc = pod.U * g.Lc;  // lift by the POD basis
          g.Lo = pod.U * g.Lo;
        }
        pw = g.warnings;
        mc[j] = g.Lc.cols();
        mo[j] = g.Lo.cols();
        d.Lc = store.allocate(mc[j]);
        d.Lo = store.allocate(mo[j]);
        store.writeColumns(d.Lc, 0, g.Lc);
        store.writeColumns(d.Lo, 0, g.Lo);
      }
      // 2. H_j = Σ_b L_c,bᵀ L_o,b (Algorithm 1 line 4) and its SVD, once for all orders.
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(mc[j], mo[j]);
      forEachRowBlock(store, nx, d.Lc, &d.Lo, rep.factor_passes,
                      [&](Eigen::Index, Eigen::Index, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
                        H.noalias() += A.transpose() * B;
                      });
      Eigen::MatrixXd U;
      {
        const LeadingSvd f(H);
        H.resize(0, 0);
        d.s = f.singularValues();
        f.vectors(std::min<Eigen::Index>(nzmax, d.s.size()), &U, nullptr);
      }
      const double tol = static_cast<double>(std::max(mc[j], mo[j])) *
                         std::numeric_limits<double>::epsilon() * (d.s.size() ? d.s(0) : 0.0);
      while (d.rank < d.s.size() && d.s(d.rank) > tol) ++d.rank;
      if (src == GramianSource::runs) appendHsvWarnings(d.s, nx, gramian.impulse.check, what, pw);
      for (const auto& w : pw) sweep.warnings.push_back({w.code, p.id + ": " + w.message});
      // 3. L_c Ũ (n_x × n_z,max, line 5) by row blocks, kept in the store.
      d.M = store.allocate(U.cols());
      Eigen::MatrixXd Mb(nx, U.cols());
      forEachRowBlock(store, nx, d.Lc, nullptr, rep.factor_passes,
                      [&](Eigen::Index r0, Eigen::Index nr, const Eigen::MatrixXd& A,
                          const Eigen::MatrixXd&) { Mb.middleRows(r0, nr).noalias() = A * U; });
      store.writeColumns(d.M, 0, Mb);
    }
  }
  rep.gramian_run_passes = gramian_total > 0 ? gramian_samples / gramian_total : 0;

  const Grid grid = internal::gridOf(reader);
  RomData names;
  names.grid = grid;
  // Per order: V (lines 1–11) from the stored L_c Ũ; K_j = Q R⁻ᵀ (lines 12–18) from L_oᵀV.
  std::vector<Eigen::MatrixXd> Vs;
  std::vector<Eigen::VectorXd> basis_sv;
  std::vector<Warnings> order_warnings(orders.size());
  {
    ScopedTimer t(sweep.timings, "projection");
    std::vector<Eigen::MatrixXd> M(ng);
    for (std::size_t i = 0; i < orders.size(); ++i) {
      const int nz = orders[i];
      Eigen::MatrixXd Qbar(nx, nz * G);
      for (std::size_t j = 0; j < ng; ++j) {
        const PointData& d = pd[j];
        if (nz > d.rank)
          throw InputError("bmd: order n_z = " + std::to_string(nz) + " exceeds the rank " +
                           std::to_string(d.rank) + " of H = L_cᵀL_o at point " + std::to_string(j) + " (" +
                           std::to_string(d.s.size()) + " Hankel singular values)");
        const Eigen::MatrixXd Mj = store.readAll(d.M);
        Eigen::MatrixXd blk = exactSvd(Mj.leftCols(nz), internal::leadingSvdOptions(nz)).U;
        if (options.hsv_weighting) blk = blk * d.s.head(nz).asDiagonal();
        Qbar.middleCols(static_cast<Eigen::Index>(j) * nz, nz) = blk;
      }
      auto svd = exactSvd(Qbar, internal::leadingSvdOptions(nz));
      internal::fixColumnSigns(svd.U);
      Vs.push_back(std::move(svd.U));
      basis_sv.push_back(std::move(svd.S));
    }
  }
  Eigen::MatrixXd Vall(nx, sum_orders);
  {
    Eigen::Index c = 0;
    for (const auto& V : Vs) {
      Vall.middleCols(c, V.cols()) = V;
      c += V.cols();
    }
  }
  std::vector<RomFit> fits(orders.size());
  for (std::size_t i = 0; i < orders.size(); ++i) {
    RomFit& fit = fits[i];
    fit.result.method = fit.model.method = "bmd";
    fit.result.order = orders[i];
    fit.result.algebraic = options.algebraic;
    fit.result.basis_singular_values = basis_sv[i];
    fit.model.grid = grid;
    fit.model.V = Vs[i];
    fit.model.points.resize(ng);
    for (const auto& d : pd) fit.result.point_singular_values.push_back(d.s);
  }
  // Per order and point: W_jᵀX0_j, W_jᵀX1_j (the regression's data) and ‖W_jᵀV − I‖_max.
  std::vector<std::vector<Eigen::MatrixXd>> WX0(orders.size(), std::vector<Eigen::MatrixXd>(ng)), WX1 = WX0;
  std::vector<std::vector<double>> biorth(orders.size(), std::vector<double>(ng));
  for (std::size_t j = 0; j < ng; ++j) {
    PointData& d = pd[j];
    Eigen::MatrixXd LoTV = Eigen::MatrixXd::Zero(mo[j], sum_orders);
    forEachRowBlock(store, nx, d.Lo, nullptr, rep.factor_passes,
                    [&](Eigen::Index r0, Eigen::Index nr, const Eigen::MatrixXd& A, const Eigen::MatrixXd&) {
                      LoTV.noalias() += A.transpose() * Vall.middleRows(r0, nr);
                    });
    Eigen::MatrixXd K(mo[j], sum_orders);
    Eigen::Index c = 0;
    for (std::size_t i = 0; i < orders.size(); ++i) {
      const int nz = orders[i];
      K.middleCols(c, nz) =
          internal::bmdTestSpaceCoefficients(LoTV.middleCols(c, nz), j, options, fits[i].result.warnings);
      c += nz;
    }
    Eigen::MatrixXd W(nx, sum_orders);  // [W_j of every order] = L_o K
    forEachRowBlock(store, nx, d.Lo, nullptr, rep.factor_passes,
                    [&](Eigen::Index r0, Eigen::Index nr, const Eigen::MatrixXd& A, const Eigen::MatrixXd&) {
                      W.middleRows(r0, nr).noalias() = A * K;
                    });
    // W_jᵀX0_j, W_jᵀX1_j of every order in one read of the training runs.
    const StreamedSnapshotOperator X0(reader, {sp.blocks[j]}, so);
    Eigen::MatrixXd P0, P1;
    X0.applyTransposePairs(W, P0, P1);
    rep.samples_read += X0.samplesRead();
    c = 0;
    for (std::size_t i = 0; i < orders.size(); ++i) {
      const int nz = orders[i];
      const auto Wj = W.middleCols(c, nz);
      biorth[i][j] = (Wj.transpose() * Vs[i] - Eigen::MatrixXd::Identity(nz, nz)).cwiseAbs().maxCoeff();
      LocalModel& lm = fits[i].model.points[j];
      lm.W = Wj;
      lm.zbar = Wj.transpose() * sp.blocks[j].xbar;  // z̄_j = W_jᵀ x̄_j (seed 003 eq. (19))
      WX0[i][j] = P0.middleCols(c, nz).transpose();
      WX1[i][j] = P1.middleCols(c, nz).transpose();
      c += nz;
    }
  }
  for (std::size_t i = 0; i < orders.size(); ++i) {
    RomFit& fit = fits[i];
    RomResult& res = fit.result;
    ScopedTimer t(res.timings, "regression");
    internal::forEachPoint(
        ng,
        [&](std::size_t j, RomResult& part) {
          LocalModel& prev = fit.model.points[j];
          LocalModel lm =
              internal::regressLocalModel(WX0[i][j], WX1[i][j], sets[j], options.algebraic,
                                          options.regression_rtol, internal::pointName(names, j), part);
          lm.zbar = std::move(prev.zbar);
          lm.W = std::move(prev.W);
          lm.hsv = pd[j].s;
          lm.diagnostics["biorthogonality_error"] = biorth[i][j];
          prev = std::move(lm);
        },
        res);
    fit.model.warnings = res.warnings;
    sweep.fits.push_back(std::move(fit));
  }
  rep.passes = N > 0 ? rep.samples_read / N : 0;
  rep.peak_rss_bytes = peakRssBytes();
  if (report) *report = std::move(rep);
  return sweep;
}

}  // namespace snaprom
