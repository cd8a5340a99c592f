#include "core/threading.h"

#include <omp.h>

#include <sstream>

#if defined(__GNUC__) && !defined(_WIN32)
// Weak: null when OpenBLAS is not linked (SNAPROM_USE_BLAS=OFF or another BLAS).
extern "C" {
void openblas_set_num_threads(int) __attribute__((weak));
int openblas_get_num_threads(void) __attribute__((weak));
int openblas_get_parallel(void) __attribute__((weak));
}
#define SNAPROM_WEAK_OPENBLAS 1
#endif

namespace snaprom {
namespace {

BlasThreading blasKind() {
#ifdef SNAPROM_WEAK_OPENBLAS
  if (!openblas_set_num_threads || !openblas_get_num_threads || !openblas_get_parallel)
    return BlasThreading::kNotOpenBlas;
  switch (openblas_get_parallel()) {
    case 0: return BlasThreading::kSequential;
    case 1: return BlasThreading::kPthreads;
    default: return BlasThreading::kOpenMp;
  }
#else
  return BlasThreading::kNotOpenBlas;
#endif
}

int blasThreads() {
#ifdef SNAPROM_WEAK_OPENBLAS
  if (openblas_get_num_threads) return openblas_get_num_threads();
#endif
  return 1;
}

void setBlasThreads(int n) {
#ifdef SNAPROM_WEAK_OPENBLAS
  if (openblas_set_num_threads) openblas_set_num_threads(n);
#else
  (void)n;
#endif
}

}  // namespace

std::string ThreadingState::summary() const {
  std::ostringstream s;
  s << openmp_threads << " OpenMP thread" << (openmp_threads == 1 ? "" : "s") << ", ";
  switch (blas) {
    case BlasThreading::kNotOpenBlas: s << "BLAS not OpenBLAS"; break;
    case BlasThreading::kSequential: s << "OpenBLAS (sequential build)"; break;
    case BlasThreading::kPthreads: s << "OpenBLAS (pthreads) on " << blas_threads << " thread"
                                     << (blas_threads == 1 ? "" : "s"); break;
    case BlasThreading::kOpenMp: s << "OpenBLAS (OpenMP build, shares the OpenMP threads)"; break;
  }
  return s.str();
}

ThreadingState threadingState() {
  ThreadingState t;
  t.openmp_threads = omp_get_max_threads();
  t.blas = blasKind();
  t.blas_threads = blasThreads();
  return t;
}

void applyThreadingPolicy(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  if (blasKind() == BlasThreading::kPthreads && blasThreads() != 1) setBlasThreads(1);
}

SerialBlas::SerialBlas() {
  if (blasKind() != BlasThreading::kPthreads) return;
  saved_ = blasThreads();
  if (saved_ != 1) setBlasThreads(1);
}

SerialBlas::~SerialBlas() {
  if (saved_ > 1) setBlasThreads(saved_);
}

}  // namespace snaprom
