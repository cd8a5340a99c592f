// snaprom.Model, snaprom.fit, snaprom.load_model: the regressors of `snaprom fit` (rom/*.h) with the
// same options and defaults, the model files of lpv/model_file.h, simulation by seed 003 eq. (20)
// (lpv/lpv_simulator.h) or as an aDMDc/DMDc bank (rom/admdc.h, never interpolated), and the standard
// state-space form of lpv/standard_form.h. Fits through studies/fit_dataset.h, as `snaprom fit` does,
// and simulates as tools/cmd_simulate.cc does, so that Python and the CLI give the same models and predictions.
#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/order_spec.h"
#include "convert.h"
#include "io/dataset_file.h"
#include "io/memory_usage.h"
#include "lpv/lpv_diagnostics.h"
#include "lpv/lpv_simulator.h"
#include "lpv/standard_form.h"
#include "module_types.h"
#include "rom/admdc.h"
#include "rom/admdc_bank_file.h"
#include "studies/fit_dataset.h"

namespace snaprom::python {

bool Model::isBank() const {
  return isBankMethod(content.lpv.method) && !content.bank.empty();
}

namespace {

const char* kCreatedBy = "snaprom python";

struct FitArgs {
  std::string method = "bmd";
  int order = 10;
  py::object orders;
  py::object algebraic;  // None: on except for dmdc (as `snaprom fit`)
  std::string gramian = "automatic";
  int gramian_order = 40;
  bool hsv_weighting = false;
  double hsv_threshold = 0.0;
  double test_space_rcond = 1e-10;
  double regression_rtol = -1.0;
  std::string basis = "stacked";
  std::string truncation_rule = "order_plus_offset";
  int truncation = 0, truncation_offset = 10;
  double gd_beta = 1.0;
  std::string interpolation = "linear", out_of_grid = "error", role = "training";
  bool out_of_core = false;
  py::object memory_limit;
  long chunk_columns = 0;
};

std::vector<int> ordersFrom(const py::object& o) {
  std::vector<int> out;  // strings are parsed by snaprom.fit (the CLI's A:B:STEP syntax)
  for (const auto& v : o) out.push_back(v.cast<int>());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw OptionError("orders", "[]", "empty");
  internal::checkOrders(out, "orders");
  return out;
}

py::list fitModels(const DatasetArg& data_arg, const FitArgs& a, const ProgressBridge& bridge,
                   bool* sweep_out, Warnings* shared_out) {
  static const char* methods[] = {"dmdc", "admdc", "iorom", "bmd"};
  if (std::find_if(std::begin(methods), std::end(methods), [&](const char* s) { return a.method == s; }) ==
      std::end(methods))
    throw OptionError("method", a.method, "expected dmdc, admdc, iorom or bmd");
  FitDatasetOptions fo;
  fo.method = methodFromString(a.method);
  fo.order = a.order;
  if (!a.orders.is_none()) fo.orders = ordersFrom(a.orders);
  if (!a.algebraic.is_none()) fo.algebraic = a.algebraic.cast<bool>();
  fo.bmd.hsv_weighting = a.hsv_weighting;
  fo.bmd.hsv_threshold = a.hsv_threshold;
  fo.bmd.regression_rtol = a.regression_rtol;
  fo.bmd.test_space_rcond = a.test_space_rcond;
  fo.iorom.basis = ioromBasisFromString(a.basis);
  fo.iorom.regression_rtol = a.regression_rtol;
  fo.dmdc.truncation_rule = dmdcTruncationFromString(a.truncation_rule);
  fo.dmdc.truncation = a.truncation;
  fo.dmdc.truncation_offset = a.truncation_offset;
  fo.dmdc.gd_beta = a.gd_beta;
  fo.dmdc.regression_rtol = a.regression_rtol;
  fo.gramians.source = gramianSourceFromString(a.gramian);
  fo.gramians.identified.order = a.gramian_order;
  fo.role = runRoleFromString(a.role);
  fo.interpolation = interpolationFromString(a.interpolation);
  fo.out_of_grid = outOfGridFromString(a.out_of_grid);
  fo.out_of_core = a.out_of_core;
  if (!a.memory_limit.is_none())
    fo.memory_limit = py::isinstance<py::str>(a.memory_limit) ? parseByteSize(a.memory_limit.cast<std::string>())
                                                              : a.memory_limit.cast<std::size_t>();
  fo.streaming.chunk_columns = a.chunk_columns;
  fo.dataset_name = data_arg.name();
  fo.validate();
  *sweep_out = !fo.orders.empty();
  const Progress prog = bridge.progress();
  FitDatasetResult fit;
  {
    const ComputeScope compute;
    fit = data_arg.dataset ? fitDataset(*data_arg.dataset, fo, prog) : fitDataset(data_arg.path, fo, prog);
  }
  *shared_out = fit.warnings;
  py::list out;
  for (auto& f : fit.models) {
    auto pm = std::make_shared<Model>();
    pm->content = std::move(f.content);
    pm->content.created_by = kCreatedBy;
    pm->result = std::move(f.result);
    out.append(pm);
  }
  return out;
}

DatasetArg datasetArg(const py::object& obj) {
  DatasetArg d;
  if (py::isinstance<Dataset>(obj)) {
    d.dataset = obj.cast<std::shared_ptr<Dataset>>();
  } else if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    d.path = py::str(py::module_::import("os").attr("fspath")(obj));
  } else {
    throw InputError("dataset: expected a snaprom.Dataset or a path");
  }
  return d;
}

// rho as n_rho × N: scalar (frozen, n_rho = 1), (T,) (n_rho = 1), (T, n_rho).
Eigen::MatrixXd rhoTrajectory(const py::object& rho, Eigen::Index n_rho, Eigen::Index N) {
  const CArray a = CArray::ensure(rho);
  if (!a) {
    PyErr_Clear();
    throw InputError("simulate: rho is not convertible to a float64 array");
  }
  if (a.ndim() == 0 || (a.ndim() == 1 && a.shape(0) == 1 && N != 1)) {
    if (n_rho != 1)
      throw InputError("simulate: a scalar rho needs n_rho = 1; the model has n_rho = " +
                       std::to_string(n_rho));
    return Eigen::MatrixXd::Constant(1, N, a.data()[0]);
  }
  return timeMajor(rho, "simulate: rho", -1).map;  // sizes checked by the simulator (its messages)
}

py::dict localModelDict(const LocalModel& p) {
  py::dict d;
  d["F"] = p.F;
  d["G"] = p.G;
  d["H"] = p.H;
  d["D"] = p.D;
  if (p.algebraic()) {
    d["L"] = p.L;
    d["P"] = p.P;
  }
  d["zbar"] = p.zbar;
  d["ubar"] = p.ubar;
  d["ybar"] = p.ybar;
  if (p.xbar.size() > 0) d["xbar"] = p.xbar;
  if (p.W.size() > 0) d["W"] = p.W;
  if (p.hsv.size() > 0) d["hsv"] = p.hsv;
  d["diagnostics"] = p.diagnostics;
  return d;
}

py::object simulateModel(const Model& model, const py::object& rho, const py::object& u_obj,
                         const py::object& x0, const py::object& z0, const py::object& out_of_grid,
                         const std::string& bank_interpolation, bool lift_states, bool full) {
  const LpvModel& m = model.content.lpv;
  const TimeMajor u = timeMajor(u_obj, "simulate: u", -1);  // n_u checked by the simulator
  const Eigen::Index N = u.map.cols();
  const Eigen::MatrixXd r = rhoTrajectory(rho, m.grid.dimension(), N);
  const OutOfGrid policy = out_of_grid.is_none() ? m.out_of_grid : outOfGridFromString(py::str(out_of_grid));
  Eigen::VectorXd x0v;
  if (!x0.is_none()) {
    const CArray xa = CArray::ensure(x0);
    if (!xa || xa.ndim() != 1) {
      PyErr_Clear();
      throw InputError("simulate: x0 must be a 1-D array (n_x)");
    }
    x0v = Eigen::Map<const Eigen::VectorXd>(xa.data(), xa.shape(0));
  }
  Eigen::MatrixXd y, x, z;
  Warnings warnings;
  Eigen::Index outside = 0;
  if (model.isBank()) {
    if (!z0.is_none())
      throw InputError("simulate: a " + m.method +
                       " bank has no common reduced state z0; pass x0 (n_x) or nothing");
    const AdmdcBank b = bankFromContent(model.content, model.file.empty() ? "model" : model.file);
    BankSimulationOptions bo;
    bo.interpolation = bankInterpolationFromString(bank_interpolation);
    bo.out_of_grid = policy;
    bo.lift_states = lift_states && b.nx() > 0;
    bo.initial_state = x0v;
    const ComputeScope compute;
    BankSimulationResult res = simulateBank(b, r, u.map, bo);
    y = std::move(res.y);
    x = std::move(res.x);
    warnings = std::move(res.warnings);
    outside = res.outside_samples;
  } else {
    LpvModel mm = m;
    mm.out_of_grid = policy;
    Eigen::VectorXd zs = Eigen::VectorXd::Zero(mm.nz());
    if (!z0.is_none() && !x0.is_none()) throw InputError("simulate: give x0 or z0, not both");
    if (!z0.is_none()) {
      const CArray za = CArray::ensure(z0);
      if (!za || za.ndim() != 1) {
        PyErr_Clear();
        throw InputError("simulate: z0 must be a 1-D array (n_z)");
      }
      zs = Eigen::Map<const Eigen::VectorXd>(za.data(), za.shape(0));
    } else if (x0v.size() > 0) {
      zs = initialReducedState(mm, r.col(0), x0v);
    }
    LpvSimulationOptions so;
    so.lift_states = lift_states && mm.hasBasis();
    const ComputeScope compute;
    LpvSimulationResult res = simulate(mm, r, u.map, zs, so);
    y = std::move(res.y);
    x = std::move(res.x);
    z = std::move(res.z);
    warnings = std::move(res.warnings);
    outside = res.outside_samples;
  }
  emitWarnings(warnings, "simulate");
  if (!full) return toTimeMajor(std::move(y));
  py::dict d;
  d["y"] = toTimeMajor(std::move(y));
  d["z"] = z.size() > 0 ? py::object(toTimeMajor(std::move(z))) : py::object(py::none());
  d["x"] = x.size() > 0 ? py::object(toTimeMajor(std::move(x))) : py::object(py::none());
  d["outside_samples"] = outside;
  d["warnings"] = warningsList(warnings);
  return std::move(d);
}

StandardFormResult standardFormOf(const Model& model, const py::object& rho, const std::string& variant,
                                  const py::object& out_of_grid) {
  const LpvModel& m = model.content.lpv;
  const CArray a = CArray::ensure(rho);
  if (!a || a.ndim() > 1) {
    PyErr_Clear();
    throw InputError("state_space: rho must be a number or a 1-D array of n_rho = " +
                     std::to_string(m.grid.dimension()) + " entries");
  }
  const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(a.data(), a.ndim() == 0 ? 1 : a.shape(0));
  StandardFormOptions o;
  o.variant = standardFormVariantFromString(variant);
  if (!out_of_grid.is_none()) {
    const OutOfGrid p = outOfGridFromString(py::str(out_of_grid));
    o.out_of_grid = p == OutOfGrid::error   ? StandardFormOptions::Policy::error
                    : p == OutOfGrid::clamp ? StandardFormOptions::Policy::clamp
                                            : StandardFormOptions::Policy::extrapolate;
  }
  return standardForm(m, r, o);
}

py::dict diagnosticsOf(const Model& model) {
  const LpvModel& m = model.content.lpv;
  py::dict d;
  d["method"] = m.method;
  d["order"] = model.content.effectiveOrder();
  py::list pts;
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    py::dict p(py::arg("id") = m.pointId(static_cast<Eigen::Index>(j)),
               py::arg("rho") = Eigen::VectorXd(m.grid.point(static_cast<Eigen::Index>(j))));
    for (const auto& [k, v] : m.points[j].diagnostics) p[py::str(k)] = v;
    pts.append(p);
  }
  d["points"] = pts;
  d["model_warnings"] = warningsList(m.warnings);
  if (model.result) {
    const RomResult& r = *model.result;
    d["spectral_radius"] = r.spectral_radius;
    d["regression_residual"] = r.regression_residual;
    d["regression_rank"] = r.regression_rank;
    d["regression_columns"] = r.regression_columns;
    d["truncation_rank"] = r.truncation_rank;
    d["basis_singular_values"] = r.basis_singular_values;
    d["point_singular_values"] = r.point_singular_values;
    d["warnings"] = warningsList(r.warnings);
    d["timings"] = timingsDict(r.timings);
  }
  if (!model.isBank() && !m.points.empty()) {
    const LpvDiagnostics ld = diagnose(m);
    d["all_stable"] = ld.all_stable;
    d["max_spectral_radius"] = ld.max_spectral_radius;
    d["max_relative_jump"] = ld.max_relative_jump;
    d["max_principal_angle_deg"] = ld.max_principal_angle_deg;
    d["lpv_warnings"] = warningsList(ld.warnings);
    py::list poles;
    for (const auto& p : ld.points) poles.append(p.poles);
    d["poles"] = poles;
  }
  return d;
}

std::string summaryOf(const Model& model) {
  const LpvModel& m = model.content.lpv;
  std::string s = "snaprom model: " + m.method + ", n_z = " + std::to_string(model.content.effectiveOrder()) +
                  ", n_u = " + std::to_string(m.nu()) + ", n_y = " + std::to_string(m.ny()) +
                  ", n_g = " + std::to_string(m.grid.size()) + ", dt = " + std::to_string(m.dt) +
                  (m.algebraic() ? ", algebraic (L, P)" : "") +
                  (model.isBank() ? "; a bank of local models with their own bases (simulated as a bank, "
                                    "never interpolated)"
                                  : "; LPV (" + std::string(toString(m.interpolation)) +
                                        " interpolation, out of grid: " + toString(m.out_of_grid) + ")");
  if (model.result) s += "\n" + model.result->summary();
  if (!model.summary_text.empty()) s += "\n" + model.summary_text;
  return s;
}

}  // namespace

DatasetArg toDatasetArg(const py::object& obj) {
  return datasetArg(obj);
}

std::shared_ptr<const Dataset> materialize(const DatasetArg& d, const ReadOptions& ro) {
  if (d.dataset) return d.dataset;
  const ComputeScope compute;
  return std::make_shared<Dataset>(readDataset(d.path, ro));
}

void bindModel(py::module_& m) {
  py::class_<StandardFormResult>(m, "StandardForm", R"doc(
A frozen local model in standard state-space form (lpv/standard_form.h): A, B, C, D, dt for
scipy.signal.dlti / python-control ss(); the operating point ubar, ybar (u = ubar + u~, y = ybar + y~);
the algebraic terms L, P; p_norm = ||P||_2, exact (False when 'standard' dropped a nonzero P).)doc")
      .def_readonly("A", &StandardFormResult::A)
      .def_readonly("B", &StandardFormResult::B)
      .def_readonly("C", &StandardFormResult::C)
      .def_readonly("D", &StandardFormResult::D)
      .def_readonly("dt", &StandardFormResult::dt)
      .def_readonly("rho", &StandardFormResult::rho)
      .def_readonly("L", &StandardFormResult::L)
      .def_readonly("P", &StandardFormResult::P)
      .def_readonly("ubar", &StandardFormResult::ubar)
      .def_readonly("ybar", &StandardFormResult::ybar)
      .def_readonly("p_norm", &StandardFormResult::p_norm)
      .def_readonly("exact", &StandardFormResult::exact)
      .def_readonly("outside", &StandardFormResult::outside)
      .def_property_readonly("variant", [](const StandardFormResult& r) { return toString(r.variant); })
      .def_property_readonly("warnings", [](const StandardFormResult& r) { return warningsList(r.warnings); })
      .def(
          "initial_state",
          [](const StandardFormResult& r, const Eigen::VectorXd& z0, const Eigen::VectorXd& u0) {
            return r.initialState(z0, u0 - r.ubar);
          },
          py::arg("z0"), py::arg("u0"),
          "Initial state of this realisation for the model's reduced state z0 and the first input u0 "
          "(absolute, not a deviation): xi_0 = z0 - L (u0 - ubar), or [xi_0; u0 - ubar] (advanced_input).")
      .def("summary", &StandardFormResult::summary);

  py::class_<Model, ModelPtr>(m, "Model", R"doc(
A fitted or loaded snaprom model: an LPV model (BMD, IOROM, model-based reductions) simulated by seed
003 eq. (20), or an aDMDc/DMDc bank of local models with their own bases, simulated as a bank (its
members are never interpolated).)doc")
      .def_property_readonly("method", [](const Model& x) { return x.content.lpv.method; })
      .def_property_readonly("order", [](const Model& x) { return x.content.effectiveOrder(); })
      .def_property_readonly("nz", [](const Model& x) { return x.content.lpv.nz(); })
      .def_property_readonly("nu", [](const Model& x) { return x.content.lpv.nu(); })
      .def_property_readonly("ny", [](const Model& x) { return x.content.lpv.ny(); })
      .def_property_readonly("n_rho", [](const Model& x) { return x.content.lpv.grid.dimension(); })
      .def_property_readonly("dt", [](const Model& x) { return x.content.lpv.dt; })
      .def_property_readonly("algebraic", [](const Model& x) { return x.content.lpv.algebraic(); })
      .def_property_readonly("is_bank", &Model::isBank)
      .def_property_readonly("grid",
                             [](const Model& x) { return Eigen::MatrixXd(x.content.lpv.grid.points()); })
      .def_property_readonly("parameter_names",
                             [](const Model& x) { return x.content.lpv.grid.parameterNames(); })
      .def_property_readonly("interpolation",
                             [](const Model& x) { return toString(x.content.lpv.interpolation); })
      .def_property_readonly("out_of_grid",
                             [](const Model& x) { return toString(x.content.lpv.out_of_grid); })
      .def_property_readonly("V", [](const Model& x) { return x.content.lpv.V; })
      .def_property_readonly("options_json", [](const Model& x) { return x.content.lpv.options_json; })
      .def_property_readonly("file", [](const Model& x) { return x.file; })
      .def_property_readonly("point_ids",
                             [](const Model& x) {
                               std::vector<std::string> v;
                               for (Eigen::Index j = 0; j < x.content.lpv.grid.size(); ++j)
                                 v.push_back(x.content.lpv.pointId(j));
                               return v;
                             })
      .def(
          "local_model",
          [](const Model& x, long j) {
            const auto& pts = x.content.lpv.points;
            if (j < 0 || j >= static_cast<long>(pts.size()))
              throw InputError("local_model: index " + std::to_string(j) +
                               " out of range (n_g = " + std::to_string(pts.size()) + ")");
            return localModelDict(pts[static_cast<std::size_t>(j)]);
          },
          py::arg("j"),
          "Matrices, trims and diagnostics of grid point j (deviation form, lpv/local_model.h).")
      .def("simulate", &simulateModel, py::arg("rho"), py::arg("u"), py::arg("x0") = py::none(),
           py::arg("z0") = py::none(), py::arg("out_of_grid") = py::none(),
           py::arg("bank_interpolation") = "linear", py::arg("lift_states") = false, py::arg("full") = false,
           R"doc(
Predicted outputs y (T, n_y) for inputs u (T, n_u) along rho: a number (frozen, n_rho = 1), (T,) or
(T, n_rho). Same conventions as `snaprom simulate`: LPV models start from z0 (default 0) or from the
full-order state x0 (n_x) by z0 = W(rho_0)^T (x0 - xbar) (or the basis coordinates); banks run every
member from its trim (or from x0 in each member's basis when x0 is given; `snaprom simulate` never
passes x0 to a bank) and interpolate the outputs (bank_interpolation 'linear' or 'spline').
out_of_grid overrides the model's policy. full=True returns a dict with y, z, x (lifted states when
lift_states and a basis), outside_samples, warnings.)doc")
      .def(
          "state_space",
          [](const Model& x, const py::object& rho, const std::string& variant,
             const py::object& out_of_grid) {
            const StandardFormResult r = standardFormOf(x, rho, variant, out_of_grid);
            emitWarnings(r.warnings, "state_space");
            return py::make_tuple(r.A, r.B, r.C, r.D, r.dt);
          },
          py::arg("rho"), py::arg("variant") = "standard", py::arg("out_of_grid") = py::none(),
          R"doc(
(A, B, C, D, dt) of the local model frozen at rho, in deviations u~ = u - ubar, y~ = y - ybar
(lpv/standard_form.h): 'standard' has state xi = z - L u~, B = G + F L, D = D + H L and drops the
P u~_{k+1} term (warning when P != 0); 'advanced_input' is exact with state [xi; u~_k] and input
u~_{k+1}. A bank is refused between grid points. standard_form() also returns ubar, ybar, L, P.)doc")
      .def("standard_form", &standardFormOf, py::arg("rho"), py::arg("variant") = "standard",
           py::arg("out_of_grid") = py::none(), "The full StandardForm result at rho.")
      .def(
          "save",
          [](Model& x, const std::string& path, bool basis, bool test_spaces, bool state_trims) {
            ModelWriteOptions wo;
            wo.write_basis = basis;
            wo.write_test_spaces = test_spaces;
            wo.write_state_trims = state_trims;
            ModelFileContent c = x.content;
            if (!basis)
              for (auto& e : c.bank) e.arrays.erase("Uhat");
            {
              const ComputeScope compute;
              writeModelFile(c, path, wo);
            }
            x.file = path;
          },
          py::arg("path"), py::arg("basis") = true, py::arg("test_spaces") = true,
          py::arg("state_trims") = true,
          "Write the model file (lpv/model_file.h) atomically; basis=False is `snaprom fit --no-basis`.")
      .def("summary", &summaryOf, "One paragraph: method, sizes, and the fit's diagnostics when fitted here.")
      .def_property_readonly("diagnostics", &diagnosticsOf,
                             "Per-point diagnostics, the fit's ranks/residuals/singular values/warnings "
                             "(when fitted here), and LPV consistency (poles, neighbour jumps).")
      .def("__repr__", [](const Model& x) {
        return "<snaprom.Model " + x.content.lpv.method +
               " n_z=" + std::to_string(x.content.effectiveOrder()) +
               " n_g=" + std::to_string(x.content.lpv.grid.size()) + (x.isBank() ? " bank" : "") + ">";
      });

  m.def(
      "parse_orders", [](const std::string& spec) { return parseOrderSpec(spec); }, py::arg("spec"),
      "The order grammar of every snaprom command: N, A:B, A:STEP:B (MATLAB) or lists of these.");

  m.def(
      "load_model",
      [](const std::string& path) {
        auto pm = std::make_shared<Model>();
        {
          const ComputeScope compute;
          pm->content = readModelFileContent(path);
        }
        if (!pm->content.hasLpv()) throw FileError(path, "points", "model file holds no local models");
        pm->file = path;
        return pm;
      },
      py::arg("path"), "Read and validate a model file written by `snaprom fit`, `reduce` or Model.save.");

  m.def("_fit",
        [](const py::object& dataset, const std::string& method, int order, const py::object& orders,
           const py::object& algebraic, const std::string& gramian, int gramian_order, bool hsv_weighting,
           double hsv_threshold, double test_space_rcond, double regression_rtol, const std::string& basis,
           const std::string& truncation_rule, int truncation, int truncation_offset, double gd_beta,
           const std::string& interpolation, const std::string& out_of_grid, const std::string& role,
           bool out_of_core, const py::object& memory_limit, long chunk_columns, const py::object& progress) {
          FitArgs a;
          a.method = method;
          a.order = order;
          a.orders = orders;
          a.algebraic = algebraic;
          a.gramian = gramian;
          a.gramian_order = gramian_order;
          a.hsv_weighting = hsv_weighting;
          a.hsv_threshold = hsv_threshold;
          a.test_space_rcond = test_space_rcond;
          a.regression_rtol = regression_rtol;
          a.basis = basis;
          a.truncation_rule = truncation_rule;
          a.truncation = truncation;
          a.truncation_offset = truncation_offset;
          a.gd_beta = gd_beta;
          a.interpolation = interpolation;
          a.out_of_grid = out_of_grid;
          a.role = role;
          a.out_of_core = out_of_core;
          a.memory_limit = memory_limit;
          a.chunk_columns = chunk_columns;
          const DatasetArg d = datasetArg(dataset);
          const ProgressBridge bridge(progress);
          bool sweep = false;
          Warnings shared;
          py::list models;
          try {
            models = fitModels(d, a, bridge, &sweep, &shared);
          } catch (const snaprom::Error&) {
            bridge.rethrow();
            throw;
          }
          emitWarnings(shared, "fit " + method);
          for (std::size_t i = 0; i < models.size(); ++i) {
            const RomResult& r = *models[i].cast<ModelPtr>()->result;
            Warnings w;  // as `snaprom fit`: the bank's not_lpv warning once
            for (const auto& x : r.warnings)
              if (x.code != "not_lpv" || i == 0) w.push_back(x);
            emitWarnings(w, "fit " + method + " n_z = " + std::to_string(r.order));
          }
          return py::make_tuple(models, sweep);
        });
}

}  // namespace snaprom::python
