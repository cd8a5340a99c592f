#include "core/parallel_for.h"

#include <exception>
#include <vector>

#include "core/threading.h"

namespace snaprom {

void parallelFor(std::size_t n, const std::function<void(std::size_t)>& f) {
  std::vector<std::exception_ptr> errors(n);
  const long count = static_cast<long>(n);
  {
    const SerialBlas serial;
#pragma omp parallel for schedule(dynamic)
    for (long j = 0; j < count; ++j) {
      try {
        f(static_cast<std::size_t>(j));
      } catch (...) {
        errors[static_cast<std::size_t>(j)] = std::current_exception();
      }
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace snaprom
