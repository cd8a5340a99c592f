#pragma once
// Shared part of the libFuzzer harnesses (fuzz/README.md): the readers take file names, so each input
// is written to one scratch file per process; snaprom::Error (bad input, reported with a message) is the
// expected outcome of a malformed file, anything else (another exception, a crash, a sanitizer report,
// a leak, a hang) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace snaprom::fuzz {

// Large declared sizes are refused against this budget instead of the machine's memory, so that a
// refused size never reaches libFuzzer's malloc limit.
inline void init() {
  ::setenv("SNAPROM_MEMORY_BUDGET", "268435456", 1);
}

inline std::string scratch(const char* ext) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/snaprom-fuzz-" + std::to_string(::getpid()) + ext;
}

inline void write(const std::string& path, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

template <typename F>
int run(const char* ext, const uint8_t* data, size_t size, F&& read) {
  static const std::string path = scratch(ext);
  write(path, data, size);
  try {
    read(path);
  } catch (const snaprom::Error&) {
    // a clear error for a malformed file: expected
  }
  return 0;
}

}  // namespace snaprom::fuzz

#define SNAPROM_FUZZ_INIT                              \
  extern "C" int LLVMFuzzerInitialize(int*, char***) { \
    snaprom::fuzz::init();                             \
    return 0;                                          \
  }
