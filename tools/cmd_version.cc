// `snaprom version`: version and build configuration (linked libraries, threads).
#include <omp.h>

#include <H5public.h>
#include <Eigen/Core>
#include <iostream>

#include "command.h"
#include "core/threading.h"

namespace snaprom::cli {
namespace {

Runner setup(CLI::App& /*sub*/, Context& ctx) {
  return [&ctx]() {
    unsigned maj = 0, min = 0, rel = 0;
    H5get_libversion(&maj, &min, &rel);
    nlohmann::json j = {
        {"snaprom", SNAPROM_VERSION},
        {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                      std::to_string(EIGEN_MINOR_VERSION)},
        {"hdf5", std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel)},
        {"openmp_max_threads", omp_get_max_threads()},
        {"threading", threadingState().summary()},
#ifdef EIGEN_USE_BLAS
        {"blas", "openblas"},
#else
        {"blas", "eigen"},
#endif
    };
    if (ctx.json) {
      printJson(j);
    } else {
      for (auto& [k, v] : j.items())
        std::cout << k << ": " << (v.is_string() ? v.get<std::string>() : v.dump()) << "\n";
    }
    return 0;
  };
}

Registrar reg("version", "print the version and build configuration", setup);

}  // namespace
}  // namespace snaprom::cli
