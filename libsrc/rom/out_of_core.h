#pragma once
// Out-of-core IOROM and BMD fits (docs/design.md §3, §12; issue 8): the runs stay in the HDF5 dataset file
// and are read in chunks of columns (io/streamed_operator.h) by every pass, so memory is bounded by the
// randomized-SVD sketch, the chunk and the n_x × n_z results, not by n_x · n_s · n_g.
//   IOROM (seed 003 eqs. (9)–(13), (21)): Q from the randomized SVD (HMT 2011) of the stacked X0
//     operator, computed on X0ᵀ so that each power step is one read of the file (q + 1 reads,
//     io/streamed_operator.h streamedRandomizedSvd); QᵀX0 and QᵀX1 from one more read
//     (applyTransposePairs); the regressions as in rom/iorom.h.
//   BMD (seed 003 Algorithm 1) with the identified-model Gramians of gramian/model_gramian.h: per
//     point a randomized SVD of X0_j gives Q_j (r_g columns), one more read Q_jᵀX0_j, Q_jᵀX1_j; the Gramian
//     factors stay in the r_g coordinates (L_c = Q_j L_c,r), so H_j = L_c,rᵀ L_o,r, the blocks
//     Q_j sv(L_c,r Ũ), W_j = Q_j L_o,r Q R⁻ᵀ and W_jᵀX_j = (L_o,r Q R⁻ᵀ)ᵀ Q_jᵀX_j need no further
//     pass over the data. Q_j are kept in a temporary file between the two stages.
// When the snapshot matrices have rank ≤ sketch size (or a clear gap), the randomized range is exact
// to round-off and the models equal the in-memory fits (tests/rom/out_of_core_test.cc: 1e-10).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gramian/dataset_gramians.h"
#include "gramian/model_gramian.h"
#include "io/dataset_reader.h"
#include "io/streamed_operator.h"
#include "rom/bmd.h"
#include "rom/iorom.h"

namespace snaprom {

// How the out-of-core fits get a POD basis (IOROM's stacked basis, the identified-model Gramians'
// per-point bases): `exact` = streamed TSQR of X0ᵀ and the SVD of its n_x × n_x factor, the
// in-memory fit's arithmetic (one read; needs ≈ 64 n_x² bytes); `iterated` = subspace iteration to
// svd_tolerance (streamedSubspaceIteration: one read per step, ≈ 8 n_x (4l) + 16 N l bytes);
// `automatic` = exact when it fits under the memory limit (without a limit: when its working set is
// at most exact_svd_bytes), else iterated.
enum class OutOfCoreSvdRoute { automatic, exact, iterated };
const char* toString(OutOfCoreSvdRoute r);
OutOfCoreSvdRoute outOfCoreSvdRouteFromString(const std::string& s);  // automatic|exact|iterated

struct OutOfCoreOptions {
  // Target for the peak resident memory of the whole process, in bytes (0: none). The chunk size
  // is chosen so that the current RSS + the planned working set + chunk buffers stay below it;
  // InputError when even one column per chunk does not fit.
  std::size_t memory_limit = 0;
  // Snapshot columns read per chunk; 0 = from memory_limit (256 without a limit). Larger chunks
  // mean fewer, larger BLAS-3 products; the cost per pass is one read of the data either way.
  Eigen::Index chunk_columns = 0;
  Eigen::Index max_chunk_columns = 2048;  // cap of the automatic choice
  // Allowance for memory the plan does not itemise (HDF5 chunk caches, BLAS packing buffers,
  // allocator slack), counted with the working set. Measured: ≈ 2–4 MiB on Linux / OpenBLAS.
  std::size_t reserve_bytes = std::size_t(8) << 20;
  // Randomized SVD (linalg/randomized_svd.h): oversampling p, power iterations q, seed.
  Eigen::Index oversampling = 10;
  int power_iterations = 2;
  std::uint64_t seed = 20111212;
  SnapshotOptions snapshot;  // trims, output lag, skip (usually snapshotOptionsFromAttributes)
  RunRole role = RunRole::training;
  // Folder of the temporary file holding the Gramian factors by row blocks (BMD); empty = system
  // temp dir.
  std::string temp_dir;
  // POD route (see OutOfCoreSvdRoute) and the iterated route's stopping rule: the a-posteriori
  // estimate ‖[r_1 … r_k]‖_F / (σ_k − σ_{k+1}) of the angle between the Ritz subspace and the exact
  // POD subspace (streamedSubspaceIteration). The default 1e-10 keeps the predictions within 1e-8
  // of the exact basis' on the test configurations (tests/tools/fit_out_of_core_plant_*).
  OutOfCoreSvdRoute svd_route = OutOfCoreSvdRoute::automatic;
  double svd_tolerance = 1e-10;
  int max_svd_passes = 100;
  std::size_t exact_svd_bytes = std::size_t(2) << 30;
  // Working set of the BMD row-block passes over the stored Gramian factors (rows × (m_c + m_o)
  // doubles); 0 = the chunk's bytes.
  std::size_t row_block_bytes = 0;
  void validate() const;  // OptionError naming field, value and rule
};

// What the planner chose and what the fit used (for the CLI's output and --json).
struct OutOfCoreReport {
  Eigen::Index chunk_columns = 0;
  std::size_t memory_limit = 0;    // as given (0: none)
  std::size_t baseline_bytes = 0;  // RSS when the fit started
  std::size_t planned_bytes = 0;   // working set estimate without the chunk buffer
  std::size_t chunk_bytes = 0;     // 8 · n_x · chunk_columns
  std::size_t dataset_bytes = 0;   // 8 · n_x · (all samples of the training runs)
  long passes = 0;        // passes over the whole snapshot data (state samples read / columns, X0 and X1)
  long samples_read = 0;  // state samples read from the file
  std::size_t peak_rss_bytes = 0;                       // getrusage after the fit
  std::vector<Eigen::VectorXd> sketch_singular_values;  // of every POD (basis first)
  // POD route: "exact" (streamed TSQR) or "iterated" (subspace iteration), "" when none was needed
  // (BMD with run or model Gramians); reads it took over all PODs, and for the iterated route the
  // largest a-posteriori residual estimate and whether every iteration met svd_tolerance.
  std::string svd_route;
  long svd_passes = 0;
  double svd_residual = -1.0;
  bool svd_converged = true;
  // BMD: the Gramian source used and why (chooseGramianSource, the in-memory rule); reads of the
  // Gramian runs (the runs source: one) and row-block passes over the stored factors.
  std::string gramian_source, gramian_reason;
  long gramian_run_passes = 0;
  long factor_passes = 0;
  Eigen::Index row_block_rows = 0;
  std::string summary() const;
};

// Chunk size for a working set of `planned_bytes` on top of the current RSS (see memory_limit).
Eigen::Index chooseChunkColumns(const OutOfCoreOptions& options, Eigen::Index nx, std::size_t planned_bytes,
                                std::size_t baseline_bytes, Eigen::Index total_columns);

// Bytes the in-memory fit of the runs with `role` needs beyond the process's RSS: readDataset holds
// every run (all signals), RomData the X0 and X1 of the training runs, the stacked SVD a copy of X0
// and its U. Compared with a memory limit to decide whether to fit out of core.
std::size_t inMemoryFitBytes(const DatasetReader& reader, RunRole role);

// IOROM at every order in `orders` from one randomized SVD at the largest order. Throws InputError
// when an order exceeds the numerical rank of the sketch, FileError for bad files.
RomSweep fitIoromOutOfCore(const DatasetReader& reader, const IoromOptions& options,
                           const std::vector<int>& orders, const OutOfCoreOptions& ooc,
                           OutOfCoreReport* report = nullptr);

// BMD at every order with the Gramian source of `gramian.source`, resolved by chooseGramianSource
// (the in-memory rule; readerHasGramianRuns): impulse + adjoint or initial-state runs, the stored
// operators, or the identified model (order `gramian.identified.order`, max(n_z + 10, 40) when 0)
// on an exact or iterated POD of each point. The factors are written by row blocks to a temporary
// file; H_j = Σ_blocks L_c,bᵀ L_o,b, L_c Ũ, L_oᵀV and W_j = L_o Q R⁻ᵀ are accumulated block by block,
// then W_jᵀX0_j, W_jᵀX1_j in one read of the training runs: the in-memory fit's arithmetic. Throws
// as fitBmdSweep / gramiansForDataset do; InputError before any work when the plan exceeds the
// memory limit.
RomSweep fitBmdOutOfCore(const DatasetReader& reader, const BmdOptions& options,
                         const DatasetGramianOptions& gramian, const std::vector<int>& orders,
                         const OutOfCoreOptions& ooc, OutOfCoreReport* report = nullptr);

// chooseGramianSource's "every point has runs" from the file's structure (roles, has_x).
bool readerHasGramianRuns(const DatasetReader& reader);

namespace internal {
// The snapshot set of every point without states (U0, U1, Y0 and the u / y trims as
// SnapshotSet::build makes them, trim.x = the operator block's x̄): what the regressions need.
std::vector<SnapshotSet> stateFreeSnapshotSets(const DatasetReader& reader, const OutOfCoreOptions& ooc,
                                               const std::vector<Eigen::VectorXd>& xbar);
// Pairs per point of the runs with ooc.role after ooc.snapshot.skip; bytes of all their states.
std::vector<Eigen::Index> pairsPerPoint(const DatasetReader& reader, const OutOfCoreOptions& ooc);
std::size_t stateBytes(const DatasetReader& reader, const OutOfCoreOptions& ooc);
// Report with the limit, the baseline RSS (now), the dataset size and the chunk chosen for a
// working set of `planned` bytes (chooseChunkColumns; at most `max_columns` per chunk).
OutOfCoreReport planReport(const DatasetReader& reader, const OutOfCoreOptions& ooc, std::size_t planned,
                           Eigen::Index max_columns);
// The operator blocks (runs with ooc.role, state trims x̄_j as ooc.snapshot says) and the
// state-free snapshot sets of every point; the trims' streaming pass is timed as "trims".
struct StreamedPoints {
  std::vector<StreamedBlock> blocks;
  std::vector<SnapshotSet> sets;
};
StreamedPoints streamedPoints(const DatasetReader& reader, const OutOfCoreOptions& ooc,
                              Eigen::Index chunk_columns, Timings& timings);
// Grid of the reader's points (parameter names when they match).
Grid gridOf(const DatasetReader& reader);
// The POD of one streamed X0 (leading k vectors) by the route `exact` (true) or iterated.
struct StreamedPod {
  Eigen::MatrixXd U;       // n_x × k
  Eigen::VectorXd S;       // every singular value computed (exact: min(n_x, N); iterated: l Ritz values)
  int numerical_rank = 0;  // count of S above max(n_x, N) · ε · S(0)
  long passes = 0;
  double residual = -1.0;  // iterated: a-posteriori estimate
  bool converged = true;
};
StreamedPod streamedPod(const StreamedSnapshotOperator& X0, Eigen::Index k, bool exact,
                        const OutOfCoreOptions& ooc);
// Working set of the two routes for n_x states, N columns and k vectors.
std::size_t exactPodBytes(Eigen::Index nx);
std::size_t iteratedPodBytes(Eigen::Index nx, Eigen::Index N, Eigen::Index k, Eigen::Index p);
// The route: ooc.svd_route, or for automatic exact when baseline + other + exactPodBytes fits under
// the limit (exact_svd_bytes without one). InputError when `exact` was requested and does not fit.
bool chooseExactPod(const OutOfCoreOptions& ooc, Eigen::Index nx, std::size_t baseline, std::size_t other);
// Adds the POD's figures to the report (route, passes, worst residual, convergence).
void recordPod(const StreamedPod& pod, bool exact, OutOfCoreReport& rep, Warnings& warnings,
               const std::string& what, const OutOfCoreOptions& ooc);
}  // namespace internal

}  // namespace snaprom
