// `snaprom compare D.h5 [--methods admdc,iorom,bmd] [--orders 1:40] [--study S1,S2,S3,S4] -o DIR`:
// the comparison studies of seed 003 Sec. 4 (libsrc/studies/compare.h) with a report folder
// (report.md, report.html, CSV tables, SVG plots) and the summary table on stdout.
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.h"
#include "compare_args.h"
#include "core/error.h"
#include "core/order_spec.h"
#include "io/atomic_file.h"
#include "io/dataset_file.h"
#include "report/report_writer.h"
#include "studies/compare.h"

namespace snaprom::cli {

nlohmann::json compareJson(const CompareResult& r) {
  nlohmann::json j;
  j["dataset"] = r.dataset;
  j["outputs"] = r.output_names;
  j["output_units"] = r.output_units;
  j["primary_output"] = r.output_names[r.primary_output];
  j["error_rule"] = r.error_scale.rule();
  j["error_floor_fraction"] = r.error_scale.floor_fraction;
  j["training_output_range"] =
      std::vector<double>(r.error_scale.output_range.data(),
                          r.error_scale.output_range.data() + r.error_scale.output_range.size());
  j["studies_run"] = r.ran;
  j["skipped"] = r.skipped;
  j["findings"] = r.findings;
  j["gramian_source"] = r.gramian_source;
  j["fit_seconds"] = r.fit_seconds;
  j["sim_seconds_per_step"] = r.sim_seconds_per_step;
  nlohmann::json t = nlohmann::json::object();
  for (const auto& [name, secs] : r.timings) t[name] = secs;
  j["timings"] = t;
  nlohmann::json curves = nlohmann::json::array();
  for (const auto& c : r.curves) {
    nlohmann::json e = nlohmann::json::array(), fl = nlohmann::json::array();
    for (const auto& v : c.errors) e.push_back(std::vector<double>(v.data(), v.data() + v.size()));
    for (const auto& f : c.floored) fl.push_back(std::vector<bool>(f.begin(), f.end()));
    curves.push_back({{"study", c.study},
                      {"case", c.case_name},
                      {"method", c.method},
                      {"orders", c.orders},
                      {"errors_percent", e},
                      {"error_floored", fl}});
  }
  j["curves"] = curves;
  nlohmann::json w = nlohmann::json::array();
  for (const auto& x : r.warnings) w.push_back({{"code", x.code}, {"message", x.message}});
  j["warnings"] = w;
  return j;
}

void addCompareOptions(CLI::App& sub, CompareArgs& a) {
  sub.add_option("--methods", a.methods, "comma-separated methods: dmdc, admdc, iorom, bmd");
  sub.add_option("--orders", a.orders, std::string("model orders: ") + orderSpecHelp());
  sub.add_option("--study", a.studies, "comma-separated studies: S1, S2, S3, S4, LOSO");
  sub.add_option("--detail-order", a.detail_order, "n_z of the time histories, S4 and pole plots");
  sub.add_option("--primary-output", a.output,
                 "output channel (name or index) of the error plots; default bending/eta");
  sub.add_option("--gramian", a.gramian, "BMD Gramian source: automatic, runs, identified, model");
  sub.add_option("--grid-sizes", a.grid_sizes, "S3 grid sizes, comma-separated");
  addTruncationOptions(sub, a.truncation_rule, a.truncation, a.truncation_offset);
}

CompareOptions compareOptionsFrom(const CompareArgs& a) {
  CompareOptions o;
  o.methods = methodsFromList(a.methods);
  o.orders = parseOrderSpec(a.orders);
  o.studies.clear();
  std::stringstream ss(a.studies);
  std::string s;
  while (std::getline(ss, s, ','))
    if (!s.empty()) o.studies.push_back(s);
  if (o.studies.empty())
    throw OptionError("study", "\"" + a.studies + "\"", "give at least one of S1, S2, S3, S4, LOSO");
  o.detail_order = a.detail_order;
  o.primary_output = a.output;
  o.gramians.source = gramianSourceFromString(a.gramian);
  o.grid_sizes = parseOrderSpec(a.grid_sizes, {"grid-sizes", 1});
  o.method_options.dmdc.truncation_rule = dmdcTruncationFromString(a.truncation_rule);
  o.method_options.dmdc.truncation = a.truncation;
  o.method_options.dmdc.truncation_offset = a.truncation_offset;
  o.validate();
  return o;
}

namespace {

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<CompareArgs>();
  sub.add_option("dataset", a->dataset, "dataset file (.h5)")->required();
  sub.add_option("-o,--output", a->out, "report folder (created with its parents)")->required();
  addCompareOptions(sub, *a);
  return [a, &ctx]() {
    const auto t0 = std::chrono::steady_clock::now();
    const CompareOptions o = compareOptionsFrom(*a);
    const std::filesystem::path out(a->out);
    checkOutputFolder(a->out);  // a folder or a new path (no special files)
    report::checkFolderPath(out);
    ctx.info("reading " + a->dataset);
    const Dataset d = readDataset(a->dataset);
    const CompareResult r =
        runComparison(d, o, ctx.progress(), std::filesystem::path(a->dataset).filename().string());
    comparisonReport(r).write(out);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (ctx.json) {
      nlohmann::json j = compareJson(r);
      j["report"] = (out / "report.html").string();
      j["seconds"] = secs;
      printJson(j);
    } else {
      std::cout << r.summaryTable();
      for (const auto& f : r.findings) std::cout << "* " << f << "\n";
      for (const auto& s : r.skipped) std::cout << "skipped: " << s << "\n";
      std::cout << "report: " << (out / "report.html").string() << "  (" << r.warnings.size() << " warnings; "
                << std::fixed << std::setprecision(1) << secs << " s)\n";
    }
    return 0;
  };
}

Registrar reg("compare", "compare regressors on a dataset's validation runs (seed 003 studies S1-S4)", setup);

}  // namespace
}  // namespace snaprom::cli
