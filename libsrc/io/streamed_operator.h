#pragma once
// Out-of-core snapshot matrix (docs/design.md §3, §12): the LinearOperator whose columns are the X0 snapshot
// columns x_k − x̄ (k = skip … T−1 of every listed run, seed 003 eq. (3), pair by pair, never across
// runs) of one or several grid points, read from a dataset file chunk by chunk for every apply /
// applyTranspose. Memory is bounded by n_x · chunk_columns doubles, independent of n_s and n_g,
// so randomized SVD (linalg/) can run on snapshot sets that do not fit in memory. apply() reads the
// file, so calls on one operator (or one DatasetReader) must not run concurrently (serial HDF5).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/snapshot_set.h"
#include "io/dataset_reader.h"
#include "linalg/linear_operator.h"
#include "linalg/randomized_svd.h"

namespace snaprom {

// R of the thin QR of a tall matrix given by blocks of rows (a streamed TSQR; Demmel, Grigori,
// Hoemmen, Langou 2012): rows are gathered below the current R, `buffer_rows` at a time, and reduced
// by a Householder QR. R is min(rows seen, n) × n, unique up to the signs of its rows; the singular
// values and right singular vectors of R are those of the whole matrix. Memory ≈ 16 n (n + buffer).
class TriangularAccumulator {
 public:
  TriangularAccumulator(Eigen::Index cols, Eigen::Index buffer_rows);
  void add(const Eigen::Ref<const Eigen::MatrixXd>& rows);  // any number of rows, `cols` columns
  Eigen::MatrixXd result();                                 // R (the accumulator is spent)

 private:
  void reduce();
  Eigen::Index n_, cap_, r_ = 0, f_ = 0;
  Eigen::MatrixXd W_;
};

struct StreamedOperatorOptions {
  // Snapshot columns held in memory at a time: memory ≈ 8 · n_x · chunk_columns bytes (256 columns
  // of n_x = 10^5 states = 200 MB). Larger chunks mean fewer, larger BLAS-3 products.
  Eigen::Index chunk_columns = 256;
  // false: X0 columns x_k − x̄; true: X1 columns x_{k+1} − x̄ (same pairs).
  bool successor = false;
  void validate() const;  // throws OptionError naming the field
};

// The columns contributed by one grid point: the X0 (or X1) columns of `runs`, minus `xbar`.
struct StreamedBlock {
  std::string point;              // id under /points
  std::vector<std::string> runs;  // run names, in this order
  Eigen::VectorXd xbar;           // n_x (the state trim subtracted)
  int skip = 0;                   // samples dropped at the start of every run
};

class StreamedSnapshotOperator final : public LinearOperator {
 public:
  // `reader` is not owned and must outlive the operator. Throws FileError for unknown points / runs,
  // runs without states or shorter than skip + 2 samples, and InputError for a wrong xbar size.
  StreamedSnapshotOperator(const DatasetReader& reader, std::vector<StreamedBlock> blocks,
                           const StreamedOperatorOptions& options = {});

  // Blocks for the given points (all points when empty) using the runs with one of `roles` and the
  // state trim of `snapshot` (file, first, mean — a streaming pass over the runs — or zero), as
  // SnapshotSet::build computes them.
  static std::vector<StreamedBlock> blocksFor(const DatasetReader& reader,
                                              const std::vector<std::string>& point_ids,
                                              const SnapshotOptions& snapshot,
                                              const std::vector<RunRole>& roles = {RunRole::training},
                                              const StreamedOperatorOptions& options = {});

  Eigen::Index rows() const override { return rows_; }
  Eigen::Index cols() const override { return cols_; }
  void apply(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> Y) const override;
  void applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                      Eigen::Ref<Eigen::MatrixXd> X) const override;
  // X = Aᵀ Y and Z = A X in one pass (one read of every column): per chunk c in file order
  // X_c = A_cᵀ Y, then Z += A_c X_c. The order of a power step that column chunks fuse (Y = A W
  // needs every chunk before AᵀY can start); used by TransposedStreamedOperator::applyNormal.
  // Counts one pass. X and Z are resized.
  void applyTransposeNormal(const Eigen::Ref<const Eigen::MatrixXd>& Y, Eigen::MatrixXd& X,
                            Eigen::MatrixXd& Z) const;

  // X0ᵀU and X1ᵀU of the same pairs (seed 003 eq. (3)) in one read of every run: X1 column k is
  // X0 column k + 1 within a run, so per chunk of pairs the c + 1 samples x_k … x_{k+c} − x̄ are
  // read once and one product gives both (chunks of chunk_columns − 1 pairs, at least 1: the
  // buffer stays within chunk_columns columns, 2 when chunk_columns = 1). This operator must be
  // the X0 one (successor false: InputError otherwise). Counts one pass. Results are resized.
  void applyTransposePairs(const Eigen::Ref<const Eigen::MatrixXd>& U, Eigen::MatrixXd& X0tU,
                           Eigen::MatrixXd& X1tU) const;

  // Triangular factor R of Aᵀ = Q R (min(N, n_x) × n_x, Q never formed) in one read: the columns of
  // A are rows of Aᵀ, gathered `buffer_rows` at a time below the current R and reduced by a
  // Householder QR (a streamed TSQR; Demmel, Grigori, Hoemmen, Langou 2012). The singular values and
  // right singular vectors of R are those of Aᵀ, i.e. Σ and the left vectors (POD modes) of A, as
  // in the in-memory IOROM (rom/iorom.cc). Memory ≈ 8 · n_x · 2 (n_x + buffer_rows) bytes.
  Eigen::MatrixXd transposeTriangularFactor(Eigen::Index buffer_rows) const;

  const std::vector<StreamedBlock>& blocks() const { return blocks_; }
  // First column of each block, plus the total at the end.
  const std::vector<Eigen::Index>& blockOffsets() const { return block_offsets_; }
  // Samples read from the file so far (for bandwidth accounting).
  long samplesRead() const { return samples_read_; }

 private:
  struct Segment {
    const RunInfo* run;
    std::size_t block;
    Eigen::Index first_sample, count, col;
  };
  template <typename F>
  void forEachChunk(F&& f) const;

  const DatasetReader& reader_;
  std::vector<StreamedBlock> blocks_;
  StreamedOperatorOptions options_;
  std::vector<Segment> segments_;
  std::vector<Eigen::Index> block_offsets_;
  Eigen::Index rows_ = 0, cols_ = 0;
  mutable long samples_read_ = 0;
};

// The view Aᵀ of a streamed snapshot matrix A (rows and columns swapped; not owned). Its
// applyNormal(W, Y, Z) — Y = AᵀW, Z = A Y, the fused power step of linalg/randomized_svd.h — is one
// pass over the file (applyTransposeNormal) instead of the two of A's own step. passes() are A's.
class TransposedStreamedOperator final : public LinearOperator {
 public:
  explicit TransposedStreamedOperator(const StreamedSnapshotOperator& A) : A_(A) {}
  Eigen::Index rows() const override { return A_.cols(); }
  Eigen::Index cols() const override { return A_.rows(); }
  void apply(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> Y) const override {
    A_.applyTranspose(X, Y);
  }
  void applyTranspose(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                      Eigen::Ref<Eigen::MatrixXd> X) const override {
    A_.apply(Y, X);
  }
  void applyNormal(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& Y,
                   Eigen::MatrixXd& Z) const override {
    A_.applyTransposeNormal(X, Y, Z);
  }
  long passes() const override { return A_.passes(); }

 private:
  const StreamedSnapshotOperator& A_;
};

// Randomized SVD of a streamed snapshot matrix A (n_x × N) computed as that of Aᵀ
// (TransposedStreamedOperator), U and V swapped back: the sketch spans the row space, range of
// Aᵀ(AAᵀ)^q Ω with Ω n_x × l, so the q + 1 fused steps read the file q + 1 times instead of
// 2q + 2 (same 2q + 2 products, same HMT 2011 eq. (1.11) error bound with exponent 1/(2q + 1);
// when the snapshot rank ≤ l both are exact to round-off). `passes` of the result are A's reads.
// The approximation is A Q Qᵀ = U Σ Vᵀ with Q spanning the sketched row space, so Uᵀ A = Σ Vᵀ
// holds only where the sketch is exact: projections Uᵀ X0 need a pass (applyTransposePairs).
SvdResult streamedRandomizedSvd(const StreamedSnapshotOperator& A, const RandomizedSvdOptions& options);

// Leading left singular vectors of a streamed A (n_x × N) to a tolerance: subspace iteration
// (HMT 2011 Alg. 4.4 with Rayleigh–Ritz every step, Saad 2011 Sec. 5.2) on an l = k + p column block,
// one read per step (applyTransposeNormal: X = AᵀQ, Z = A X). With B = QᵀA = Xᵀ = Ũ Σ Ṽᵀ the Ritz
// triplets are u_i = Q ũ_i, σ_i, v_i = ṽ_i; Aᵀu_i = σ_i v_i holds exactly, and the other residual
// r_i = A v_i − σ_i u_i = Z ũ_i / σ_i − σ_i Q ũ_i needs no further read. The a-posteriori estimate
// of the angle between span(u_1 … u_k) and the exact leading subspace is ‖[r_1 … r_k]‖_F / (σ_k −
// σ_{k+1}) (Wedin 1972, Ritz σ_{k+1}); stops when it is ≤ tolerance, after max_passes reads, or when
// it stagnates (no halving over 5 reads: the round-off floor); converged = estimate ≤ tolerance.
// Q ← orth(Z) for the next step.
struct SubspaceIterationOptions {
  Eigen::Index rank = 10;          // k
  Eigen::Index oversampling = 10;  // p
  double tolerance = 1e-10;
  int max_passes = 100;
  std::uint64_t seed = 20111212;
  void validate() const;  // OptionError naming the field
};
struct SubspaceIterationResult {
  Eigen::MatrixXd U;                     // n_x × k Ritz vectors
  Eigen::VectorXd S;                     // all l Ritz values, decreasing
  double residual = 0.0;                 // max_{i ≤ k} ‖r_i‖ / σ_i of the last step
  std::vector<double> residual_history;  // per read
  long passes = 0;
  bool converged = false;
};
SubspaceIterationResult streamedSubspaceIteration(const StreamedSnapshotOperator& A,
                                                  const SubspaceIterationOptions& options);

}  // namespace snaprom
