// `snaprom import`: simulator output (.mat v5/v7.3, CSV, NPY) → dataset file (docs/design.md §2.4), driven by
// a JSON mapping (datasets/README.md) or a preset (`--preset flexwing DIR`).
#include <chrono>
#include <filesystem>
#include <iostream>

#include "command.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset_file.h"
#include "io/importer.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string preset, source, mapping, output;
  int compression = 0;
  bool print_mapping = false;
};

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("--preset", a->preset, "built-in mapping: flexwing (the seed authors' FlexWing files)");
  sub.add_option("source", a->source, "data folder for --preset");
  sub.add_option("--mapping", a->mapping, "JSON mapping file (schema: datasets/README.md)");
  sub.add_option("-o,--output", a->output, "output dataset file (.h5)");
  sub.add_option("--compression", a->compression, "deflate level 0-9 for the arrays (0 = off)")
      ->check(CLI::Range(0, 9));
  sub.add_flag("--print-mapping", a->print_mapping, "print the preset's mapping as JSON and exit");
  return [a, &ctx]() {
    if (a->preset.empty() == a->mapping.empty())
      throw OptionError("preset/mapping", a->preset.empty() ? "none" : "both",
                        "give exactly one of --preset NAME DIR or --mapping MAP.json");
    if (!a->preset.empty() && a->source.empty())
      throw OptionError("source", "\"\"",
                        "--preset " + a->preset + " needs the data folder, e.g. --preset flexwing DIR");
    if (!a->mapping.empty() && !a->source.empty())
      throw OptionError("source", a->source, "a positional data folder is only used with --preset");
    if (a->print_mapping) {
      if (a->preset.empty()) throw OptionError("print-mapping", "true", "only with --preset");
      printJson(presetMapping(a->preset, a->source));
      return 0;
    }
    if (a->output.empty()) throw OptionError("output", "\"\"", "-o OUT.h5 is required");
    checkOutputPath(a->output, {a->mapping.empty() ? a->source : a->mapping});
    const auto t0 = std::chrono::steady_clock::now();
    const ImportResult r = a->mapping.empty()
                               ? importWithMapping(presetMapping(a->preset, a->source), a->source,
                                                   "preset " + a->preset, ctx.progress())
                               : importMappingFile(a->mapping, ctx.progress());
    const auto t1 = std::chrono::steady_clock::now();
    WriteOptions w;
    w.compression = a->compression;
    w.inputs = r.sources;
    w.progress = ctx.progress();
    writeDataset(r.dataset, a->output, w);
    const auto t2 = std::chrono::steady_clock::now();
    const double read_s = std::chrono::duration<double>(t1 - t0).count();
    const double write_s = std::chrono::duration<double>(t2 - t1).count();
    const auto bytes = std::filesystem::file_size(a->output);
    if (ctx.json) {
      printJson({{"output", a->output},
                 {"points", r.dataset.points.size()},
                 {"n_x", r.dataset.nx()},
                 {"n_u", r.dataset.nu()},
                 {"n_y", r.dataset.ny()},
                 {"sources", r.sources},
                 {"bytes", bytes},
                 {"read_seconds", read_s},
                 {"write_seconds", write_s}});
    } else {
      std::cout << a->output << ": " << r.summary() << "\n";
      ctx.info("read " + std::to_string(read_s) + " s, wrote " + std::to_string(bytes) + " bytes in " +
               std::to_string(write_s) + " s");
    }
    return 0;
  };
}

Registrar reg("import", "convert simulator output (.mat, CSV, NPY) into a dataset file", setup);

}  // namespace
}  // namespace snaprom::cli
