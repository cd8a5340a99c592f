// snaprom.compare (studies/compare.h) and the built-in plant (solvers/dataset_generator.h): thin bindings of
// the library entry points that `snaprom compare` and `snaprom plant` call, with the GIL released.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "convert.h"
#include "core/order_spec.h"
#include "io/dataset_file.h"
#include "module_types.h"
#include "solvers/dataset_generator.h"
#include "studies/compare.h"

namespace snaprom::python {

namespace {

py::dict compareDict(const CompareResult& r) {
  py::dict d;
  d["dataset"] = r.dataset;
  d["outputs"] = r.output_names;
  d["output_units"] = r.output_units;
  d["error_rule"] = r.error_scale.rule();  // the metric (studies/error_metrics.h)
  d["primary_output"] = r.output_names.empty() ? std::string() : r.output_names[r.primary_output];
  d["studies_run"] = r.ran;
  d["skipped"] = r.skipped;
  d["findings"] = r.findings;
  d["gramian_source"] = r.gramian_source;
  d["fit_seconds"] = r.fit_seconds;
  d["sim_seconds_per_step"] = r.sim_seconds_per_step;
  d["timings"] = timingsDict(r.timings);
  py::list curves;
  for (const auto& c : r.curves) {
    Eigen::MatrixXd e(static_cast<Eigen::Index>(c.orders.size()),
                      c.errors.empty() ? 0 : c.errors.front().size());
    for (std::size_t i = 0; i < c.errors.size(); ++i)
      e.row(static_cast<Eigen::Index>(i)) = c.errors[i].transpose();
    py::dict x;
    x["study"] = c.study;
    x["case"] = c.case_name;
    x["method"] = c.method;
    x["orders"] = c.orders;
    x["errors_percent"] = e;  // (n_orders, n_y)
    py::list floored;         // per order and output: measured against 1 % of the training range
    for (const auto& f : c.floored) {
      py::list row;
      for (bool b : f) row.append(py::bool_(b));
      floored.append(row);
    }
    x["error_floored"] = floored;
    x["seconds_per_step"] = c.seconds_per_step;
    curves.append(x);
  }
  d["curves"] = curves;
  d["summary_table"] = r.summaryTable();
  d["warnings"] = warningsList(r.warnings);
  return d;
}

}  // namespace

void bindStudies(py::module_& m) {
  m.def(
      "compare",
      [](const py::object& dataset, const std::string& methods, const py::object& orders,
         const std::vector<std::string>& studies, int detail_order, const std::string& primary_output,
         const std::vector<int>& grid_sizes, const std::string& gramian, const std::string& truncation_rule,
         int truncation, int truncation_offset, const py::object& report, const py::object& progress) {
        CompareOptions o;
        o.methods = methodsFromList(methods);
        if (py::isinstance<py::str>(orders))
          o.orders = parseOrderSpec(orders.cast<std::string>());
        else
          o.orders = orders.cast<std::vector<int>>();
        o.studies = studies;
        o.detail_order = detail_order;
        o.primary_output = primary_output;
        o.grid_sizes = grid_sizes;
        o.gramians.source = gramianSourceFromString(gramian);
        o.method_options.dmdc.truncation_rule = dmdcTruncationFromString(truncation_rule);
        o.method_options.dmdc.truncation = truncation;
        o.method_options.dmdc.truncation_offset = truncation_offset;
        o.validate();
        const DatasetArg d = toDatasetArg(dataset);
        std::string out;
        if (!report.is_none()) {
          out = py::str(py::module_::import("os").attr("fspath")(report));
          const std::filesystem::path p(out);
          if (!p.parent_path().empty() && !std::filesystem::is_directory(p.parent_path()))
            throw FileError(out, "", "parent folder does not exist");
        }
        const std::shared_ptr<const Dataset> ds = materialize(d);
        const ProgressBridge bridge(progress);
        const CompareResult r = withoutGil(bridge, [&] {
          CompareResult res =
              runComparison(*ds, o, bridge.progress(),
                            d.path.empty() ? "dataset" : std::filesystem::path(d.path).filename().string());
          if (!out.empty()) comparisonReport(res).write(out);
          return res;
        });
        py::dict result = compareDict(r);
        if (!out.empty()) result["report"] = (std::filesystem::path(out) / "report.html").string();
        return result;
      },
      py::arg("dataset"), py::arg("methods") = "admdc,iorom,bmd", py::arg("orders") = "1:30",
      py::arg("studies") = std::vector<std::string>{"S1", "S2", "S3", "S4"}, py::arg("detail_order") = 14,
      py::arg("primary_output") = "", py::arg("grid_sizes") = std::vector<int>{4, 8, 16},
      py::arg("gramian") = "automatic", py::arg("truncation_rule") = "order_plus_offset",
      py::arg("truncation") = 0, py::arg("truncation_offset") = 10, py::arg("report") = py::none(),
      py::arg("progress") = py::none(),
      R"doc(
The comparison studies of seed 003 Sec. 4 (`snaprom compare`; studies/compare.h) on a Dataset or a
dataset path. Returns a dict (curves with errors_percent of shape (n_orders, n_y), findings, skipped
studies, summary_table, warnings); report=DIR also writes the report folder.)doc");

  m.def(
      "_plant_generate",
      [](const std::string& config_json, const py::object& progress) {
        const nlohmann::json cfg = nlohmann::json::parse(config_json);
        const DatasetGeneratorOptions opt = DatasetGeneratorOptions::fromJson(cfg);
        const ProgressBridge bridge(progress);
        auto r = std::make_shared<DatasetGeneratorResult>(
            withoutGil(bridge, [&] { return generateDataset(opt, bridge.progress()); }));
        emitWarnings(r->warnings, "plant.generate");
        py::list pts;
        for (const auto& p : r->points) {
          py::dict x;
          x["V"] = p.speed;
          x["spectral_radius"] = p.spectral_radius;
          x["impulse_decay"] = p.impulse_decay;
          x["initial_state_decay"] = p.initial_state_decay;
          pts.append(x);
        }
        auto ds = std::make_shared<Dataset>(std::move(r->dataset));
        return py::make_tuple(ds, pts, r->summary());
      },
      py::arg("config_json"), py::arg("progress") = py::none());

  m.def(
      "_plant_export_linear",
      [](const std::shared_ptr<Dataset>& ds, const py::object& progress) {
        const ProgressBridge bridge(progress);
        withoutGil(bridge, [&] {
          addLinearModels(*ds, bridge.progress());
          return 0;
        });
      },
      py::arg("dataset"), py::arg("progress") = py::none());
}

}  // namespace snaprom::python
