// libFuzzer harness: MATLAB .mat files through MatFile (every variable listed, every one read).
#include "fuzz_common.h"
#include "io/mat_file.h"

SNAPROM_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return snaprom::fuzz::run(".mat", data, size, [](const std::string& path) {
    snaprom::MatFile f(path);
    (void)f.version();
    for (const auto& v : f.variables()) (void)f.read(v);
    (void)f.has("s.a");
  });
}
