#include "core/serial_blas.h"

#if defined(__GNUC__) && !defined(_WIN32)
// Weak: null when OpenBLAS is not linked (SNAPROM_USE_BLAS=OFF or another BLAS).
extern "C" {
void openblas_set_num_threads(int) __attribute__((weak));
int openblas_get_num_threads(void) __attribute__((weak));
}
#define SNAPROM_WEAK_OPENBLAS 1
#endif

namespace snaprom {

SerialBlas::SerialBlas() {
#ifdef SNAPROM_WEAK_OPENBLAS
  if (openblas_set_num_threads && openblas_get_num_threads) {
    saved_ = openblas_get_num_threads();
    if (saved_ > 1) openblas_set_num_threads(1);
  }
#endif
}

SerialBlas::~SerialBlas() {
#ifdef SNAPROM_WEAK_OPENBLAS
  if (saved_ > 1) openblas_set_num_threads(saved_);
#endif
}

}  // namespace snaprom
