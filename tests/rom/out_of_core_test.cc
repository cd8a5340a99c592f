// Out-of-core IOROM and BMD (rom/out_of_core.h, issue 8 check "out-of-core and in-memory fits agree
// to 1e-10"): a random stable order-8 LTI system with algebraic terms lifted into n_x = 300 by an
// orthonormal T, two training runs per point at 3 grid points, written to a dataset file. The
// in-memory fits (exact SVDs of the snapshot matrices) and the out-of-core fits (randomized SVD of
// the streamed operators, chunks of 37 columns that cross run boundaries) must give the same models.
// Rank(X0) = 8 ≤ sketch size, so the randomized range is exact to round-off and only the basis of
// the reduced coordinates may differ: compared are basis-invariant quantities — Markov parameters
// H F^k [G L], the feedthrough [D P], the lifted trims V z̄_j, the projector V W_jᵀ (V Vᵀ for IOROM)
// on a probe and the Hankel singular values.
#include "rom/out_of_core.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <random>

#include "core/error.h"
#include "gramian/dense_numerics.h"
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

struct Fixture {
  test::TempDir tmp;
  std::string path = (tmp / "lifted.h5").string();
  SnapshotOptions so;
  Fixture() {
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
    // The seed authors' conventions (state mean, output first sample) exercise every trim path.
    so.state_trim = TrimSource::mean;
    so.input_trim = TrimSource::file;
    so.output_trim = TrimSource::first;
  }
  RomData inMemory() const { return RomData::fromDataset(readDataset(path), so); }
  OutOfCoreOptions ooc(Eigen::Index chunk = 37) const {
    OutOfCoreOptions o;
    o.snapshot = so;
    o.chunk_columns = chunk;
    o.temp_dir = tmp.path().string();
    return o;
  }
};

// Largest relative difference of basis-invariant quantities of two fits of one order.
double invariantDifference(const LpvModel& a, const LpvModel& b, bool oblique) {
  double worst = 0;
  auto rel = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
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
      rel(p.hsv, q.hsv);
    } else {
      rel(a.V * (a.V.transpose() * probe), b.V * (b.V.transpose() * probe));
    }
  }
  return worst;
}

TEST(OutOfCore, IoromEqualsInMemory) {
  Fixture f;
  IoromOptions o;
  const std::vector<int> orders{4, 6, 8};
  const RomSweep mem = fitIoromSweep(f.inMemory(), o, orders);
  const Eigen::Index N = (120 + 143) * 3 - 2 * 3 + 2 * (0 + 5 + 10);
  // Reads of X0 by the randomized SVD of X0ᵀ (io/streamed_operator.h, q = 2): with p = 0 the
  // sketch (l = 8) has the rank of X0 and the q + 1 fused steps Y = X0ᵀW, Z = X0 Y read the file
  // once each (2q + 2 reads on X0 itself); with p = 10 (l = 18 > rank 8) Z is singular, so
  // randomizedSvd stops fusing after the first step (power_steps_unfused): 1 + 2 + 1 reads, + 1 for
  // Bᵀ. Plus one pass for QᵀX0 and QᵀX1 together, which reads the c + 1 samples of every chunk of
  // c = 36 pairs (chunks of 37 columns).
  Eigen::Index projection_reads = 0;
  for (int j = 0; j < 3; ++j)
    for (int r = 0; r < 2; ++r) {
      const Eigen::Index np = 119 + 23 * r + 5 * j;
      projection_reads += np + (np + 35) / 36;
    }
  for (const auto& [oversampling, svd_passes] : {std::pair<Eigen::Index, long>{0, 3}, {10, 5}}) {
    SCOPED_TRACE("oversampling " + std::to_string(oversampling));
    OutOfCoreReport rep;
    OutOfCoreOptions oo = f.ooc();
    oo.oversampling = oversampling;
    const RomSweep ooc = fitIoromOutOfCore(DatasetReader(f.path), o, orders, oo, &rep);
    ASSERT_EQ(ooc.fits.size(), orders.size());
    for (std::size_t i = 0; i < orders.size(); ++i) {
      const double d = invariantDifference(ooc.fits[i].model, mem.fits[i].model, false);
      std::printf("iorom n_z = %d, p = %ld: out-of-core vs in-memory %.2e\n", orders[i],
                  static_cast<long>(oversampling), d);
      EXPECT_LT(d, kAgree) << "n_z = " << orders[i];
      EXPECT_EQ(ooc.fits[i].result.spectral_radius.size(), 3u);
    }
    EXPECT_EQ(rep.passes, svd_passes + 1);
    EXPECT_EQ(rep.samples_read, svd_passes * N + projection_reads);
    EXPECT_EQ(rep.chunk_columns, 37);
    std::printf("%s\n", rep.summary().c_str());
  }
}

// With a sketch smaller than the rank (l = 4 < 8) the randomized basis Q is not X0's POD basis, but
// the fit must still be the regression of seed 003 eq. (21) on the projected data QᵀX0_j, QᵀX1_j
// (not on the SVD's Σ Vᵀ, which equals QᵀX0 only for an exact sketch): the in-memory regression
// with the out-of-core model's Q gives the same local models. Same projections up to chunked
// summation order, through regressions of condition ≲ 1e3: kAgree.
TEST(OutOfCore, IoromRegressesOnTheProjectedData) {
  Fixture f;
  IoromOptions o;
  OutOfCoreOptions oo = f.ooc();
  oo.oversampling = 0;
  const RomSweep ooc = fitIoromOutOfCore(DatasetReader(f.path), o, {4}, oo);
  const LpvModel& m = ooc.fits[0].model;
  const RomData data = f.inMemory();
  ASSERT_EQ(m.points.size(), data.points.size());
  for (std::size_t j = 0; j < data.points.size(); ++j) {
    const SnapshotSet& s = data.points[j];
    RomResult part;
    const LocalModel ref = internal::regressLocalModel(m.V.transpose() * s.X0, m.V.transpose() * s.X1, s,
                                                       o.algebraic, o.regression_rtol, "P", part);
    const LocalModel& lm = m.points[j];
    EXPECT_TRUE(test::matricesNear(lm.F, ref.F, kAgree, "F"));
    EXPECT_TRUE(test::matricesNear(lm.G, ref.G, kAgree, "G"));
    EXPECT_TRUE(test::matricesNear(lm.H, ref.H, kAgree, "H"));
    EXPECT_TRUE(test::matricesNear(lm.D, ref.D, kAgree, "D"));
  }
}

TEST(OutOfCore, BmdEqualsInMemory) {
  Fixture f;
  BmdOptions o;
  IdentifiedGramianOptions go;
  go.order = kN;  // r_g = rank of X0_j
  const std::vector<int> orders{4, 6};
  const RomData data = f.inMemory();
  std::vector<GramianFactors> gram;
  for (const auto& s : data.points) gram.push_back(gramianFactorsFromIdentifiedModel(s, go));
  for (bool weighting : {false, true}) {
    o.hsv_weighting = weighting;
    const RomSweep mem = fitBmdSweep(data, gram, o, orders);
    OutOfCoreReport rep;
    const RomSweep ooc = fitBmdOutOfCore(DatasetReader(f.path), o, go, orders, f.ooc(), &rep);
    ASSERT_EQ(ooc.fits.size(), orders.size());
    for (std::size_t i = 0; i < orders.size(); ++i) {
      const double d = invariantDifference(ooc.fits[i].model, mem.fits[i].model, true);
      std::printf("bmd n_z = %d%s: out-of-core vs in-memory %.2e\n", orders[i],
                  weighting ? " (hsv weighting)" : "", d);
      EXPECT_LT(d, kAgree) << "n_z = " << orders[i];
      for (const auto& lm : ooc.fits[i].model.points)
        EXPECT_LT(lm.diagnostics.at("biorthogonality_error"), 1e-12);
    }
    // Per point (each 1/3 of the data): r_g + p = 18 > rank 8, so 5 reads of X0_j as in the IOROM
    // test with p = 10, + 1 for Q_jᵀX0_j and Q_jᵀX1_j.
    EXPECT_EQ(rep.passes, 6);
  }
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
  IdentifiedGramianOptions go;
  go.order = kN;
  const int saved = omp_get_max_threads();
  const RomData data = f.inMemory();
  std::vector<GramianFactors> gram;
  for (const auto& s : data.points) gram.push_back(gramianFactorsFromIdentifiedModel(s, go));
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
