// `snaprom demo`: the main job on the built-in plant — generate the standard data set (seed 003:
// 16 speeds, impulse-sequence training, impulse and initial-state Gramian runs, speed-ramp sweeps),
// fit aDMDc, IOROM and BMD over n_z = 1..30, run the speed-ramp study S2 (and S4 at n_z = 14),
// print the table and where the report is. Everything goes into one folder (default snaprom-demo/).
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "command.h"
#include "compare_args.h"
#include "core/error.h"
#include "io/dataset_file.h"
#include "lpv/model_file.h"
#include "report/report_writer.h"
#include "solvers/dataset_generator.h"
#include "stage_progress.h"
#include "studies/compare.h"

namespace snaprom::cli {
namespace {

struct DemoArgs {
  std::string dir = "snaprom-demo";
  bool no_dataset = false;
  bool operators = false;
  CompareArgs compare;
};

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<DemoArgs>();
  a->compare.studies = "S2,S4";
  sub.add_option("-o,--output,--dir", a->dir,
                 "folder for the data set, the models and the report (created; default snaprom-demo)");
  sub.add_flag("--no-dataset", a->no_dataset,
               "do not write the generated data set (std.h5, ~350 MB) to the folder");
  sub.add_flag("--operators", a->operators,
               "also build the plant's exact operators (as plant export-linear) so the report checks each "
               "fixed basis with them (studies/model_diagnostics.h)");
  addCompareOptions(sub, a->compare);
  return [a, &ctx]() {
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&]() {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    const std::filesystem::path dir(a->dir);
    report::prepareFolder(dir);
    const CompareOptions co = compareOptionsFrom(a->compare);
    StageProgress stages(ctx.progress(), "demo", 4);

    DatasetGeneratorOptions go;  // the standard set (datasets/standard/)
    DatasetGeneratorResult gen = generateDataset(go, stages.stage("plant"));
    if (a->operators) addLinearModels(gen.dataset, stages.stage("plant operators"));
    const double t_gen = elapsed();
    stages.next();
    if (!a->no_dataset) {
      WriteOptions wo;
      wo.chunk_rows = 1 << 20;
      wo.progress = stages.stage("writing std.h5");
      writeDataset(gen.dataset, (dir / "std.h5").string(), wo);
    }
    stages.next();
    const CompareResult r =
        runComparison(gen.dataset, co, stages.stage("fit + studies"), "built-in wing plant (REF)");
    stages.next();
    comparisonReport(r).write(dir / "report");
    stages.next();
    stages.done();
    const double total = elapsed();
    for (const auto& w : gen.warnings) ctx.warn(w.message);
    if (ctx.json) {
      nlohmann::json j = compareJson(r);
      j["report"] = (dir / "report" / "report.html").string();
      j["dataset"] = a->no_dataset ? "" : (dir / "std.h5").string();
      j["seconds"] = {{"generate", t_gen}, {"total", total}};
      printJson(j);
      return 0;
    }
    std::cout << "snaprom demo: built-in wing plant, " << gen.dataset.points.size()
              << " speeds, n_x = " << gen.dataset.nx() << ", methods";
    for (auto m : co.methods) std::cout << " " << toString(m);
    std::cout << ", n_z = " << co.orders.front() << ".." << co.orders.back() << "\n\n";
    std::cout << r.summaryTable() << "\n";
    for (const auto& f : r.findings) std::cout << "* " << f << "\n";
    for (const auto& s : r.skipped) std::cout << "skipped: " << s << "\n";
    std::cout << "\nreport:  " << (dir / "report" / "report.html").string()
              << "  (also report.md, CSV tables, SVG plots)\n";
    if (!a->no_dataset) std::cout << "dataset: " << (dir / "std.h5").string() << "\n";
    std::cout << std::fixed << std::setprecision(1) << "time:    " << total << " s (plant " << t_gen
              << " s)\n";
    return 0;
  };
}

Registrar reg("demo",
              "the main job: built-in plant → aDMDc / IOROM / BMD over n_z = 1..30 → speed-ramp study",
              setup);

}  // namespace
}  // namespace snaprom::cli
