// libFuzzer harness: CSV / whitespace text arrays through readCsv (automatic delimiter and header).
#include "fuzz_common.h"
#include "io/text_arrays.h"

SNAPROM_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return snaprom::fuzz::run(".csv", data, size,
                            [](const std::string& path) { (void)snaprom::readCsv(path); });
}
