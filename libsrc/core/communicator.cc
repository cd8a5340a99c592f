#include "core/communicator.h"

#include <algorithm>
#include <cstdlib>

#ifdef SNAPROM_WITH_MPI
// The C interface only (OpenMPI's and MPICH's deprecated C++ bindings need their own library).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace snaprom {

RowBlock evenRowBlock(Eigen::Index n, int rank, int size) {
  const Eigen::Index q = n / size, r = n % size;
  RowBlock b;
  b.first = rank * q + std::min<Eigen::Index>(rank, r);
  b.count = q + (rank < r ? 1 : 0);
  return b;
}

bool builtWithMpi() {
#ifdef SNAPROM_WITH_MPI
  return true;
#else
  return false;
#endif
}

namespace {

const SerialCommunicator kSerial;

#ifdef SNAPROM_WITH_MPI
class MpiCommunicator final : public Communicator {
 public:
  int rank() const override {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
  int size() const override {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
  }
  bool distributed() const override { return true; }

  void allreduceSum(Eigen::Ref<Eigen::MatrixXd> A) const override {
    // Fixed order: gather to rank 0, sum by rank, broadcast (see the header).
    const int n = static_cast<int>(A.size()), p = size(), me = rank();
    Eigen::MatrixXd own = A;  // contiguous
    Eigen::MatrixXd all;
    if (me == 0) all.resize(n, p);
    MPI_Gather(own.data(), n, MPI_DOUBLE, me == 0 ? all.data() : nullptr, n, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (me == 0) {
      Eigen::Map<Eigen::VectorXd> s(own.data(), n);
      s = all.col(0);
      for (int q = 1; q < p; ++q) s += all.col(q);
    }
    MPI_Bcast(own.data(), n, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    A = own;
  }

  void broadcast(Eigen::MatrixXd& A, int root) const override {
    long dims[2] = {static_cast<long>(A.rows()), static_cast<long>(A.cols())};
    MPI_Bcast(dims, 2, MPI_LONG, root, MPI_COMM_WORLD);
    if (rank() != root) A.resize(dims[0], dims[1]);
    MPI_Bcast(A.data(), static_cast<int>(A.size()), MPI_DOUBLE, root, MPI_COMM_WORLD);
  }

  void broadcast(std::string& s, int root) const override {
    long n = static_cast<long>(s.size());
    MPI_Bcast(&n, 1, MPI_LONG, root, MPI_COMM_WORLD);
    if (rank() != root) s.resize(static_cast<std::size_t>(n));
    if (n > 0) MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, root, MPI_COMM_WORLD);
  }

  Eigen::MatrixXd allgatherRows(const Eigen::Ref<const Eigen::MatrixXd>& A) const override {
    Eigen::MatrixXd all = gatherRows(A, 0);
    broadcast(all, 0);
    return all;
  }

  Eigen::MatrixXd gatherRows(const Eigen::Ref<const Eigen::MatrixXd>& A, int root) const override {
    // Row-major transfer (rows of one rank are contiguous in the stacked result).
    const int p = size(), me = rank();
    const long cols = A.cols();
    std::vector<int> counts(p), displs(p);
    const int mine = static_cast<int>(A.rows());
    MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD);
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const RowMajor own = A;
    RowMajor all;
    long total = 0;
    if (me == root) {
      for (int q = 0; q < p; ++q) {
        displs[q] = static_cast<int>(total * cols);
        total += counts[q];
        counts[q] = static_cast<int>(counts[q] * cols);
      }
      all.resize(total, cols);
    }
    MPI_Gatherv(own.data(), static_cast<int>(own.size()), MPI_DOUBLE, me == root ? all.data() : nullptr,
                counts.data(), displs.data(), MPI_DOUBLE, root, MPI_COMM_WORLD);
    if (me != root) return Eigen::MatrixXd();
    return Eigen::MatrixXd(all);
  }

  std::string agree(const std::string& local_error) const override {
    // The lowest failing rank (size() when none) by MPI_MIN, then its message by broadcast.
    const int p = size(), me = rank();
    int mine = local_error.empty() ? p : me, first = p;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == p) return "";
    int failed = local_error.empty() ? 0 : 1, failures = 0;
    MPI_Allreduce(&failed, &failures, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
    std::string msg = local_error;
    broadcast(msg, first);
    // The rank is named when only some failed (a file one node cannot read, a NaN in its rows).
    return failures < p ? "rank " + std::to_string(first) + " of " + std::to_string(p) + ": " + msg : msg;
  }
};

const MpiCommunicator kMpi;
bool g_mpi_active = false;

bool launchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}
#endif

}  // namespace

ParallelSession::ParallelSession(int* argc, char*** argv) {
#ifdef SNAPROM_WITH_MPI
  int already = 0;
  MPI_Initialized(&already);
  if (!already && launchedByMpi()) {
    MPI_Init(argc, argv);
    active_ = g_mpi_active = true;
  }
#else
  (void)argc;
  (void)argv;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* n = std::getenv(v); n && std::atoi(n) > 1) launched_without_mpi_ = true;
#endif
}

ParallelSession::~ParallelSession() {
#ifdef SNAPROM_WITH_MPI
  if (active_) {
    g_mpi_active = false;
    MPI_Finalize();
  }
#endif
}

void ParallelSession::abortAll(int code) const {
#ifdef SNAPROM_WITH_MPI
  if (active_) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

const Communicator& worldCommunicator() {
#ifdef SNAPROM_WITH_MPI
  if (g_mpi_active) return kMpi;
#endif
  return kSerial;
}

}  // namespace snaprom
