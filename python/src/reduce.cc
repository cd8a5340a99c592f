// snaprom.reduce: model-based reduction of the gridded LPV model in a dataset's points/*/model groups
// (mor/oblique_projection.h, mor/modal_matching.h), the entry points `snaprom reduce` calls, with the
// GIL released. (Own file: mor/ and gramian/ both define a GramianFactors.)
#include <nlohmann/json.hpp>
#include <tuple>

#include "convert.h"
#include "module_types.h"
#include "mor/modal_matching.h"
#include "mor/oblique_projection.h"
#include "mor/state_space.h"

namespace snaprom::python {

namespace {

std::pair<int, double> pairOf(const py::object& o, const std::string& field) {
  try {
    const auto t = o.cast<std::pair<double, double>>();
    return {static_cast<int>(t.first), t.second};
  } catch (const py::cast_error&) {
    throw OptionError(field, py::str(o), "expected a pair (order, cutoff_rad_s)");
  }
}

}  // namespace

void bindReduce(py::module_& m) {
  m.def(
      "_reduce",
      [](const py::object& dataset, const std::string& method, long order, double epsilon, bool hsv_weighting,
         const py::object& input_filter, const py::object& output_filter, const py::object& band,
         const std::vector<long>& keep, double tol, bool residualize) {
        const DatasetArg d = toDatasetArg(dataset);
        ReadOptions ro;
        ro.sweeps = false;
        ro.states = false;
        const std::shared_ptr<const Dataset> ds = materialize(d, ro);
        std::vector<StateSpace> full;
        std::vector<std::string> ids;
        for (const auto& p : ds->points) {
          if (!p.model)
            throw FileError(d.name(), "points/" + p.id + "/model",
                            "missing: reduce needs A, B, C, D at every point");
          full.push_back(fromLinearModel(*p.model, ds->dt, d.name() + ": points/" + p.id + "/model"));
          ids.push_back(p.id);
        }
        if (full.empty()) throw FileError(d.name(), "points", "no grid points");
        const Grid grid = ds->grid();
        auto pm = std::make_shared<Model>();
        nlohmann::json info = {{"method", method},
                               {"dataset", d.name()},
                               {"n_x", full[0].nx()},
                               {"n_g", full.size()},
                               {"dt", ds->dt}};
        Warnings warnings;
        if (method == "oblique") {
          ObliqueProjectionOptions o;
          o.order = order;
          o.epsilon = epsilon;
          o.hsv_weighting = hsv_weighting;
          if (!input_filter.is_none())
            std::tie(o.input_filter_order, o.input_filter_cutoff) = pairOf(input_filter, "input_filter");
          if (!output_filter.is_none())
            std::tie(o.output_filter_order, o.output_filter_cutoff) = pairOf(output_filter, "output_filter");
          const ComputeScope compute;
          ObliqueProjectionResult r = obliqueProjection(full, grid, o);
          warnings = r.warnings;
          pm->summary_text = r.summary();
          info["order"] = r.order;
          info["n_unstable_kept"] = r.n_unstable;
          info["order_reason"] = r.order_reason;
          pm->content.lpv = std::move(r.reduced);
        } else if (method == "modal") {
          ModalMatchingOptions o;
          o.tol = tol;
          o.residualize = residualize;
          if (!band.is_none()) std::tie(o.band_low, o.band_high) = band.cast<std::pair<double, double>>();
          for (long k : keep) o.keep.push_back(k);
          const ComputeScope compute;
          const ModalMatchingResult r = modalMatching(full, grid, o);
          warnings = r.warnings;
          LpvModel model = r.reduced;
          pm->summary_text = r.summary();
          info["subsets"] = r.subsets.size();
          info["special_merges"] = r.merges;
          if (order >
              0) {  // balanced truncation after the matching, as `snaprom reduce --method modal --order`
            std::vector<StateSpace> red;
            for (const auto& p : model.points) red.push_back(fromLocalModel(p, model.dt));
            ObliqueProjectionOptions bo;
            bo.order = order;
            const ObliqueProjectionResult b = obliqueProjection(red, grid, bo);
            warnings.insert(warnings.end(), b.warnings.begin(), b.warnings.end());
            for (std::size_t k = 0; k < b.reduced.points.size(); ++k) {
              LocalModel lm = b.reduced.points[k];
              lm.W = r.Wr[k] * b.W[k];
              model.points[k] = lm;
            }
            model.method = "modal_matching+balanced_truncation";
            pm->summary_text += "\n" + b.summary();
          }
          model.V.resize(0, 0);  // parameter-varying basis V_r(ρ): not a fixed basis
          pm->content.lpv = std::move(model);
        } else {
          throw OptionError("method", method,
                            "expected oblique or modal (align: use `snaprom reduce --method align`)");
        }
        pm->content.lpv.point_ids = ids;
        pm->content.lpv.options_json = info.dump();
        pm->content.lpv.validate();
        pm->content.created_by = "snaprom python reduce";
        emitWarnings(warnings, "reduce " + method);
        return pm;
      },
      py::arg("dataset"), py::arg("method"), py::arg("order"), py::arg("epsilon"), py::arg("hsv_weighting"),
      py::arg("input_filter"), py::arg("output_filter"), py::arg("band"), py::arg("keep"), py::arg("tol"),
      py::arg("residualize"));
}

}  // namespace snaprom::python
