// libFuzzer harness: snaprom dataset files (HDF5) through readDataset and the streaming DatasetReader.
#include "fuzz_common.h"
#include "io/dataset_file.h"
#include "io/dataset_reader.h"

SNAPROM_FUZZ_INIT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return snaprom::fuzz::run(".h5", data, size, [](const std::string& path) {
    (void)snaprom::readDataset(path);
    const snaprom::DatasetReader r(path);
    for (const auto& p : r.info().points)
      for (const auto& run : p.runs)
        if (run.has_u && run.samples > 0) (void)r.readSamples(run, 'u', 0, run.samples);
  });
}
