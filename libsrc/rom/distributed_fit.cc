// Distributed IOROM and BMD (rom/distributed_fit.h).
#include "rom/distributed_fit.h"

#include <Eigen/QR>
#include <algorithm>
#include <functional>
#include <limits>
#include <new>
#include <sstream>

#include "core/threading.h"
#include "gramian/detail/dense_numerics.h"
#include "gramian/impulse_gramian.h"
#include "io/dataset_file.h"
#include "io/dataset_reader.h"

namespace snaprom {

namespace internal {
// rom/iorom_out_of_core.cc: one order's IOROM from the projected data.
RomFit ioromFromProjections(const Grid& grid, const std::vector<SnapshotSet>& sets,
                            const std::vector<Eigen::Index>& offsets, const Eigen::MatrixXd& Q,
                            const Eigen::MatrixXd& Z0, const Eigen::MatrixXd& Z1,
                            const Eigen::VectorXd& basis_sv, const IoromOptions& o, int nz);
}  // namespace internal

std::string DistributedReport::summary() const {
  std::ostringstream os;
  os << ranks << " rank" << (ranks == 1 ? "" : "s") << ", rows [" << row_first << ", "
     << row_first + row_count << ") of n_x = " << nx << " on this rank, " << reductions << " collectives, "
     << static_cast<long>(reduced_doubles) << " doubles reduced";
  return os.str();
}

namespace {

// Runs f on every rank; any exception becomes the same CollectiveError everywhere.
void collective(const Communicator& comm, const std::function<void()>& f) {
  std::string err;
  try {
    f();
  } catch (const std::bad_alloc&) {
    err = "out of memory";
  } catch (const std::exception& e) {
    err = e.what();
  }
  const std::string agreed = comm.agree(err);
  if (!agreed.empty()) throw CollectiveError(agreed);
}

// The collectives of one fit, counted for the report.
struct Exchange {
  const Communicator& comm;
  DistributedReport& rep;
  void sum(Eigen::Ref<Eigen::MatrixXd> A) {
    ++rep.reductions;
    rep.reduced_doubles += static_cast<double>(A.size());
    comm.allreduceSum(A);
  }
  // Several small matrices in one reduction (one message instead of one per matrix).
  void sum(std::vector<Eigen::MatrixXd>& parts) {
    Eigen::Index n = 0;
    for (const auto& p : parts) n += p.size();
    Eigen::MatrixXd buf(n, 1);
    Eigen::Index c = 0;
    for (const auto& p : parts) {
      buf.middleRows(c, p.size()) = Eigen::Map<const Eigen::VectorXd>(p.data(), p.size());
      c += p.size();
    }
    sum(buf);
    c = 0;
    for (auto& p : parts) {
      p = Eigen::Map<const Eigen::MatrixXd>(buf.data() + c, p.rows(), p.cols());
      c += p.size();
    }
  }
  Eigen::MatrixXd gather(const Eigen::Ref<const Eigen::MatrixXd>& A) {
    ++rep.reductions;
    rep.reduced_doubles += static_cast<double>(A.size());
    return comm.gatherRows(A, 0);
  }
};

// This rank's part of the data set: every run's state rows [first, first + count), all inputs,
// outputs and trims (small), and the snapshot sets built from them.
struct LocalRows {
  RowBlock rows;
  Eigen::Index nx = 0;
  Dataset dataset;
  RomData data;
};

LocalRows readLocalRows(const Communicator& comm, const std::string& file, const DistributedFitOptions& dist,
                        bool gramian_runs) {
  LocalRows L;
  collective(comm, [&] {
    const DatasetReader reader(file);
    L.nx = reader.info().nx;
    if (L.nx == 0)
      throw InputError(file +
                       ": the runs have no states (n_x = 0); a distributed fit splits the states over "
                       "the ranks");
    if (comm.size() > L.nx)
      throw InputError("distributed fit: " + std::to_string(comm.size()) +
                       " ranks for n_x = " + std::to_string(L.nx) + " states in " + file +
                       ": every rank needs at least one state row (mpirun -np N with N <= n_x)");
    L.rows = evenRowBlock(L.nx, comm.rank(), comm.size());
    ReadOptions ro;
    ro.states = false;
    ro.models = false;
    ro.sweeps = false;
    L.dataset = readDataset(file, ro);
    for (auto& p : L.dataset.points) {
      for (auto& t : p.runs) {
        const RunInfo& info = reader.run(p.id, t.name);
        const bool wanted = t.role == dist.role ||
                            (gramian_runs && (t.role == RunRole::impulse || t.role == RunRole::adjoint));
        if (info.has_x && wanted) t.x = reader.readStateRows(info, L.rows.first, L.rows.count);
      }
      if (p.trim && p.trim->x.size() == L.nx)
        p.trim->x = p.trim->x.segment(L.rows.first, L.rows.count).eval();
    }
    L.data = RomData::fromDataset(L.dataset, dist.snapshot, dist.role);
    L.data.validate();
  });
  return L;
}

DistributedReport startReport(const Communicator& comm, const LocalRows& L) {
  DistributedReport rep;
  rep.ranks = comm.size();
  rep.nx = L.nx;
  rep.row_first = L.rows.first;
  rep.row_count = L.rows.count;
  return rep;
}

// Local rows of the stacked snapshot matrices of every point: [X0_1 … X0_ng], [X1_1 … X1_ng] and the
// trims [x̄_1 … x̄_ng].
struct Stacked {
  Eigen::MatrixXd X0, X1, xbar;
  std::vector<Eigen::Index> offsets{0};
};
Stacked stack(const RomData& data) {
  Stacked s;
  for (const auto& p : data.points) s.offsets.push_back(s.offsets.back() + p.pairs());
  const Eigen::Index n = data.nx(), N = s.offsets.back();
  s.X0.resize(n, N);
  s.X1.resize(n, N);
  s.xbar.resize(n, static_cast<Eigen::Index>(data.points.size()));
  for (std::size_t j = 0; j < data.points.size(); ++j) {
    s.X0.middleCols(s.offsets[j], data.points[j].pairs()) = data.points[j].X0;
    s.X1.middleCols(s.offsets[j], data.points[j].pairs()) = data.points[j].X1;
    s.xbar.col(static_cast<Eigen::Index>(j)) = data.points[j].trim.x;
  }
  return s;
}

}  // namespace

namespace internal {

TallSvd tallSvd(const Communicator& comm, const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index k,
                DistributedReport* report) {
  DistributedReport scratch;
  Exchange ex{comm, report ? *report : scratch};
  const Eigen::Index n = A.rows(), N = A.cols(), m = std::min(n, N);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd R = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  Eigen::MatrixXd mine(1, 1);
  mine(0, 0) = static_cast<double>(m);
  const Eigen::MatrixXd counts = comm.allgatherRows(mine);
  ++ex.rep.reductions;
  const Eigen::MatrixXd Rs = ex.gather(R);  // Σ m_p × N, on rank 0
  Eigen::MatrixXd B, S;
  collective(comm, [&] {
    if (comm.rank() != 0) return;
    const Eigen::Index M = Rs.rows(), m2 = std::min(M, N);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr2(Rs);
    const Eigen::MatrixXd R2 = qr2.matrixQR().topRows(m2).triangularView<Eigen::Upper>();
    const Eigen::MatrixXd Q2 = qr2.householderQ() * Eigen::MatrixXd::Identity(M, m2);
    auto svd = exactSvd(R2, leadingSvdOptions(std::min(k, m2)));
    B = Q2 * svd.U.leftCols(std::min(k, m2));
    S = svd.S;
  });
  comm.broadcast(B, 0);
  comm.broadcast(S, 0);
  ex.rep.reductions += 2;
  ex.rep.reduced_doubles += static_cast<double>(B.size() + S.size());
  Eigen::Index offset = 0;
  for (int p = 0; p < comm.rank(); ++p) offset += static_cast<Eigen::Index>(counts(p, 0));
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, B.cols());
  P.topRows(m) = B.middleRows(offset, m);
  TallSvd out;
  out.U = qr.householderQ() * P;
  out.S = Eigen::Map<const Eigen::VectorXd>(S.data(), S.size());
  return out;
}

}  // namespace internal

RomSweep fitIoromDistributed(const Communicator& comm, const std::string& dataset_file,
                             const IoromOptions& options, const std::vector<int>& orders,
                             const DistributedFitOptions& dist, DistributedReport* report) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  collective(comm, [&] {
    options.validate();
    internal::checkOrders(orders);
    if (options.basis != IoromBasis::stacked)
      throw OptionError("basis", toString(options.basis),
                        "the distributed IOROM supports the stacked basis only");
  });
  const LocalRows L = readLocalRows(comm, dataset_file, dist, false);
  DistributedReport rep = startReport(comm, L);
  Exchange ex{comm, rep};
  RomSweep sweep;
  sweep.orders = orders;
  const Stacked st = stack(L.data);
  const Eigen::Index N = st.offsets.back();
  const int rmax = *std::max_element(orders.begin(), orders.end());
  internal::TallSvd pod;
  {
    ScopedTimer t(sweep.timings, "pod_basis");
    pod = internal::tallSvd(comm, st.X0, std::min<Eigen::Index>(rmax, std::min(L.nx, N)), &rep);
  }
  const Eigen::VectorXd& s = pod.S;
  const double tol = static_cast<double>(std::max(N, L.nx)) * std::numeric_limits<double>::epsilon() *
                     (s.size() ? s(0) : 0.0);
  int numerical_rank = 0;
  while (numerical_rank < s.size() && s(numerical_rank) > tol) ++numerical_rank;
  if (rmax > numerical_rank)
    throw CollectiveError("iorom: order n_z = " + std::to_string(rmax) + " exceeds the numerical rank " +
                          std::to_string(numerical_rank) +
                          " of the stacked snapshot matrix X0 (n_x = " + std::to_string(L.nx) + ")");
  Eigen::MatrixXd Z0, Z1, zbar;
  {
    ScopedTimer t(sweep.timings, "projection");
    // QᵀX0, QᵀX1 and Qᵀx̄_j of every point in one reduction.
    std::vector<Eigen::MatrixXd> parts{pod.U.transpose() * st.X0, pod.U.transpose() * st.X1,
                                       pod.U.transpose() * st.xbar};
    ex.sum(parts);
    Z0 = std::move(parts[0]);
    Z1 = std::move(parts[1]);
    zbar = std::move(parts[2]);
  }
  const Eigen::MatrixXd V = ex.gather(pod.U);       // rank 0: n_x × k
  const Eigen::MatrixXd xbar = ex.gather(st.xbar);  // rank 0: the full-order trims, n_x × n_g
  collective(comm, [&] {
    for (int nz : orders) {
      RomFit f = internal::ioromFromProjections(L.data.grid, L.data.points, st.offsets, pod.U, Z0, Z1, s,
                                                options, nz);
      for (std::size_t j = 0; j < f.model.points.size(); ++j) {
        f.model.points[j].zbar = zbar.block(0, static_cast<Eigen::Index>(j), nz, 1);
        if (comm.rank() == 0) f.model.points[j].xbar = xbar.col(static_cast<Eigen::Index>(j));
      }
      if (comm.rank() == 0) f.model.V = V.leftCols(nz);
      sweep.fits.push_back(std::move(f));
    }
  });
  if (report) *report = std::move(rep);
  return sweep;
}

RomSweep fitBmdDistributed(const Communicator& comm, const std::string& dataset_file,
                           const BmdOptions& options, const DatasetGramianOptions& gramian,
                           const std::vector<int>& orders, const DistributedFitOptions& dist,
                           DistributedReport* report) {
  const SerialBlas serial_blas;
  collective(comm, [&] {
    options.validate();
    gramian.validate();
    internal::checkOrders(orders);
    if (gramian.source != GramianSource::automatic && gramian.source != GramianSource::runs)
      throw OptionError("gramian", toString(gramian.source),
                        "the distributed BMD supports the runs source (impulse + adjoint runs) only so far");
  });
  const LocalRows L = readLocalRows(comm, dataset_file, dist, true);
  DistributedReport rep = startReport(comm, L);
  Exchange ex{comm, rep};
  const RomData& data = L.data;
  const std::size_t ng = data.points.size();
  // The runs source with adjoint runs at every point (the same on every rank: the file's structure).
  for (const auto& p : L.dataset.points) {
    std::vector<std::pair<RunRole, bool>> roles;
    for (const auto& r : p.runs) roles.emplace_back(r.role, r.hasStates());
    const bool runs = pointHasGramianRuns(roles);
    if (!runs || observabilityRunsOf(roles) != ObservabilityRuns::adjoint)
      throw CollectiveError(
          "bmd: the distributed fit needs impulse and adjoint runs with states at every point "
          "(Gramian source runs; points/" +
          p.id + " has " + (runs ? "initial-state" : "no such") +
          " runs); identified, model and initial-state Gramians are not distributed yet");
  }
  rep.gramian_source = "runs";
  rep.gramian_reason = "impulse and adjoint runs at every point (distributed fit)";
  RomSweep sweep;
  sweep.orders = orders;
  const int nzmax = *std::max_element(orders.begin(), orders.end());
  // Gramian factors, this rank's rows (seed 003 eq. (14)-(15); column scales from the runs' metadata).
  std::vector<Eigen::MatrixXd> Lc(ng), Lo(ng), H(ng);
  collective(comm, [&] {
    ScopedTimer t(sweep.timings, "gramian_factors");
    for (std::size_t j = 0; j < ng; ++j) {
      const GridPoint& p = L.dataset.points[j];
      const SnapshotSet& s = data.points[j];
      const std::string what = "points/" + p.id;
      const Eigen::VectorXd xbar = (p.trim && p.trim->x.size() == s.nx()) ? p.trim->x : s.trim.x;
      Lc[j] = factorFromImpulseRuns(p.runsWithRole(RunRole::impulse), xbar, gramian.impulse,
                                    what + " impulse runs")
                  .L;
      Lo[j] = factorFromImpulseRuns(p.runsWithRole(RunRole::adjoint), Eigen::VectorXd::Zero(xbar.size()),
                                    gramian.impulse, what + " adjoint runs")
                  .L;
      H[j] = Lc[j].transpose() * Lo[j];
    }
  });
  {
    ScopedTimer t(sweep.timings, "hankel_svd");
    ex.sum(H);  // H_j = L_cᵀ L_o (Algorithm 1 line 4)
  }
  std::vector<Eigen::MatrixXd> Uh(ng);
  std::vector<Eigen::VectorXd> hsv(ng);
  std::vector<int> hrank(ng);
  collective(comm, [&] {
    for (std::size_t j = 0; j < ng; ++j) {
      auto svd = exactSvd(H[j], internal::leadingSvdOptions(
                                    std::min<Eigen::Index>(nzmax, std::min(H[j].rows(), H[j].cols()))));
      Uh[j] = std::move(svd.U);
      hsv[j] = std::move(svd.S);
      // The in-memory rank rule on the compressed factors (at most n_x columns each).
      const Eigen::Index mc = std::min(Lc[j].cols(), L.nx), mo = std::min(Lo[j].cols(), L.nx);
      const double tol = static_cast<double>(std::max(mc, mo)) * std::numeric_limits<double>::epsilon() *
                         (hsv[j].size() ? hsv[j](0) : 0.0);
      int r = 0;
      while (r < hsv[j].size() && hsv[j](r) > tol) ++r;
      hrank[j] = r;
    }
  });
  Eigen::MatrixXd xbar_local(L.rows.count, static_cast<Eigen::Index>(ng));
  for (std::size_t j = 0; j < ng; ++j) xbar_local.col(static_cast<Eigen::Index>(j)) = data.points[j].trim.x;
  const Eigen::MatrixXd xbar = ex.gather(xbar_local);  // rank 0: the full-order trims
  for (int nz : orders) {
    RomFit fit;
    RomResult& res = fit.result;
    res.method = "bmd";
    res.order = nz;
    res.algebraic = options.algebraic;
    for (std::size_t j = 0; j < ng; ++j)
      if (nz > hrank[j])
        throw CollectiveError("bmd: order n_z = " + std::to_string(nz) + " exceeds the rank " +
                              std::to_string(hrank[j]) + " of H = L_cᵀL_o at point " + std::to_string(j) +
                              " (" + std::to_string(hsv[j].size()) + " Hankel singular values)");
    Eigen::MatrixXd Vloc, Vfull;
    std::vector<Eigen::MatrixXd> Wloc(ng), proj;
    {
      ScopedTimer t(res.timings, "projection");
      // Lines 1–9: per-point bases sv(L_c Ũ_j), stacked; lines 10–11: V = sv(Q̄).
      Eigen::MatrixXd Qbar(L.rows.count, nz * static_cast<Eigen::Index>(ng));
      for (std::size_t j = 0; j < ng; ++j) {
        Eigen::MatrixXd blk = internal::tallSvd(comm, Lc[j] * Uh[j].leftCols(nz), nz, &rep).U;
        if (options.hsv_weighting) blk = blk * hsv[j].head(nz).asDiagonal();
        Qbar.middleCols(static_cast<Eigen::Index>(j) * nz, nz) = blk;
      }
      internal::TallSvd vs = internal::tallSvd(comm, Qbar, nz, &rep);
      Vloc = std::move(vs.U);
      res.basis_singular_values = vs.S;
      // Lines 12–18: W_j = L_o K_j with K_j from the QR of L_oᵀV (one reduction for every point).
      std::vector<Eigen::MatrixXd> LoTV(ng);
      for (std::size_t j = 0; j < ng; ++j) LoTV[j] = Lo[j].transpose() * Vloc;
      ex.sum(LoTV);
      collective(comm, [&] {
        for (std::size_t j = 0; j < ng; ++j)
          Wloc[j] = Lo[j] * internal::bmdTestSpaceCoefficients(LoTV[j], j, options, res.warnings);
      });
      // W_jᵀX0_j, W_jᵀX1_j, W_jᵀx̄_j and W_jᵀV (biorthogonality) in one reduction.
      for (std::size_t j = 0; j < ng; ++j) {
        const SnapshotSet& s = data.points[j];
        const Eigen::Index trim_cols = 1;
        Eigen::MatrixXd all(L.rows.count, s.X0.cols() + s.X1.cols() + trim_cols + nz);
        all << s.X0, s.X1, s.trim.x, Vloc;
        proj.push_back(Wloc[j].transpose() * all);
      }
      ex.sum(proj);
      Vfull = ex.gather(Vloc);
    }
    res.point_singular_values = hsv;
    ScopedTimer t(res.timings, "regression");
    LpvModel& m = fit.model;
    m.method = "bmd";
    m.grid = data.grid;
    m.V = comm.rank() == 0 ? Vfull : Vloc;
    m.points.resize(ng);
    std::vector<Eigen::MatrixXd> Wfull(ng);
    for (std::size_t j = 0; j < ng; ++j) Wfull[j] = ex.gather(Wloc[j]);
    collective(comm, [&] {
      internal::forEachPoint(
          ng,
          [&](std::size_t j, RomResult& part) {
            const SnapshotSet& s = data.points[j];
            const Eigen::Index n0 = s.X0.cols(), n1 = s.X1.cols();
            const Eigen::MatrixXd& P = proj[j];
            LocalModel lm =
                internal::regressLocalModel(P.leftCols(n0), P.middleCols(n0, n1), s, options.algebraic,
                                            options.regression_rtol, internal::pointName(data, j), part);
            lm.zbar = P.col(n0 + n1);  // z̄_j = W_jᵀ x̄_j (seed 003 eq. (19))
            lm.W = comm.rank() == 0 ? Wfull[j] : Wloc[j];
            if (comm.rank() == 0) lm.xbar = xbar.col(static_cast<Eigen::Index>(j));
            lm.hsv = hsv[j];
            lm.diagnostics["biorthogonality_error"] =
                (P.rightCols(nz) - Eigen::MatrixXd::Identity(nz, nz)).cwiseAbs().maxCoeff();
            m.points[j] = std::move(lm);
          },
          res);
    });
    m.warnings = res.warnings;
    sweep.fits.push_back(std::move(fit));
  }
  if (report) *report = std::move(rep);
  return sweep;
}

}  // namespace snaprom
