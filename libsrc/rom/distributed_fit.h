#pragma once
// Distributed IOROM and BMD fits (issue 15): the state dimension is split by rows over the ranks of a
// Communicator (core/communicator.h); each rank reads only its rows [r0, r1) of every run's states
// (io/dataset_reader.h readStateRows, one hyperslab per run) and holds the same rows of the bases.
// Products with the tall blocks are local GEMMs plus one fixed-order reduction of the small result;
// the tall QR/SVDs are a two-level TSQR (local Householder QR, QR of the stacked R factors on rank 0,
// Demmel, Grigori, Hoemmen, Langou 2012) followed by the SVD of the small triangular factor. The
// per-point regressions (seed 003 eq. (21)) work on replicated small data, identically on every rank.
//   IOROM: Q = leading left singular vectors of the stacked X0 (tallSvd), QᵀX0_j, QᵀX1_j, Qᵀx̄_j.
//   BMD (seed 003 Algorithm 1), Gramian source `runs` with impulse + adjoint runs: H_j = Σ_ranks
//     L_c,locᵀ L_o,loc, the blocks sv(L_c Ũ_j), V = sv([…]), W_j = L_o Q R⁻ᵀ from the QR of the
//     reduced L_oᵀV, then W_jᵀX0_j, W_jᵀX1_j, W_jᵀx̄_j.
// The models equal the single-process fits to round-off for any rank count and split (the factors
// are not compressed to n_x columns as in memory: BMD is invariant under L → L Q). Rank 0 receives
// the full V (and W_j) to write the model file; the other ranks' models carry their own rows only.
// Every failure is raised on all ranks alike (CollectiveError), never left to block a collective.
#include <string>
#include <vector>

#include "core/communicator.h"
#include "core/error.h"
#include "gramian/dataset_gramians.h"
#include "rom/bmd.h"
#include "rom/iorom.h"

namespace snaprom {

struct DistributedFitOptions {
  SnapshotOptions snapshot;  // trims, output lag, skip (usually snapshotOptionsFromAttributes)
  RunRole role = RunRole::training;
};

// What each rank held and exchanged (for the CLI's --json and the cost model of bench/).
struct DistributedReport {
  int ranks = 1;
  Eigen::Index nx = 0, row_first = 0, row_count = 0;  // this rank's rows
  long reductions = 0;         // collective calls (reductions, gathers, broadcasts) on this rank
  double reduced_doubles = 0;  // doubles this rank contributed to them
  std::string gramian_source, gramian_reason;  // BMD
  std::string summary() const;
};

// IOROM (stacked basis) at every order in `orders` from one distributed POD. Throws CollectiveError
// for everything that fails (file, sizes, orders above the numerical rank, more ranks than states).
RomSweep fitIoromDistributed(const Communicator& comm, const std::string& dataset_file,
                             const IoromOptions& options, const std::vector<int>& orders,
                             const DistributedFitOptions& dist, DistributedReport* report = nullptr);

// BMD at every order with the Gramian source `runs` (impulse + adjoint runs at every point; what
// `automatic` resolves to on such files). Other sources: CollectiveError naming the source.
RomSweep fitBmdDistributed(const Communicator& comm, const std::string& dataset_file,
                           const BmdOptions& options, const DatasetGramianOptions& gramian,
                           const std::vector<int>& orders, const DistributedFitOptions& dist,
                           DistributedReport* report = nullptr);

namespace internal {
// Leading k left singular vectors (this rank's rows), all min(M, N) singular values of the row-
// distributed A (rows of every rank stacked by rank), by TSQR + SVD of the R factor; S on every rank.
struct TallSvd {
  Eigen::MatrixXd U;  // local rows × k
  Eigen::VectorXd S;
};
TallSvd tallSvd(const Communicator& comm, const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index k,
                DistributedReport* report = nullptr);
}  // namespace internal

}  // namespace snaprom
