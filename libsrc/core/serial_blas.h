#pragma once
// One OpenBLAS thread while a SerialBlas lives (the previous count is restored on destruction), for
// loops whose iterations run in parallel (OpenMP) and call BLAS/LAPACK: pthread OpenBLAS workers
// would otherwise spin (sched_yield) against the OpenMP workers, and each iteration's round-off is
// then that of the serial BLAS whatever the thread counts. No-op when OpenBLAS is not linked.

namespace snaprom {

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
