#include "io/streamed_operator.h"

#include <algorithm>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "linalg/exact_svd.h"
#include "linalg/gaussian_sketch.h"

namespace snaprom {

void StreamedOperatorOptions::validate() const {
  if (chunk_columns < 1) throw OptionError("chunk_columns", std::to_string(chunk_columns), "must be >= 1");
}

StreamedSnapshotOperator::StreamedSnapshotOperator(const DatasetReader& reader,
                                                   std::vector<StreamedBlock> blocks,
                                                   const StreamedOperatorOptions& options)
    : reader_(reader), blocks_(std::move(blocks)), options_(options) {
  options_.validate();
  rows_ = reader.info().nx;
  if (blocks_.empty()) throw InputError("StreamedSnapshotOperator: no blocks");
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const StreamedBlock& blk = blocks_[b];
    block_offsets_.push_back(cols_);
    if (blk.xbar.size() != rows_)
      throw InputError("StreamedSnapshotOperator: points/" + blk.point + ": xbar has " +
                       std::to_string(blk.xbar.size()) + " entries, expected n_x = " + std::to_string(rows_));
    if (blk.skip < 0) throw OptionError("skip", std::to_string(blk.skip), "must be >= 0");
    for (const auto& name : blk.runs) {
      const RunInfo& r = reader.run(blk.point, name);
      if (!r.has_x) throw FileError(reader.file(), r.path + "/x", "missing dataset (the run has no states)");
      const Eigen::Index np = r.samples - blk.skip - 1;
      if (np < 1)
        throw FileError(reader.file(), r.path,
                        std::to_string(r.samples) + " samples (after skipping " + std::to_string(blk.skip) +
                            "); need at least 2 to form a pair");
      segments_.push_back({&r, b, blk.skip + (options_.successor ? 1 : 0), np, cols_});
      cols_ += np;
    }
  }
  block_offsets_.push_back(cols_);
}

std::vector<StreamedBlock> StreamedSnapshotOperator::blocksFor(const DatasetReader& reader,
                                                               const std::vector<std::string>& point_ids,
                                                               const SnapshotOptions& snapshot,
                                                               const std::vector<RunRole>& roles,
                                                               const StreamedOperatorOptions& options) {
  snapshot.validate();
  options.validate();
  std::vector<const PointInfo*> pts;
  if (point_ids.empty())
    for (const auto& p : reader.info().points) pts.push_back(&p);
  else
    for (const auto& id : point_ids) pts.push_back(&reader.point(id));
  const Eigen::Index nx = reader.info().nx;
  std::vector<StreamedBlock> out;
  for (const PointInfo* p : pts) {
    StreamedBlock b;
    b.point = p->id;
    b.skip = snapshot.skip;
    std::vector<const RunInfo*> runs;
    for (const auto& r : p->runs)
      for (RunRole role : roles)
        if (r.role == role) {
          b.runs.push_back(r.name);
          runs.push_back(&r);
        }
    if (runs.empty())
      throw FileError(reader.file(), "points/" + p->id + "/runs", "no runs with the requested roles");
    switch (snapshot.state_trim) {
      case TrimSource::zero:
        b.xbar = Eigen::VectorXd::Zero(nx);
        break;
      case TrimSource::file:
        if (!p->trim || p->trim->x.size() == 0)
          throw FileError(reader.file(), "points/" + p->id + "/trim/x",
                          "missing dataset (choose state trim 'first', 'mean' or 'zero')");
        b.xbar = p->trim->x;
        break;
      case TrimSource::first:
        b.xbar = reader.readSamples(*runs.front(), 'x', snapshot.skip, 1).col(0);
        break;
      case TrimSource::mean: {
        // Column mean of X0 (seed authors' convention), one streaming pass.
        b.xbar = Eigen::VectorXd::Zero(nx);
        Eigen::Index count = 0;
        Eigen::MatrixXd buf;
        for (const RunInfo* r : runs) {
          const Eigen::Index np = r->samples - snapshot.skip - 1;
          for (Eigen::Index k = 0; k < np; k += options.chunk_columns) {
            const Eigen::Index c = std::min(options.chunk_columns, np - k);
            buf.resize(nx, c);
            reader.readSamples(*r, 'x', snapshot.skip + k, c, buf);
            b.xbar += buf.rowwise().sum();
          }
          count += std::max<Eigen::Index>(np, 0);
        }
        if (count > 0) b.xbar /= static_cast<double>(count);
        break;
      }
    }
    out.push_back(std::move(b));
  }
  return out;
}

template <typename F>
void StreamedSnapshotOperator::forEachChunk(F&& f) const {
  Eigen::MatrixXd buf(rows_, std::min(options_.chunk_columns, std::max<Eigen::Index>(cols_, 1)));
  for (const Segment& s : segments_) {
    const Eigen::VectorXd& xbar = blocks_[s.block].xbar;
    for (Eigen::Index k = 0; k < s.count; k += options_.chunk_columns) {
      const Eigen::Index c = std::min(options_.chunk_columns, s.count - k);
      auto chunk = buf.leftCols(c);
      reader_.readSamples(*s.run, 'x', s.first_sample + k, c, chunk);
      chunk.colwise() -= xbar;
      samples_read_ += c;
      f(chunk, s.col + k, c);
    }
  }
}

void StreamedSnapshotOperator::apply(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                     Eigen::Ref<Eigen::MatrixXd> Y) const {
  if (X.rows() != cols_ || Y.rows() != rows_ || Y.cols() != X.cols())
    throw InputError("StreamedSnapshotOperator::apply: X is " + std::to_string(X.rows()) + "x" +
                     std::to_string(X.cols()) + ", Y is " + std::to_string(Y.rows()) + "x" +
                     std::to_string(Y.cols()) + " for a " + std::to_string(rows_) + "x" +
                     std::to_string(cols_) + " operator");
  Y.setZero();
  forEachChunk([&](const auto& chunk, Eigen::Index col, Eigen::Index c) {
    Y.noalias() += chunk * X.middleRows(col, c);
  });
  ++passes_;
}

void StreamedSnapshotOperator::applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                              Eigen::Ref<Eigen::MatrixXd> X) const {
  if (Y.rows() != rows_ || X.rows() != cols_ || Y.cols() != X.cols())
    throw InputError("StreamedSnapshotOperator::applyTranspose: Y is " + std::to_string(Y.rows()) + "x" +
                     std::to_string(Y.cols()) + ", X is " + std::to_string(X.rows()) + "x" +
                     std::to_string(X.cols()) + " for a " + std::to_string(rows_) + "x" +
                     std::to_string(cols_) + " operator");
  forEachChunk([&](const auto& chunk, Eigen::Index col, Eigen::Index c) {
    X.middleRows(col, c).noalias() = chunk.transpose() * Y;
  });
  ++passes_;
}

void StreamedSnapshotOperator::applyTransposeNormal(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                                    Eigen::MatrixXd& X, Eigen::MatrixXd& Z) const {
  if (Y.rows() != rows_)
    throw InputError("StreamedSnapshotOperator::applyTransposeNormal: Y has " + std::to_string(Y.rows()) +
                     " rows for a " + std::to_string(rows_) + "x" + std::to_string(cols_) + " operator");
  X.resize(cols_, Y.cols());
  Z.setZero(rows_, Y.cols());
  forEachChunk([&](const auto& chunk, Eigen::Index col, Eigen::Index c) {
    auto Xc = X.middleRows(col, c);
    Xc.noalias() = chunk.transpose() * Y;
    Z.noalias() += chunk * Xc;
  });
  ++passes_;
}

void StreamedSnapshotOperator::applyTransposePairs(const Eigen::Ref<const Eigen::MatrixXd>& U,
                                                   Eigen::MatrixXd& X0tU, Eigen::MatrixXd& X1tU) const {
  if (options_.successor)
    throw InputError(
        "StreamedSnapshotOperator::applyTransposePairs: needs the X0 operator (successor = false)");
  if (U.rows() != rows_)
    throw InputError("StreamedSnapshotOperator::applyTransposePairs: U has " + std::to_string(U.rows()) +
                     " rows for a " + std::to_string(rows_) + "x" + std::to_string(cols_) + " operator");
  X0tU.resize(cols_, U.cols());
  X1tU.resize(cols_, U.cols());
  const Eigen::Index pairs = std::max<Eigen::Index>(options_.chunk_columns - 1, 1);
  Eigen::MatrixXd buf(rows_, pairs + 1), P(pairs + 1, U.cols());
  for (const Segment& s : segments_) {
    const Eigen::VectorXd& xbar = blocks_[s.block].xbar;
    for (Eigen::Index k = 0; k < s.count; k += pairs) {
      const Eigen::Index c = std::min(pairs, s.count - k);
      auto chunk = buf.leftCols(c + 1);
      reader_.readSamples(*s.run, 'x', s.first_sample + k, c + 1, chunk);
      chunk.colwise() -= xbar;
      samples_read_ += c + 1;
      auto Pc = P.topRows(c + 1);
      Pc.noalias() = chunk.transpose() * U;
      X0tU.middleRows(s.col + k, c) = Pc.topRows(c);
      X1tU.middleRows(s.col + k, c) = Pc.bottomRows(c);
    }
  }
  ++passes_;
}

TriangularAccumulator::TriangularAccumulator(Eigen::Index cols, Eigen::Index buffer_rows)
    : n_(cols), cap_(cols + std::max<Eigen::Index>(buffer_rows, 1)), W_(cap_, cols) {}

void TriangularAccumulator::reduce() {
  if (f_ == 0) return;
  const Eigen::Index m = r_ + f_, k = std::min(m, n_);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(W_.topRows(m));
  W_.topRows(k) = qr.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  r_ = k;
  f_ = 0;
}

void TriangularAccumulator::add(const Eigen::Ref<const Eigen::MatrixXd>& rows) {
  if (rows.cols() != n_)
    throw InputError("TriangularAccumulator: rows have " + std::to_string(rows.cols()) +
                     " columns, expected " + std::to_string(n_));
  for (Eigen::Index i = 0; i < rows.rows();) {
    if (r_ + f_ == cap_) reduce();
    const Eigen::Index c = std::min(rows.rows() - i, cap_ - r_ - f_);
    W_.middleRows(r_ + f_, c) = rows.middleRows(i, c);
    f_ += c;
    i += c;
  }
}

Eigen::MatrixXd TriangularAccumulator::result() {
  reduce();
  Eigen::MatrixXd R = W_.topRows(r_);
  W_.resize(0, 0);
  return R;
}

Eigen::MatrixXd StreamedSnapshotOperator::transposeTriangularFactor(Eigen::Index buffer_rows) const {
  TriangularAccumulator acc(rows_, std::max(buffer_rows, options_.chunk_columns));
  forEachChunk([&](const auto& chunk, Eigen::Index, Eigen::Index) { acc.add(chunk.transpose()); });
  ++passes_;
  return acc.result();
}

void SubspaceIterationOptions::validate() const {
  if (rank < 1) throw OptionError("rank", std::to_string(rank), "must be >= 1");
  if (oversampling < 0) throw OptionError("oversampling", std::to_string(oversampling), "must be >= 0");
  if (!(tolerance > 0 && tolerance < 1))
    throw OptionError("svd_tolerance", std::to_string(tolerance), "must be in (0, 1)");
  if (max_passes < 1) throw OptionError("max_passes", std::to_string(max_passes), "must be >= 1");
}

SubspaceIterationResult streamedSubspaceIteration(const StreamedSnapshotOperator& A,
                                                  const SubspaceIterationOptions& o) {
  o.validate();
  const Eigen::Index m = A.rows(), N = A.cols();
  if (o.rank > std::min(m, N))
    throw InputError("subspace iteration: rank " + std::to_string(o.rank) +
                     " exceeds min(n_x, N) = " + std::to_string(std::min(m, N)));
  const Eigen::Index k = o.rank, l = std::min(k + o.oversampling, std::min(m, N));
  SubspaceIterationResult res;
  Eigen::MatrixXd Q = orthonormalBasis(gaussianMatrix(m, l, o.seed)), X, Z;
  for (;;) {
    A.applyTransposeNormal(Q, X, Z);  // X = AᵀQ (N × l), Z = A X (n_x × l): one read
    ++res.passes;
    // X = Ṽ Σ Ũᵀ  ⇔  B = QᵀA = Ũ Σ Ṽᵀ (Rayleigh–Ritz on span Q).
    ExactSvdOptions so;
    so.method = ExactSvdOptions::Method::kBdcSvd;
    const SvdResult b = exactSvd(X, so);
    res.S = b.S;
    const Eigen::MatrixXd& Ut = b.V;  // l × l
    // Residuals R_k = [r_1 … r_k] of the leading Ritz triplets; the span of u_1 … u_k is then within
    // sin Θ ≲ ‖R_k‖_F / (σ_k − σ_{k+1}) of the exact one (Wedin 1972; σ_{k+1} from the Ritz values,
    // l > k) — what the fits depend on, since they use the span, not the single vectors.
    double rnorm = 0;
    bool ok = true;
    for (Eigen::Index i = 0; i < k && ok; ++i) {
      const double s = b.S(i);
      if (!(s > 0)) {
        ok = false;
        break;
      }
      rnorm += (Z * Ut.col(i) / s - s * (Q * Ut.col(i))).squaredNorm();
    }
    const double gap = b.S(k - 1) - (k < l ? b.S(k) : 0.0);
    const double worst = ok && gap > 0 ? std::sqrt(rnorm) / gap : std::numeric_limits<double>::infinity();
    res.residual = worst;
    res.residual_history.push_back(worst);
    // Stagnation (round-off floor ‖R‖ ≈ u σ_1 reached above the tolerance): less than 10 % gain
    // over the last 10 steps.
    const std::size_t h = res.residual_history.size();
    const bool stagnated = h > 10 && !(worst < 0.9 * res.residual_history[h - 11]);
    if (worst <= o.tolerance || res.passes >= o.max_passes || stagnated) {
      res.converged = worst <= o.tolerance;
      res.U = Q * Ut.leftCols(k);
      return res;
    }
    Q = orthonormalBasis(Z);
  }
}

SvdResult streamedRandomizedSvd(const StreamedSnapshotOperator& A, const RandomizedSvdOptions& options) {
  const TransposedStreamedOperator At(A);
  SvdResult res = randomizedSvd(At, options);  // Aᵀ = U' Σ V'ᵀ  ⇒  A = V' Σ U'ᵀ
  res.U.swap(res.V);
  return res;
}

}  // namespace snaprom
