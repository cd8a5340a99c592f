// The threading policy (core/threading.h, issue 14): BLAS on one thread while the library's OpenMP
// regions run, the host's BLAS thread count restored afterwards, and OpenMP itself left alone.
#include "core/threading.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>

#include "core/parallel_for.h"

// Strong references: with SNAPROM_USE_BLAS the build links OpenBLAS (cmake/SnapromDependencies.cmake),
// and these make sure this test process loads it, as every fit does through Eigen's BLAS calls.
#ifdef EIGEN_USE_BLAS
extern "C" {
void openblas_set_num_threads(int);
int openblas_get_num_threads(void);
}
#else
extern "C" {
void openblas_set_num_threads(int) __attribute__((weak));
int openblas_get_num_threads(void) __attribute__((weak));
}
#endif

namespace snaprom {
namespace {

#ifdef EIGEN_USE_BLAS
TEST(Threading, OpenBlasIsRecognised) {
  EXPECT_NE(threadingState().blas, BlasThreading::kNotOpenBlas)
      << "built with OpenBLAS (SNAPROM_USE_BLAS), but the policy does not see it: " << threadingState().summary()
      << " (" << openblas_get_num_threads() << " BLAS threads)";
}
#endif

TEST(Threading, PolicyPutsAPthreadsBlasOnOneThread) {
  const ThreadingState before = threadingState();
  if (before.blas != BlasThreading::kPthreads) GTEST_SKIP() << "not a pthreads OpenBLAS: " << before.summary();
  openblas_set_num_threads(2);
  if (openblas_get_num_threads() < 2) GTEST_SKIP() << "OpenBLAS capped at one thread on this machine";
  applyThreadingPolicy();
  EXPECT_EQ(threadingState().blas_threads, 1);
  EXPECT_EQ(threadingState().openmp_threads, before.openmp_threads);  // OpenMP untouched
  openblas_set_num_threads(before.blas_threads);
}

TEST(Threading, SerialBlasIsScopedAndRestoresTheHostsCount) {
  if (threadingState().blas != BlasThreading::kPthreads) GTEST_SKIP() << threadingState().summary();
  const int saved = openblas_get_num_threads();
  openblas_set_num_threads(2);
  const int host = openblas_get_num_threads();
  if (host < 2) GTEST_SKIP() << "OpenBLAS capped at one thread on this machine";
  {
    const SerialBlas serial;
    EXPECT_EQ(openblas_get_num_threads(), 1);
    {
      const SerialBlas nested;  // nested scopes (a fit inside a study) keep one thread
      EXPECT_EQ(openblas_get_num_threads(), 1);
    }
    EXPECT_EQ(openblas_get_num_threads(), 1);
  }
  EXPECT_EQ(openblas_get_num_threads(), host);
  openblas_set_num_threads(saved);
}

// The policy must not cost the OpenMP parallelism: parallelFor's iterations run on every OpenMP
// thread (a BLAS built for OpenMP would set the OpenMP count too if its thread count were changed).
TEST(Threading, ParallelForKeepsEveryOpenMpThread) {
  const int threads = omp_get_max_threads();
  if (threads < 2) GTEST_SKIP() << "one OpenMP thread on this machine";
  std::atomic<int> widest{0};
  parallelFor(64, [&](std::size_t) {
    const int n = omp_get_num_threads();
    int w = widest.load();
    while (n > w && !widest.compare_exchange_weak(w, n)) {
    }
  });
  EXPECT_EQ(widest.load(), threads);
  EXPECT_EQ(omp_get_max_threads(), threads);
}

TEST(Threading, SummaryNamesTheThreads) {
  const std::string s = threadingState().summary();
  EXPECT_NE(s.find("OpenMP thread"), std::string::npos) << s;
}

}  // namespace
}  // namespace snaprom
