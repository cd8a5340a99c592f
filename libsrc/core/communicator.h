#pragma once
// Process group of a distributed fit (issue 15): rank / size and the few collectives the row-
// distributed algorithms need (rom/distributed_fit.h), so that algorithm code never includes MPI.
// SerialCommunicator (one process) is always available; the MPI one exists when the library is
// built with SNAPROM_WITH_MPI and the program runs under mpirun (ParallelSession).
// Determinism: every reduction gathers the contributions to rank 0, sums them in rank order and
// broadcasts the sum, so the result is bitwise the same on every rank and for a given rank count
// does not depend on message timing (MPI_Allreduce leaves the summation order to the library).
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"

namespace snaprom {

// Thrown with the same message on every rank (after Communicator::agree), so that a program may end
// every rank alike instead of aborting the others.
class CollectiveError : public InputError {
 public:
  explicit CollectiveError(const std::string& what) : InputError(what) {}
};

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // True for a communicator of an MPI run (also with one rank): the fit takes the distributed path.
  virtual bool distributed() const = 0;
  // A += Σ_other ranks A (same shape everywhere), summed in rank order on rank 0, then broadcast.
  virtual void allreduceSum(Eigen::Ref<Eigen::MatrixXd> A) const = 0;
  // A of `root` to every rank (resized on the receivers).
  virtual void broadcast(Eigen::MatrixXd& A, int root = 0) const = 0;
  virtual void broadcast(std::string& s, int root = 0) const = 0;
  // Every rank's A (same column count, any row count) stacked by rank on every rank.
  virtual Eigen::MatrixXd allgatherRows(const Eigen::Ref<const Eigen::MatrixXd>& A) const = 0;
  // Row blocks stacked by rank on `root` (empty matrix elsewhere).
  virtual Eigen::MatrixXd gatherRows(const Eigen::Ref<const Eigen::MatrixXd>& A, int root = 0) const = 0;
  // Agreement before any collective that could block: every rank passes its local error message
  // ("" = success). Returns "" when every rank succeeded, else the message of the lowest failing
  // rank, the same on every rank ("rank r of P: " prefixed when only some ranks failed).
  virtual std::string agree(const std::string& local_error) const = 0;
};

// One process: reductions are the identity.
class SerialCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  bool distributed() const override { return false; }
  void allreduceSum(Eigen::Ref<Eigen::MatrixXd>) const override {}
  void broadcast(Eigen::MatrixXd&, int) const override {}
  void broadcast(std::string&, int) const override {}
  Eigen::MatrixXd allgatherRows(const Eigen::Ref<const Eigen::MatrixXd>& A) const override { return A; }
  Eigen::MatrixXd gatherRows(const Eigen::Ref<const Eigen::MatrixXd>& A, int) const override { return A; }
  std::string agree(const std::string& local_error) const override { return local_error; }
};

// MPI_Init in the constructor and MPI_Finalize in the destructor when the library has MPI and the
// process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE / PMI_SIZE / PMIX_RANK set);
// otherwise nothing. At most one per process (the program's main).
class ParallelSession {
 public:
  ParallelSession(int* argc, char*** argv);
  ~ParallelSession();
  ParallelSession(const ParallelSession&) = delete;
  ParallelSession& operator=(const ParallelSession&) = delete;
  bool active() const { return active_; }
  // Started by an MPI launcher with more than one process but built without SNAPROM_WITH_MPI: every
  // process would run the whole serial program (a program should refuse to).
  bool launchedWithoutMpi() const { return launched_without_mpi_; }
  // MPI_Abort of every rank with `code` (a program's way out when an error happened on this rank
  // only and the others may wait in a collective); returns when no session is active.
  void abortAll(int code) const;

 private:
  bool active_ = false;
  bool launched_without_mpi_ = false;
};

// The world communicator: MPI_COMM_WORLD while a ParallelSession is active, else a serial one.
const Communicator& worldCommunicator();
// Whether this build has MPI support (SNAPROM_WITH_MPI).
bool builtWithMpi();

// Rows [first, first + count) of n split over `size` ranks as evenly as possible (the first n % size
// ranks hold one row more).
struct RowBlock {
  Eigen::Index first = 0, count = 0;
};
RowBlock evenRowBlock(Eigen::Index n, int rank, int size);

}  // namespace snaprom
