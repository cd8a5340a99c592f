// Streamed X0 operator (io/streamed_operator.h): apply / applyTranspose equal the in-memory products
// with the X0 of core SnapshotSet (seed 003 eq. (3)), for several points and runs, every trim source
// and chunk sizes that do not divide the run lengths.
#include "io/streamed_operator.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "core/error.h"
#include "io/dataset_file.h"
#include "linalg/randomized_svd.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::MatrixXd gauss(Eigen::Index r, Eigen::Index c, std::mt19937_64& g, double offset = 0.0) {
  std::normal_distribution<double> n;
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = offset + n(g);
  return M;
}

struct Fixture {
  test::TempDir tmp;
  std::string path = (tmp / "stream.h5").string();
  Dataset d;
  Fixture() {
    std::mt19937_64 g(test::testSeed());
    d.dt = 0.01;
    d.parameter_names = {"V"};
    const Eigen::Index nx = 40;
    for (int i = 0; i < 3; ++i) {
      GridPoint p;
      p.id = "P" + std::to_string(i);
      p.rho = Eigen::VectorXd::Constant(1, 10.0 * i);
      for (int k = 0; k < 2; ++k) {
        Trajectory t;
        t.name = "run" + std::to_string(k);
        t.x = gauss(nx, 57 + 13 * k + i, g, 3.0 + i);  // offset: trims matter
        t.u = gauss(2, t.x.cols(), g);
        t.y = gauss(1, t.x.cols(), g);
        p.runs.push_back(t);
      }
      p.runs.push_back(p.runs[0]);
      p.runs.back().name = "val";
      p.runs.back().role = RunRole::validation;
      p.trim = Trim{gauss(nx, 1, g), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)};
      d.points.push_back(p);
    }
    writeDataset(d, path);
  }
  // Column stack of the in-memory X0 of the given points (training runs only).
  Eigen::MatrixXd stackedX0(const SnapshotOptions& o, bool successor = false) const {
    std::vector<Eigen::MatrixXd> blocks;
    Eigen::Index cols = 0;
    for (const auto& p : d.points) {
      const auto s =
          SnapshotSet::build(p.runsWithRole(RunRole::training), p.trim ? &*p.trim : nullptr, o, p.id);
      blocks.push_back(successor ? s.X1 : s.X0);
      cols += s.pairs();
    }
    Eigen::MatrixXd M(blocks.front().rows(), cols);
    Eigen::Index c = 0;
    for (const auto& b : blocks) {
      M.middleCols(c, b.cols()) = b;
      c += b.cols();
    }
    return M;
  }
};

// Summation order differs from the in-memory product only by chunking: relative errors of a few
// ulps times sqrt(#terms) ≈ 1e-15; 1e-12 leaves room for BLAS kernels.
constexpr double kTol = 1e-12;

SnapshotOptions stateTrim(TrimSource ts) {
  SnapshotOptions o;
  o.state_trim = ts;
  o.input_trim = o.output_trim = TrimSource::zero;
  return o;
}

// X0 of the training runs of every point, `chunk` columns at a time.
StreamedSnapshotOperator streamedX0(const DatasetReader& reader, const SnapshotOptions& o,
                                    Eigen::Index chunk) {
  StreamedOperatorOptions so;
  so.chunk_columns = chunk;
  return StreamedSnapshotOperator(
      reader, StreamedSnapshotOperator::blocksFor(reader, {}, o, {RunRole::training}, so), so);
}

void checkProducts(const LinearOperator& op, const Eigen::MatrixXd& X0, std::mt19937_64& g) {
  ASSERT_EQ(op.rows(), X0.rows());
  ASSERT_EQ(op.cols(), X0.cols());
  const Eigen::MatrixXd X = gauss(X0.cols(), 5, g), Y = gauss(X0.rows(), 4, g);
  Eigen::MatrixXd AX(op.rows(), 5), AtY(op.cols(), 4);
  op.apply(X, AX);
  op.applyTranspose(Y, AtY);
  EXPECT_TRUE(test::matricesNear(AX, X0 * X, kTol, "streamed X0 * X"));
  EXPECT_TRUE(test::matricesNear(AtY, X0.transpose() * Y, kTol, "streamed X0^T * Y"));
  const double ea = (AX - X0 * X).norm() / (X0 * X).norm();
  const double et = (AtY - X0.transpose() * Y).norm() / (X0.transpose() * Y).norm();
  std::printf("streamed %ldx%ld: relative error apply %.2e, applyTranspose %.2e\n",
              static_cast<long>(X0.rows()), static_cast<long>(X0.cols()), ea, et);
}

TEST(StreamedOperator, EqualsInMemoryX0ForEveryTrimSource) {
  Fixture f;
  const DatasetReader reader(f.path);
  std::mt19937_64 g(11);
  for (TrimSource ts : {TrimSource::mean, TrimSource::file, TrimSource::first, TrimSource::zero}) {
    for (Eigen::Index chunk : {1, 7, 64, 1000}) {
      SCOPED_TRACE(std::string("trim ") + toString(ts) + ", chunk " + std::to_string(chunk));
      SnapshotOptions o;
      o.state_trim = ts;
      o.input_trim = o.output_trim = TrimSource::zero;
      StreamedOperatorOptions so;
      so.chunk_columns = chunk;
      const StreamedSnapshotOperator op(
          reader, StreamedSnapshotOperator::blocksFor(reader, {}, o, {RunRole::training}, so), so);
      checkProducts(op, f.stackedX0(o), g);
      EXPECT_EQ(op.blockOffsets().size(), 4u);
      EXPECT_EQ(op.passes(), 2);
    }
  }
}

TEST(StreamedOperator, SkipSuccessorAndPointSelection) {
  Fixture f;
  const DatasetReader reader(f.path);
  std::mt19937_64 g(12);
  SnapshotOptions o;
  o.state_trim = TrimSource::mean;
  o.input_trim = o.output_trim = TrimSource::zero;
  o.skip = 3;
  StreamedOperatorOptions so;
  so.chunk_columns = 9;
  so.successor = true;
  const StreamedSnapshotOperator op(
      reader, StreamedSnapshotOperator::blocksFor(reader, {}, o, {RunRole::training}, so), so);
  checkProducts(op, f.stackedX0(o, true), g);
  // One point only: the columns of P1's X0.
  const auto blocks = StreamedSnapshotOperator::blocksFor(reader, {"P1"}, o);
  const StreamedSnapshotOperator one(reader, blocks);
  const auto s = SnapshotSet::build(f.d.points[1].runsWithRole(RunRole::training), nullptr, o);
  checkProducts(one, s.X0, g);
  EXPECT_TRUE(test::matricesNear(blocks[0].xbar, s.trim.x, 1e-14, "streamed mean trim"));
}

TEST(StreamedOperator, MemoryIsBoundedByTheChunkNotTheRun) {
  // samplesRead counts what was read: each apply reads every column once, in chunks.
  Fixture f;
  const DatasetReader reader(f.path);
  SnapshotOptions o;
  o.state_trim = TrimSource::zero;
  StreamedOperatorOptions so;
  so.chunk_columns = 5;
  const StreamedSnapshotOperator op(
      reader, StreamedSnapshotOperator::blocksFor(reader, {}, o, {RunRole::training}, so), so);
  Eigen::MatrixXd X = Eigen::MatrixXd::Ones(op.cols(), 1), Y(op.rows(), 1);
  op.apply(X, Y);
  EXPECT_EQ(op.samplesRead(), op.cols());
}

// The transposed view's fused step Y = AᵀW, Z = A Y is one read of the file (applyTransposeNormal)
// and equals the two separate products (two reads) to round-off: the same chunk products in the
// same order, only Z is accumulated while the chunk is in memory (kTol as above).
TEST(StreamedOperator, TransposedViewFusesTheNormalStepInOnePass) {
  Fixture f;
  const DatasetReader reader(f.path);
  std::mt19937_64 g(13);
  const SnapshotOptions o = stateTrim(TrimSource::mean);
  for (Eigen::Index chunk : {1, 7, 1000}) {
    SCOPED_TRACE("chunk " + std::to_string(chunk));
    const StreamedSnapshotOperator op = streamedX0(reader, o, chunk);
    const Eigen::MatrixXd X0 = f.stackedX0(o);
    const TransposedStreamedOperator At(op);
    checkProducts(At, X0.transpose(), g);  // apply / applyTranspose: 2 reads
    EXPECT_EQ(At.passes(), 2);
    const Eigen::MatrixXd W = gauss(X0.rows(), 6, g);
    Eigen::MatrixXd Y, Z;
    const long samples0 = op.samplesRead();
    At.applyNormal(W, Y, Z);
    EXPECT_EQ(At.passes(), 3);  // one pass
    EXPECT_EQ(op.samplesRead() - samples0, op.cols());
    Eigen::MatrixXd Y2(op.cols(), 6), Z2(op.rows(), 6);
    op.applyTranspose(W, Y2);
    op.apply(Y2, Z2);
    EXPECT_EQ(At.passes(), 5);  // the LinearOperator default: two passes
    EXPECT_TRUE(test::matricesNear(Y, Y2, kTol, "fused Y vs applyTranspose"));
    EXPECT_TRUE(test::matricesNear(Z, Z2, kTol, "fused Z vs apply"));
    EXPECT_TRUE(test::matricesNear(Z, X0 * (X0.transpose() * W), kTol, "fused Z vs in-memory X0 X0^T W"));
    std::printf("chunk %ld: fused vs two-call step: |dY|/|Y| %.2e, |dZ|/|Z| %.2e\n", static_cast<long>(chunk),
                (Y - Y2).norm() / Y2.norm(), (Z - Z2).norm() / Z2.norm());
  }
}

// streamedRandomizedSvd (randomized SVD of the transposed view, U and V swapped back) reads the
// file q + 1 times instead of the 2q + 2 of randomizedSvd on A, and both equal the exact SVD when
// the sketch spans the whole range (l = n_x = 40 here): singular values to round-off relative to
// σ_1 (kTol), same rank-k approximation.
TEST(StreamedOperator, RandomizedSvdOfTheTransposeReadsOncePerPowerStep) {
  Fixture f;
  const DatasetReader reader(f.path);
  const SnapshotOptions o = stateTrim(TrimSource::file);
  const StreamedSnapshotOperator op = streamedX0(reader, o, 11);
  const Eigen::MatrixXd X0 = f.stackedX0(o);
  const Eigen::JacobiSVD<Eigen::MatrixXd> exact(X0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  RandomizedSvdOptions ro;
  ro.rank = 30;
  ro.oversampling = 10;
  ro.power_iterations = 2;
  const long p0 = op.passes();
  const SvdResult two = randomizedSvd(op, ro);
  const long p1 = op.passes();
  const SvdResult one = streamedRandomizedSvd(op, ro);
  const long p2 = op.passes();
  EXPECT_EQ(p1 - p0, 2 * ro.power_iterations + 2);
  EXPECT_EQ(p2 - p1, ro.power_iterations + 1);
  EXPECT_EQ(one.passes, ro.power_iterations + 1);
  ASSERT_EQ(one.U.rows(), X0.rows());
  ASSERT_EQ(one.V.rows(), X0.cols());
  const Eigen::Index k = ro.rank;
  const Eigen::MatrixXd best = exact.matrixU().leftCols(k) * exact.singularValues().head(k).asDiagonal() *
                               exact.matrixV().leftCols(k).transpose();
  for (const SvdResult* r : {&two, &one}) {
    EXPECT_TRUE(test::matricesNear(r->S, exact.singularValues().head(k), kTol, "singular values"));
    EXPECT_TRUE(
        test::matricesNear(r->U * r->S.asDiagonal() * r->V.transpose(), best, kTol, "rank-k product"));
    EXPECT_LT((r->U.transpose() * r->U - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-13);
    EXPECT_LT((r->V.transpose() * r->V - Eigen::MatrixXd::Identity(k, k)).norm(), 1e-13);
  }
}

// X0ᵀU and X1ᵀU of the same pairs from one read of every run (applyTransposePairs) equal the
// in-memory products (kTol), with skip > 0 and chunk sizes 1 (2-column buffer) … larger than a run.
TEST(StreamedOperator, ProjectionsOfX0AndX1InOneRead) {
  Fixture f;
  const DatasetReader reader(f.path);
  std::mt19937_64 g(14);
  SnapshotOptions o = stateTrim(TrimSource::mean);
  o.skip = 2;
  const Eigen::MatrixXd X0 = f.stackedX0(o), X1 = f.stackedX0(o, true);
  const Eigen::MatrixXd U = gauss(X0.rows(), 3, g);
  for (Eigen::Index chunk : {1, 2, 8, 1000}) {
    SCOPED_TRACE("chunk " + std::to_string(chunk));
    const StreamedSnapshotOperator op = streamedX0(reader, o, chunk);
    Eigen::MatrixXd A, B;
    op.applyTransposePairs(U, A, B);
    EXPECT_EQ(op.passes(), 1);
    EXPECT_GE(op.samplesRead(), op.cols());
    EXPECT_LE(op.samplesRead(), 2 * op.cols());
    EXPECT_TRUE(test::matricesNear(A, X0.transpose() * U, kTol, "X0^T U"));
    EXPECT_TRUE(test::matricesNear(B, X1.transpose() * U, kTol, "X1^T U"));
  }
  StreamedOperatorOptions so;
  so.successor = true;
  const StreamedSnapshotOperator x1(reader, StreamedSnapshotOperator::blocksFor(reader, {}, o), so);
  Eigen::MatrixXd A, B;
  EXPECT_THROW(x1.applyTransposePairs(U, A, B), InputError);
  EXPECT_THROW(streamedX0(reader, o, 8).applyTransposePairs(U.topRows(5), A, B), InputError);
}

TEST(StreamedOperator, BadInputs) {
  Fixture f;
  const DatasetReader reader(f.path);
  StreamedBlock b{"P0", {"run0"}, Eigen::VectorXd::Zero(3), 0};
  EXPECT_THROW(StreamedSnapshotOperator(reader, {b}), InputError);
  b.xbar = Eigen::VectorXd::Zero(40);
  b.runs = {"nope"};
  EXPECT_THROW(StreamedSnapshotOperator(reader, {b}), FileError);
  StreamedOperatorOptions so;
  so.chunk_columns = 0;
  b.runs = {"run0"};
  EXPECT_THROW(StreamedSnapshotOperator(reader, {b}, so), OptionError);
}

}  // namespace
}  // namespace snaprom
