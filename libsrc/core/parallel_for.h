#pragma once
// Independent iterations in parallel with deterministic results and exceptions carried out of the
// OpenMP region (an exception must not leave a parallel region: std::terminate).
#include <cstddef>
#include <functional>

namespace snaprom {

// Runs f(j) for j = 0 … n−1 in parallel (OpenMP, dynamic schedule) with one OpenBLAS thread while
// they run (core/threading.h: no oversubscription, each iteration's round-off that of the serial
// BLAS). The iterations must write only their own outputs, so the results do not depend on the
// thread count. Every iteration runs; then the exception of the lowest j that threw, if any, is
// rethrown.
void parallelFor(std::size_t n, const std::function<void(std::size_t)>& f);

}  // namespace snaprom
