#pragma once
// One threading policy for the whole program (issue 14): OpenMP threads do the parallel work, and
// BLAS never runs a second pool of threads beside them.
//  * OpenBLAS built with pthreads (Debian's default alternative): after each call its workers
//    busy-wait (sched_yield) for ~0.1 s, against the OpenMP workers on the same cores — 45 % of the
//    CPU time of a FlexWing fit sweep was such spinning. BLAS therefore runs on one thread while the
//    policy is in force, and the OpenMP regions (per point, per block, the skinny-product kernel)
//    are the parallelism. A side effect that matters: every BLAS call then has the round-off of the
//    serial BLAS whatever the thread counts, so results do not depend on --threads.
//  * OpenBLAS built for OpenMP (openblas_get_parallel() == 2): BLAS shares libgomp's pool — serial
//    inside an OpenMP region, parallel outside — so there is no second pool; nothing is changed (its
//    openblas_set_num_threads would also change the OpenMP thread count).
//  * serial OpenBLAS, another BLAS, or none (SNAPROM_USE_BLAS=OFF): nothing to do.
// The policy is scoped (SerialBlas) so that a host process (Python with NumPy sharing the same
// OpenBLAS) gets its own threading back when the library returns; the snaprom program applies it
// once for its whole run (applyThreadingPolicy).
#include <string>

namespace snaprom {

enum class BlasThreading { kNotOpenBlas, kSequential, kPthreads, kOpenMp };

struct ThreadingState {
  int openmp_threads = 1;  // omp_get_max_threads()
  int blas_threads = 1;    // openblas_get_num_threads() (1 when not OpenBLAS)
  BlasThreading blas = BlasThreading::kNotOpenBlas;
  std::string summary() const;  // e.g. "2 OpenMP threads, OpenBLAS (pthreads) on 1 thread"
};

ThreadingState threadingState();

// The program-wide form: sets the OpenMP thread count when threads > 0 and puts BLAS on one thread
// when it runs its own pthreads pool (see above). Idempotent.
void applyThreadingPolicy(int threads = 0);

// The scoped form: the policy while a SerialBlas lives, the previous BLAS thread count restored on
// destruction. Held by the library's parallel entry points (parallelFor, the fits, the data
// generator) and around calls whose round-off must be that of the serial BLAS.
class SerialBlas {
 public:
  SerialBlas();
  ~SerialBlas();
  SerialBlas(const SerialBlas&) = delete;
  SerialBlas& operator=(const SerialBlas&) = delete;

 private:
  int saved_ = 0;
};

}  // namespace snaprom
