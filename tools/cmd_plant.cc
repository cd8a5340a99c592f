// `snaprom plant generate [--config FILE] -o D.h5`: the standard data set of the built-in plant
// (solvers/dataset_generator.h; seed 003's set with no config). `snaprom plant export-linear D.h5
// [-o OUT]`: the exact operators per speed into points/<id>/model/ (atomic rewrite).
#include <chrono>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.h"
#include "core/error.h"
#include "io/dataset_file.h"
#include "solvers/dataset_generator.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string output;
  std::string input;
  std::string export_output;
  int compress = -1;  // -1: off; 0..9 deflate level (--compress alone: 4)
};

std::string seconds(double s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << s << " s";
  return o.str();
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.require_subcommand(1);
  CLI::App* gen = sub.add_subcommand(
      "generate", "generate the standard data set (seed 003 protocol; --config for others)");
  gen->add_option("-o,--output", a->output, "output dataset file (.h5)")->required();
  gen->add_option("--compress", a->compress,
                  "HDF5 deflate level 1-9 of the run arrays (--compress alone: 4); smaller file, slower "
                  "to write and read, still readable by h5py / MATLAB")
      ->expected(0, 1)
      ->default_str("4")
      ->check(CLI::Range(1, 9));
  CLI::App* exp =
      sub.add_subcommand("export-linear", "write the exact linear operators per grid point into a dataset");
  exp->add_option("file", a->input, "dataset written by `snaprom plant generate`")->required();
  exp->add_option("-o,--output", a->export_output,
                  "write to this file instead of rewriting FILE (atomically)");
  return [a, gen, exp, &ctx]() {
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&]() {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    if (gen->parsed()) {
      nlohmann::json cfg = ctx.config.is_object() ? ctx.config : nlohmann::json::object();
      cfg.erase("output");
      cfg.erase("compress");
      const DatasetGeneratorOptions opt = DatasetGeneratorOptions::fromJson(cfg);
      DatasetGeneratorResult r = generateDataset(opt, ctx.progress());
      const double tsim = elapsed();
      WriteOptions wo;
      wo.chunk_rows = 1 << 20;  // one chunk per run: no padding of the last chunk (files ~35% smaller)
      if (a->compress > 0) wo.compression = a->compress;
      writeDataset(r.dataset, a->output, wo);
      const double total = elapsed();
      for (auto& w : r.warnings) ctx.warn(w.message);
      if (ctx.json) {
        nlohmann::json j = {{"file", a->output},          {"points", r.dataset.points.size()},
                            {"n_x", r.dataset.nx()},      {"sweeps", r.dataset.sweeps.size()},
                            {"seconds_simulation", tsim}, {"seconds_total", total}};
        nlohmann::json pts = nlohmann::json::array();
        for (auto& p : r.points)
          pts.push_back({{"V", p.speed},
                         {"spectral_radius", p.spectral_radius},
                         {"impulse_decay", p.impulse_decay},
                         {"initial_state_decay", p.initial_state_decay}});
        j["point_diagnostics"] = pts;
        printJson(j);
      } else {
        std::cout << "wrote " << a->output << ": " << r.summary() << "\n";
        std::cout << "generated in " << seconds(total) << " (simulation " << seconds(tsim) << ", writing "
                  << seconds(total - tsim) << ")\n";
      }
      return 0;
    }
    if (exp->parsed()) {
      Dataset d = readDataset(a->input);
      addLinearModels(d, ctx.progress());
      const std::string out = a->export_output.empty() ? a->input : a->export_output;
      WriteOptions wo;
      wo.chunk_rows = 1 << 20;
      writeDataset(d, out, wo);  // temporary file + rename: the input is replaced only when complete
      std::cout << "wrote the linear operators of " << d.points.size() << " points to " << out << " in "
                << seconds(elapsed()) << "\n";
      return 0;
    }
    return 2;
  };
}

Registrar reg("plant", "built-in plant: generate the standard data set, export the exact linear operators",
              setup);

}  // namespace
}  // namespace snaprom::cli
