// `snaprom plot MODEL.h5 -o DIR [--data DATASET.h5] [--points P000,P007]`: pole map, HSV decay and σ_max
// of a fitted model as a report folder (report.html with inline SVG, report.md, one SVG per figure,
// points.csv); with --data the σ_max plot adds the data set's exact linear models at the same grid
// points (studies/model_plots.h).
#include <filesystem>
#include <iostream>

#include "command.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset_reader.h"
#include "lpv/model_file.h"
#include "report/report_writer.h"
#include "studies/model_plots.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string model, output, data, points;
  int frequencies = 200;
  double fmin = 0.0;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> v;
  std::string cur;
  for (char c : s + ",") {
    if (c == ',') {
      if (!cur.empty()) v.push_back(cur);
      cur.clear();
    } else if (c != ' ') {
      cur += c;
    }
  }
  return v;
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("model", a->model, "model file (.h5)")->required();
  sub.add_option("-o,--output", a->output, "report folder (created with its parents)")->required();
  sub.add_option("--data", a->data,
                 "dataset whose exact linear models (plant export-linear) join the σ_max plot");
  sub.add_option("--points", a->points,
                 "grid points of the σ_max plot, e.g. P000,P007 (default: first, middle, last)");
  sub.add_option("--frequencies", a->frequencies, "frequencies of the σ_max plot (log-spaced)")
      ->check(kNonNegative);
  sub.add_option("--fmin", a->fmin, "lowest frequency in Hz (0: 1e-3 of the highest)")->check(kNonNegative);
  return [a, &ctx]() {
    checkOutputFolder(a->output);
    report::checkFolderPath(a->output);
    if (fileFormat(a->model) != "snaprom-model")
      throw InputError("'" + a->model +
                       "' is not a snaprom model file (a data set? `snaprom info` describes it)");
    ModelPlotOptions o;
    o.points = splitList(a->points);
    o.frequencies = a->frequencies;
    o.fmin_hz = a->fmin;
    o.validate();
    const ModelFileContent c = readModelFileContent(a->model);
    std::vector<ReferenceModel> refs;
    if (!a->data.empty()) {
      const DatasetReader reader(a->data);
      for (const auto& p : reader.info().points)
        if (p.has_model) refs.push_back({p.id, p.rho, reader.readModel(p)});
      if (refs.empty())
        ctx.warn("--data " + a->data + " holds no linear models (`snaprom plant export-linear` writes them)");
    }
    Warnings w;
    const report::Report rep =
        modelPlotReport(std::filesystem::path(a->model).filename().string(), c, refs, o, &w);
    rep.write(a->output);
    for (const auto& x : w) ctx.warn(x.message);
    const std::string html = (std::filesystem::path(a->output) / "report.html").string();
    if (ctx.json) {
      nlohmann::json j = {{"report", html}, {"figures", nlohmann::json::array()}};
      for (const auto& f : rep.figures()) j["figures"].push_back(f.name + ".svg");
      printJson(j);
    } else {
      ctx.info("wrote " + html);
    }
    return 0;
  };
}

const Registrar reg("plot", "pole map, HSV decay and σ_max plots of a model file (report folder)", setup);

}  // namespace
}  // namespace snaprom::cli
