// Out-of-core IOROM and BMD (rom/out_of_core.h; issues 8, 13, 20): a random stable order-8 LTI
// system with algebraic terms lifted into n_x = 300 by an orthonormal T, at 3 grid points, with
// two training runs, impulse runs (x_0 = x̄ + T R e_i a, docs/design.md §4.1), adjoint runs (p_0 = T Cᵀe_j,
// p_{k+1} = T Aᵀ Tᵀ p_k), initial-state runs along T e_l and the stored lifted operators, written to
// a dataset file. Two independent references:
//   * the exact system: with the file's trims and n_z = 8 = rank, every fit (in memory, out of core
//     by each POD route and each Gramian source) must reproduce its Markov parameters C A^k [B R] and
//     [D P] (invariant under the reduced basis);
//   * the in-memory fits (their own exact SVDs / Hankel factors): at n_z < 8 the out-of-core fits
//     must give the same models (basis-invariant quantities: Markov parameters H F^k [G L], [D P],
//     V z̄_j, the projector V W_jᵀ or V Vᵀ on a probe, the HSVs).
#include "rom/out_of_core.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"
#include "io/dataset_file.h"
#include "io/memory_usage.h"
#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Seeded N(0, 1) matrices (linalg/gaussian_sketch.h); `g` supplies a fresh seed per call.
Eigen::MatrixXd randn(Eigen::Index r, Eigen::Index c, std::mt19937_64& g) {
  return gaussianMatrix(r, c, g());
}

constexpr int kNx = 300, kN = 8, kNu = 2, kNy = 3;

// Round-off of the two routes (exact SVD vs randomized sketch, chunked vs one-block products)
// through regressions with condition numbers ≲ 1e3 stays ≲ 1e-12; 1e-10 is the bound.
constexpr double kAgree = 1e-10;

struct System {
  Eigen::MatrixXd A, B, R, C, D, P;
};

// Which runs the file gets besides the training runs.
struct Runs {
  bool impulse = true, adjoint = true, initial_state = true, model = true;
};

struct Fixture {
  test::TempDir tmp;
  std::string path = (tmp / "lifted.h5").string();
  SnapshotOptions so;
  std::vector<System> systems;
  explicit Fixture(Runs extra = {}, bool file_trims = false) {
    std::mt19937_64 g(test::testSeed(808));
    const Eigen::MatrixXd T = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(kNx, kN, g)).householderQ() *
                              Eigen::MatrixXd::Identity(kNx, kN);
    Dataset d;
    d.dt = 0.01;
    d.parameter_names = {"V"};
    for (int j = 0; j < 3; ++j) {
      Eigen::MatrixXd A = randn(kN, kN, g);
      A *= (0.8 + 0.05 * j) / internal::spectralRadius(A);
      const Eigen::MatrixXd B = randn(kN, kNu, g), R = randn(kN, kNu, g), C = randn(kNy, kN, g),
                            D = randn(kNy, kNu, g), P = randn(kNy, kNu, g);
      const Eigen::VectorXd xbar = randn(kNx, 1, g), ubar = randn(kNu, 1, g), ybar = randn(kNy, 1, g);
      GridPoint p;
      p.id = "P" + std::to_string(j);
      p.rho = Eigen::VectorXd::Constant(1, 20.0 + 10.0 * j);
      p.trim = Trim{xbar, ubar, ybar};
      systems.push_back({A, B, R, C, D, P});
      const Eigen::Index nt = 200;  // ρ(A) ≤ 0.9: 0.9^200 ≈ 7e-10, the runs have decayed
      for (int i = 0; i < kNu && extra.impulse; ++i) {
        const double a = 0.5 + i;
        Trajectory t;
        t.name = "impulse_" + std::to_string(i);
        t.role = RunRole::impulse;
        t.channel = i;
        t.amplitude = a;
        t.u = ubar.replicate(1, nt);
        t.u(i, 0) += a;
        t.y = ybar.replicate(1, nt);
        t.x.resize(kNx, nt);
        Eigen::VectorXd xi = R.col(i) * a;
        for (Eigen::Index k = 0; k < nt; ++k) {
          t.x.col(k) = xbar + T * xi;
          xi = A * xi + (k == 0 ? Eigen::VectorXd(B.col(i) * a) : Eigen::VectorXd::Zero(kN));
        }
        p.runs.push_back(std::move(t));
      }
      for (int i = 0; i < kNy && extra.adjoint; ++i) {
        Trajectory t;
        t.name = "adjoint_" + std::to_string(i);
        t.role = RunRole::adjoint;
        t.channel = i;
        t.amplitude = 1.0;
        t.x.resize(kNx, nt);
        Eigen::VectorXd pi = C.row(i).transpose();
        for (Eigen::Index k = 0; k < nt; ++k) {
          t.x.col(k) = T * pi;
          pi = A.transpose() * pi;
        }
        t.u = Eigen::MatrixXd::Zero(kNu, nt);
        t.y = Eigen::MatrixXd::Zero(kNy, nt);
        p.runs.push_back(std::move(t));
      }
      for (int l = 0; l < kN && extra.initial_state; ++l) {
        const double c = 2.0;
        Trajectory t;
        t.name = "initial_" + std::to_string(l);
        t.role = RunRole::initial_state;
        t.channel = l;
        t.amplitude = c;
        t.x.resize(kNx, nt);
        t.y.resize(kNy, nt);
        t.u = ubar.replicate(1, nt);
        Eigen::VectorXd xi = Eigen::VectorXd::Unit(kN, l) * c;
        for (Eigen::Index k = 0; k < nt; ++k) {
          t.x.col(k) = xbar + T * xi;
          t.y.col(k) = ybar + C * xi;
          xi = A * xi;
        }
        p.runs.push_back(std::move(t));
      }
      if (extra.model) {
        LinearModel m;
        m.A = T * A * T.transpose();
        m.B = T * B;
        m.R = T * R;
        m.C = C * T.transpose();
        m.D = D;
        m.P = P;
        m.dt = d.dt;
        p.model = m;
      }
      for (int r = 0; r < 2; ++r) {
        const Eigen::Index n = 120 + 23 * r + 5 * j;
        const Eigen::MatrixXd u = randn(kNu, n + 1, g).colwise() + ubar;
        Trajectory t;
        t.name = "train" + std::to_string(r);
        t.x.resize(kNx, n);
        t.u = u.leftCols(n);
        t.y.resize(kNy, n);
        Eigen::VectorXd xi = randn(kN, 1, g);
        for (Eigen::Index k = 0; k < n; ++k) {
          const Eigen::VectorXd uk = u.col(k) - ubar, uk1 = u.col(k + 1) - ubar;
          t.x.col(k) = xbar + T * xi;
          t.y.col(k) = ybar + C * xi + D * uk + P * uk1;
          xi = A * xi + B * uk + R * uk1;
        }
        p.runs.push_back(std::move(t));
      }
      d.points.push_back(std::move(p));
    }
    writeDataset(d, path);
    // The seed authors' conventions (state mean, output first sample) exercise every trim path; the
    // file's trims make n_z = 8 exact.
    so.state_trim = file_trims ? TrimSource::file : TrimSource::mean;
    so.input_trim = TrimSource::file;
    so.output_trim = file_trims ? TrimSource::file : TrimSource::first;
  }
  RomData inMemory() const { return RomData::fromDataset(readDataset(path), so); }
  Dataset dataset() const { return readDataset(path); }
  OutOfCoreOptions ooc(Eigen::Index chunk = 37) const {
    OutOfCoreOptions o;
    o.snapshot = so;
    o.chunk_columns = chunk;
    o.temp_dir = tmp.path().string();
    o.row_block_bytes = 8 * 13 * 2000;  // ≈ 13-row blocks of the factors: many blocks, uneven last one
    return o;
  }
};

// In-memory BMD with the dataset's Gramians from `source` (gramian/dataset_gramians.h).
RomSweep inMemoryBmd(const Fixture& f, GramianSource source, const BmdOptions& o,
                     const std::vector<int>& orders, std::string* used = nullptr) {
  const Dataset ds = f.dataset();
  const RomData data = RomData::fromDataset(ds, f.so);
  DatasetGramianOptions go;
  go.source = source;
  go.identified.order = kN;
  const DatasetGramians g = gramiansForDataset(ds, data.points, go);
  if (used) *used = toString(g.used);
  return fitBmdSweep(data, g.points, o, orders);
}

DatasetGramianOptions oocGramians(GramianSource source) {
  DatasetGramianOptions go;
  go.source = source;
  go.identified.order = kN;
  return go;
}

// Largest relative deviation of a fit's Markov parameters H F^k [G L] (k < 40) and [D P] from the
// exact system's C A^k [B R], [D P] at every point.
double exactDifference(const LpvModel& m, const std::vector<System>& sys) {
  double worst = 0;
  for (std::size_t j = 0; j < sys.size(); ++j) {
    const LocalModel& p = m.points[j];
    const System& s = sys[j];
    Eigen::MatrixXd Fk = Eigen::MatrixXd::Identity(p.nz(), p.nz()), Ak = Eigen::MatrixXd::Identity(kN, kN);
    Eigen::MatrixXd GL(p.nz(), 2 * kNu), BR(kN, 2 * kNu);
    GL << p.G, p.L;
    BR << s.B, s.R;
    const double scale = (s.C * BR).norm();
    for (int k = 0; k < 40; ++k) {
      worst = std::max(worst, (p.H * Fk * GL - s.C * Ak * BR).norm() / scale);
      Fk = p.F * Fk;
      Ak = s.A * Ak;
    }
    worst = std::max(worst, (p.D - s.D).norm() / s.D.norm());
    worst = std::max(worst, (p.P - s.P).norm() / s.P.norm());
  }
  return worst;
}

// Largest relative difference of basis-invariant quantities of two fits of one order.
double invariantDifference(const LpvModel& a, const LpvModel& b, bool oblique) {
  double worst = 0;
  auto rel = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    if (x.rows() != y.rows() || x.cols() != y.cols()) {  // x − y would read past the smaller one
      ADD_FAILURE() << "shapes differ: " << x.rows() << " x " << x.cols() << " vs " << y.rows() << " x "
                    << y.cols();
      worst = INFINITY;
      return;
    }
    const double s = std::max(y.norm(), 1e-300);
    worst = std::max(worst, (x - y).norm() / s);
  };
  std::mt19937_64 g(5);
  const Eigen::MatrixXd probe = randn(a.V.rows(), 2, g);
  EXPECT_EQ(a.points.size(), b.points.size());
  for (std::size_t j = 0; j < a.points.size(); ++j) {
    const LocalModel &p = a.points[j], &q = b.points[j];
    Eigen::MatrixXd Mp(p.H.rows(), 0), Mq(q.H.rows(), 0);
    Eigen::MatrixXd Fp = Eigen::MatrixXd::Identity(p.nz(), p.nz()), Fq = Fp;
    for (int k = 0; k < 12; ++k) {
      Eigen::MatrixXd GLp(p.nz(), 2 * kNu), GLq(q.nz(), 2 * kNu);
      GLp << p.G, p.L;
      GLq << q.G, q.L;
      rel(p.H * Fp * GLp, q.H * Fq * GLq);
      Fp = p.F * Fp;
      Fq = q.F * Fq;
    }
    rel(p.D, q.D);
    rel(p.P, q.P);
    rel(a.V * p.zbar, b.V * q.zbar);
    if (oblique) {
      rel(a.V * (p.W.transpose() * probe), b.V * (q.W.transpose() * probe));
      // The HSV lists may differ in length (the SVD of H_j (m_c × m_o) out of core lists
      // min(m_c, m_o), the in-memory factorization its own width): the common head must agree and
      // the longer list's tail vanish (ASan build: comparing the whole vectors read past one).
      const Eigen::Index k = std::min(p.hsv.size(), q.hsv.size());
      rel(p.hsv.head(k), q.hsv.head(k));
      const Eigen::VectorXd& longer = p.hsv.size() > k ? p.hsv : q.hsv;
      if (longer.size() > k && k > 0) {
        EXPECT_LE(longer.tail(longer.size() - k).cwiseAbs().maxCoeff(), kAgree * longer(0))
            << "HSVs beyond the " << k << " both fits list";
      }
    } else {
      rel(a.V * (a.V.transpose() * probe), b.V * (b.V.transpose() * probe));
    }
  }
  return worst;
}

// Both POD routes against the in-memory fit. Exact route: one read for the streamed TSQR of X0ᵀ,
// one for QᵀX0 and QᵀX1 together (c + 1 samples for every chunk of c = 36 pairs, chunks of 37
// columns). Iterated route: rank(X0) = 8 ≤ l, so the subspace is exact after the first step and
// the second confirms it (the residual estimate needs Z of the current Q).
TEST(OutOfCore, IoromEqualsInMemory) {
  Fixture f;
  IoromOptions o;
  const std::vector<int> orders{4, 6, 8};
  const RomSweep mem = fitIoromSweep(f.inMemory(), o, orders);
  const Eigen::Index N = (120 + 143) * 3 - 2 * 3 + 2 * (0 + 5 + 10);
  Eigen::Index projection_reads = 0;
  for (int j = 0; j < 3; ++j)
    for (int r = 0; r < 2; ++r) {
      const Eigen::Index np = 119 + 23 * r + 5 * j;
      projection_reads += np + (np + 35) / 36;
    }
  for (OutOfCoreSvdRoute route : {OutOfCoreSvdRoute::exact, OutOfCoreSvdRoute::iterated}) {
    SCOPED_TRACE(toString(route));
    OutOfCoreReport rep;
    OutOfCoreOptions oo = f.ooc();
    oo.svd_route = route;
    const RomSweep ooc = fitIoromOutOfCore(DatasetReader(f.path), o, orders, oo, &rep);
    ASSERT_EQ(ooc.fits.size(), orders.size());
    for (std::size_t i = 0; i < orders.size(); ++i) {
      const double d = invariantDifference(ooc.fits[i].model, mem.fits[i].model, false);
      std::printf("iorom n_z = %d, %s route: out-of-core vs in-memory %.2e\n", orders[i], toString(route), d);
      EXPECT_LT(d, kAgree) << "n_z = " << orders[i];
      EXPECT_EQ(ooc.fits[i].result.spectral_radius.size(), 3u);
    }
    EXPECT_EQ(rep.svd_route, toString(route));
    EXPECT_TRUE(rep.svd_converged);
    const long svd_reads = route == OutOfCoreSvdRoute::exact ? 1 : rep.svd_passes;
    if (route == OutOfCoreSvdRoute::iterated) {
      EXPECT_LE(rep.svd_passes, 3);
      EXPECT_LE(rep.svd_residual, oo.svd_tolerance);
    }
    EXPECT_EQ(rep.passes, svd_reads + 1);
    EXPECT_EQ(rep.samples_read, svd_reads * N + projection_reads);
    EXPECT_EQ(rep.chunk_columns, 37);
    std::printf("%s\n", rep.summary().c_str());
  }
}

// Independent reference: with the file's trims, n_z = 8 = rank(X0) recovers the exact system, by
// both POD routes (IOROM) and every Gramian source (BMD), in memory and out of core. Round-off of
// regressions with condition ≲ 1e3 on exact data: 1e-9.
TEST(OutOfCore, ExactSystemRecovered) {
  Fixture f({}, true);
  const DatasetReader r(f.path);
  constexpr double kExact = 1e-9;
  EXPECT_LT(exactDifference(fitIoromSweep(f.inMemory(), IoromOptions{}, {8}).fits[0].model, f.systems),
            kExact);
  for (OutOfCoreSvdRoute route : {OutOfCoreSvdRoute::exact, OutOfCoreSvdRoute::iterated}) {
    OutOfCoreOptions oo = f.ooc();
    oo.svd_route = route;
    const double d = exactDifference(fitIoromOutOfCore(r, IoromOptions{}, {8}, oo).fits[0].model, f.systems);
    std::printf("iorom n_z = 8 (%s) vs exact system: %.2e\n", toString(route), d);
    EXPECT_LT(d, kExact) << toString(route);
  }
  for (GramianSource src : {GramianSource::runs, GramianSource::model, GramianSource::identified}) {
    const double dm = exactDifference(inMemoryBmd(f, src, BmdOptions{}, {8}).fits[0].model, f.systems);
    const double dooc = exactDifference(
        fitBmdOutOfCore(r, BmdOptions{}, oocGramians(src), {8}, f.ooc()).fits[0].model, f.systems);
    std::printf("bmd n_z = 8, %s Gramians vs exact system: in memory %.2e, out of core %.2e\n", toString(src),
                dm, dooc);
    EXPECT_LT(dm, kExact) << toString(src);
    EXPECT_LT(dooc, kExact) << toString(src);
  }
}

// Every source, with and without HSV weighting, and with the in-memory compression of wide run
// factors (streamed TSQR) and the exact POD allowed (exact_svd_bytes default) or not (1 byte: raw
// m_c × m_o Hankel matrices, iterated POD for the identified models).
TEST(OutOfCore, BmdEqualsInMemoryWithEveryGramianSource) {
  Fixture f;
  const DatasetReader r(f.path);
  const std::vector<int> orders{3, 4, 6};
  for (GramianSource src : {GramianSource::runs, GramianSource::model, GramianSource::identified}) {
    for (bool weighting : {false, true}) {
      BmdOptions o;
      o.hsv_weighting = weighting;
      const RomSweep mem = inMemoryBmd(f, src, o, orders);
      for (std::size_t budget : {OutOfCoreOptions{}.exact_svd_bytes, std::size_t(1)}) {
        SCOPED_TRACE(std::string(toString(src)) + (weighting ? " weighted" : "") + " budget " +
                     std::to_string(budget));
        OutOfCoreOptions oo = f.ooc();
        oo.exact_svd_bytes = budget;
        OutOfCoreReport rep;
        const RomSweep ooc = fitBmdOutOfCore(r, o, oocGramians(src), orders, oo, &rep);
        ASSERT_EQ(ooc.fits.size(), orders.size());
        EXPECT_EQ(rep.gramian_source, toString(src));
        for (std::size_t i = 0; i < orders.size(); ++i) {
          const double d = invariantDifference(ooc.fits[i].model, mem.fits[i].model, true);
          std::printf("bmd n_z = %d, %s Gramians%s%s: out-of-core vs in-memory %.2e\n", orders[i],
                      toString(src), weighting ? " (hsv weighting)" : "",
                      budget == 1 ? " (no compression / iterated POD)" : "", d);
          EXPECT_LT(d, kAgree) << "n_z = " << orders[i];
          for (const auto& lm : ooc.fits[i].model.points)
            EXPECT_LT(lm.diagnostics.at("biorthogonality_error"), 1e-12);
        }
        // H_j, L_c Ũ, L_oᵀV, L_o K: four row-block passes per point; the training runs once.
        EXPECT_EQ(rep.factor_passes, 4 * 3);
        EXPECT_GT(rep.row_block_rows, 1);
        if (src != GramianSource::identified) {
          EXPECT_LT(rep.row_block_rows, kNx);  // identified: 2 × 8 columns, one block fits
        }
        if (src == GramianSource::runs) {
          EXPECT_EQ(rep.gramian_run_passes, 1);
        }
        if (src != GramianSource::identified) {
          EXPECT_EQ(rep.passes, 1);
        } else {
          EXPECT_EQ(rep.svd_route, budget == 1 ? "iterated" : "exact");
        }
      }
    }
  }
}

// The source rule is one function (chooseGramianSource): training runs only give identified-model
// Gramians in memory and out of core alike; impulse + initial-state runs give the runs
// (initial-state observability factor) in both. Impulse runs without adjoint or initial-state runs
// give impulse_identified in memory (issue 16) but identified out of core, which does not stream
// that combination yet (an explicit request is an InputError there).
TEST(OutOfCore, SameGramianSourceInAndOutOfCore) {
  struct Case {
    Runs runs;
    GramianSource expected, expected_ooc;
  };
  for (const Case& c :
       {Case{{true, false, false, false}, GramianSource::impulse_identified, GramianSource::identified},
        Case{{false, false, false, false}, GramianSource::identified, GramianSource::identified},
        Case{{true, false, true, false}, GramianSource::runs, GramianSource::runs}}) {
    Fixture f(c.runs);
    std::string used;
    const RomSweep mem = inMemoryBmd(f, GramianSource::automatic, BmdOptions{}, {4}, &used);
    OutOfCoreReport rep;
    const RomSweep ooc = fitBmdOutOfCore(DatasetReader(f.path), BmdOptions{},
                                         oocGramians(GramianSource::automatic), {4}, f.ooc(), &rep);
    EXPECT_EQ(used, toString(c.expected));
    EXPECT_EQ(rep.gramian_source, toString(c.expected_ooc));
    if (c.expected == c.expected_ooc) {
      EXPECT_LT(invariantDifference(ooc.fits[0].model, mem.fits[0].model, true), kAgree);
    }
  }
  {
    Fixture f({true, false, false, false});
    EXPECT_THROW(fitBmdOutOfCore(DatasetReader(f.path), BmdOptions{},
                                 oocGramians(GramianSource::impulse_identified), {4}, f.ooc()),
                 InputError);
  }
  Fixture f({true, false, false, false});
  EXPECT_THROW(
      fitBmdOutOfCore(DatasetReader(f.path), BmdOptions{}, oocGramians(GramianSource::runs), {4}, f.ooc()),
      InputError);
  EXPECT_THROW(
      fitBmdOutOfCore(DatasetReader(f.path), BmdOptions{}, oocGramians(GramianSource::model), {4}, f.ooc()),
      InputError);
}

// The chunk size only changes the order of the floating-point sums.
TEST(OutOfCore, ChunkSizeDoesNotMatter) {
  Fixture f;
  IoromOptions o;
  const DatasetReader r(f.path);
  const RomSweep a = fitIoromOutOfCore(r, o, {6}, f.ooc(1));
  const RomSweep b = fitIoromOutOfCore(r, o, {6}, f.ooc(5000));
  EXPECT_LT(invariantDifference(a.fits[0].model, b.fits[0].model, false), 1e-12);
}

// Per-point work (regressions, BMD's Hankel SVDs) runs in parallel, in memory and out of core; each
// point's work is serial and independent, so the result is bit-identical for 1 and 2 threads.
TEST(OutOfCore, ThreadCountDoesNotMatter) {
  Fixture f;
  const DatasetReader r(f.path);
  BmdOptions o;
  IdentifiedGramianOptions ig;
  ig.order = kN;
  const DatasetGramianOptions go = oocGramians(GramianSource::identified);
  const int saved = omp_get_max_threads();
  const RomData data = f.inMemory();
  std::vector<GramianFactors> gram;
  for (const auto& s : data.points) gram.push_back(gramianFactorsFromIdentifiedModel(s, ig));
  omp_set_num_threads(1);
  const RomSweep a = fitBmdOutOfCore(r, o, go, {6}, f.ooc());
  const RomSweep ia = fitIoromOutOfCore(r, IoromOptions{}, {6}, f.ooc());
  const RomSweep ma = fitBmdSweep(data, gram, o, {6});
  const RomSweep mia = fitIoromSweep(data, IoromOptions{}, {6});
  omp_set_num_threads(2);
  const RomSweep b = fitBmdOutOfCore(r, o, go, {6}, f.ooc());
  const RomSweep ib = fitIoromOutOfCore(r, IoromOptions{}, {6}, f.ooc());
  const RomSweep mb = fitBmdSweep(data, gram, o, {6});
  const RomSweep mib = fitIoromSweep(data, IoromOptions{}, {6});
  omp_set_num_threads(saved);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_TRUE(
        test::matricesNearAbs(a.fits[0].model.points[j].F, b.fits[0].model.points[j].F, 0.0, "bmd F"));
    EXPECT_TRUE(
        test::matricesNearAbs(a.fits[0].model.points[j].W, b.fits[0].model.points[j].W, 0.0, "bmd W"));
    EXPECT_TRUE(
        test::matricesNearAbs(ia.fits[0].model.points[j].H, ib.fits[0].model.points[j].H, 0.0, "iorom H"));
    EXPECT_TRUE(test::matricesNearAbs(ma.fits[0].model.points[j].F, mb.fits[0].model.points[j].F, 0.0,
                                      "in-memory bmd F"));
    EXPECT_TRUE(test::matricesNearAbs(mia.fits[0].model.points[j].G, mib.fits[0].model.points[j].G, 0.0,
                                      "in-memory iorom G"));
  }
}

TEST(OutOfCore, MemoryLimitChoosesChunkOrRefuses) {
  Fixture f;
  const DatasetReader r(f.path);
  OutOfCoreOptions o = f.ooc(0);
  o.memory_limit = currentRssBytes() + (std::size_t(64) << 20);
  OutOfCoreReport rep;
  fitIoromOutOfCore(r, IoromOptions{}, {6}, o, &rep);
  EXPECT_GT(rep.chunk_columns, 1);
  EXPECT_GT(rep.peak_rss_bytes, 0u);
  o.memory_limit = 1024;  // below the process's own RSS
  EXPECT_THROW(fitIoromOutOfCore(r, IoromOptions{}, {6}, o), InputError);
  EXPECT_THROW(fitIoromOutOfCore(r, IoromOptions{}, {9}, f.ooc()), InputError);  // rank(X0) = 8
  // The exact route requested under a limit below its ≈ 64 n_x² bytes (5.8 MB): refused before work.
  OutOfCoreOptions ex = f.ooc(0);
  ex.svd_route = OutOfCoreSvdRoute::exact;
  ex.memory_limit = currentRssBytes() + (std::size_t(3) << 20);
  EXPECT_THROW(fitIoromOutOfCore(r, IoromOptions{}, {6}, ex), InputError);
  // An iterated POD stopped before it converged is a warning, and the report says so.
  OutOfCoreOptions it = f.ooc();
  it.svd_route = OutOfCoreSvdRoute::iterated;
  it.oversampling = 0;
  it.max_svd_passes = 1;
  OutOfCoreReport rep2;
  const RomSweep s = fitIoromOutOfCore(r, IoromOptions{}, {4}, it, &rep2);
  EXPECT_FALSE(rep2.svd_converged);
  EXPECT_GT(rep2.svd_residual, it.svd_tolerance);
  bool warned = false;
  for (const auto& w : s.warnings) warned |= w.code == "pod_not_converged";
  EXPECT_TRUE(warned);
}

// Independent reference for both POD routes: numpy's SVD of the stacked X0 read from the file by
// h5py (/usr/bin/python3): columns x_k − x̄_j, k = 0 … T−2 of every training run, x̄_j the mean of
// point j's X0 columns (the fixture's state trim). σ_1 … σ_8 (rank 8) must agree to 1e-12 · σ_1
// (two backward-stable SVDs of the same 300 × 780 matrix; the iterated route stops at 1e-10 relative
// residual, which bounds its Ritz values' error by ‖r‖² / gap ≪ 1e-12).
TEST(OutOfCore, PodSingularValuesMatchNumpy) {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with numpy and h5py not available";
  Fixture f;
  const std::string out = (f.tmp / "sv.txt").string();
  const std::string script = (f.tmp / "sv.py").string();
  std::FILE* py = std::fopen(script.c_str(), "w");
  ASSERT_NE(py, nullptr);
  std::fputs(
      "import sys, h5py, numpy as np\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "cols = []\n"
      "for pid in f['points']:\n"
      "    runs = f['points'][pid]['runs']\n"
      "    X = np.hstack([runs[r]['x'][:-1, :].T for r in runs if runs[r].attrs.get('role', b'') in "
      "('training', b'training')])\n"
      "    cols.append(X - X.mean(axis=1, keepdims=True))\n"
      "s = np.linalg.svd(np.hstack(cols), compute_uv=False)\n"
      "np.savetxt(sys.argv[2], s[:8], fmt='%.17e')\n",
      py);
  std::fclose(py);
  ASSERT_EQ(std::system(("/usr/bin/python3 '" + script + "' '" + f.path + "' '" + out + "'").c_str()), 0);
  Eigen::VectorXd ref(8);
  std::FILE* in = std::fopen(out.c_str(), "r");
  ASSERT_NE(in, nullptr);
  for (int i = 0; i < 8; ++i) ASSERT_EQ(std::fscanf(in, "%lf", &ref(i)), 1);
  std::fclose(in);
  for (OutOfCoreSvdRoute route : {OutOfCoreSvdRoute::exact, OutOfCoreSvdRoute::iterated}) {
    OutOfCoreOptions oo = f.ooc();
    oo.svd_route = route;
    OutOfCoreReport rep;
    fitIoromOutOfCore(DatasetReader(f.path), IoromOptions{}, {8}, oo, &rep);
    ASSERT_EQ(rep.sketch_singular_values.size(), 1u);
    const Eigen::VectorXd s = rep.sketch_singular_values[0].head(8);
    const double d = (s - ref).cwiseAbs().maxCoeff() / ref(0);
    std::printf("POD singular values (%s route) vs numpy: %.2e relative to sigma_1\n", toString(route), d);
    EXPECT_LT(d, 1e-12) << toString(route);
  }
}

TEST(OutOfCore, ParseByteSize) {
  EXPECT_EQ(parseByteSize("200M"), std::size_t(200) << 20);
  EXPECT_EQ(parseByteSize("1.5G"), std::size_t(3) << 29);
  EXPECT_EQ(parseByteSize("4096"), 4096u);
  EXPECT_EQ(parseByteSize("512 KiB"), std::size_t(512) << 10);
  EXPECT_THROW(parseByteSize("-1M"), OptionError);
  EXPECT_THROW(parseByteSize("12 parsecs"), OptionError);
  EXPECT_THROW(parseByteSize(""), OptionError);
}

}  // namespace
}  // namespace snaprom
