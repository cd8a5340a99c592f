// libFuzzer harness: NumPy .npy arrays through readNpy.
#include "fuzz_common.h"
#include "io/text_arrays.h"

SNAPROM_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return snaprom::fuzz::run(".npy", data, size,
                            [](const std::string& path) { (void)snaprom::readNpy(path); });
}
