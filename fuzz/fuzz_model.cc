// libFuzzer harness: snaprom model files (HDF5) through readModelFileContent.
#include "fuzz_common.h"
#include "lpv/model_file.h"

SNAPROM_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return snaprom::fuzz::run(".h5", data, size,
                            [](const std::string& path) { (void)snaprom::readModelFileContent(path); });
}
