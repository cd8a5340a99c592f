#include "studies/compare.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <iomanip>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/memory_budget.h"
#include "io/snapshot_conventions.h"
#include "report/svg_plot.h"
#include "studies/error_metrics.h"
#include "studies/findings.h"

namespace snaprom {

// ------------------------------------------------------------------------------------ options
std::vector<int> CompareOptions::defaultOrders(int n) {
  std::vector<int> o(n);
  std::iota(o.begin(), o.end(), 1);
  return o;
}

void CompareOptions::validate() const {
  if (methods.empty()) throw OptionError("methods", "(empty)", "give at least one method");
  if (orders.empty()) throw OptionError("orders", "(empty)", "give at least one order");
  for (int o : orders)
    if (o < 1) throw OptionError("orders", std::to_string(o), "orders must be >= 1");
  if (detail_order < 1) throw OptionError("detail_order", std::to_string(detail_order), "must be >= 1");
  static const std::set<std::string> known = {"S1", "S2", "S3", "S4", "LOSO"};
  for (const auto& s : studies)
    if (!known.count(s)) throw OptionError("study", s, "expected S1, S2, S3, S4 or LOSO");
  for (int g : grid_sizes)
    if (g < 2) throw OptionError("grid_sizes", std::to_string(g), "grid sizes must be >= 2");
  method_options.validate();
  gramians.validate();
}

// ------------------------------------------------------------------------------------ helpers
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool contains(const std::string& s, const std::string& sub) {
  return lower(s).find(sub) != std::string::npos;
}

// Signal family from a run name: sine, chirp, prbs or "" (unknown).
std::string signalOf(const std::string& name) {
  for (const char* s : {"sine", "chirp", "prbs"})
    if (contains(name, s)) return s;
  if (contains(name, "sin")) return "sine";
  return "";
}

bool wants(const CompareOptions& o, const std::string& s) {
  return std::find(o.studies.begin(), o.studies.end(), s) != o.studies.end();
}

std::string outputNameOf(const Dataset& d, Eigen::Index i) {
  if (i < static_cast<Eigen::Index>(d.channels.outputs.size()) && !d.channels.outputs[i].empty())
    return d.channels.outputs[i];
  return "y" + std::to_string(i);
}

int primaryOutputIndex(const Dataset& d, const std::string& spec) {
  const Eigen::Index ny = d.ny();
  if (!spec.empty()) {
    for (Eigen::Index i = 0; i < ny; ++i)
      if (outputNameOf(d, i) == spec) return static_cast<int>(i);
    try {
      std::size_t pos = 0;
      const int v = std::stoi(spec, &pos);
      if (pos == spec.size() && v >= 0 && v < ny) return v;
    } catch (const std::exception&) {
    }
    throw OptionError("output", spec, "no output with that name or index (n_y = " + std::to_string(ny) + ")");
  }
  for (Eigen::Index i = 0; i < ny; ++i)
    if (contains(outputNameOf(d, i), "eta") || contains(outputNameOf(d, i), "bending"))
      return static_cast<int>(i);
  return 0;
}

// Indices of the "other outputs" of S4: C_L, C_m, C_D by name (case-sensitive on the letter after C,
// so that the roll moment C_l is not taken for the lift C_L); otherwise every non-primary output.
std::vector<int> otherOutputs(const Dataset& d, int primary) {
  std::vector<int> out;
  for (const char* want : {"CL", "CM", "CD"}) {
    for (Eigen::Index i = 0; i < d.ny(); ++i) {
      std::string n;
      for (char c : outputNameOf(d, i))
        if (c != '_' && c != ' ') n += c;
      if (n.size() > 2 && (n[0] == 'd' || n.rfind("delta", 0) == 0))
        n = n.substr(n[0] == 'd' && n.rfind("delta", 0) != 0 ? 1 : 5);
      if (n.size() >= 2 && n[0] == 'C' && (n[1] == want[1] || (want[1] == 'M' && n[1] == 'm')) &&
          (n.size() == 2 || !std::isalpha(static_cast<unsigned char>(n[2])))) {
        if (std::find(out.begin(), out.end(), static_cast<int>(i)) == out.end())
          out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  if (out.empty())
    for (Eigen::Index i = 0; i < d.ny(); ++i)
      if (i != primary) out.push_back(static_cast<int>(i));
  return out;
}

struct Training {
  RomData data;
  std::vector<std::size_t> point_index;  // dataset point of each RomData point
  int output_lag = 0;
};

Training trainingData(const Dataset& d, const std::vector<std::size_t>& points) {
  Training t;
  Eigen::MatrixXd g(points.size(), d.points.front().rho.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const GridPoint& p = d.points[points[k]];
    const SnapshotOptions so = snapshotOptionsFromAttributes(d, p);
    t.output_lag = so.output_lag;
    const auto runs = p.runsWithRole(RunRole::training);
    if (runs.empty()) throw InputError("points/" + p.id + ": no training runs");
    t.data.points.push_back(SnapshotSet::build(runs, p.trim ? &*p.trim : nullptr, so, "points/" + p.id));
    g.row(k) = p.rho.transpose();
  }
  t.data.grid =
      Grid(g, d.parameter_names.size() == static_cast<std::size_t>(g.cols()) ? d.parameter_names
                                                                             : std::vector<std::string>{});
  t.point_index = points;
  return t;
}

// A validation case: inputs, recorded outputs and parameter along the run.
struct Case {
  std::string name, signal;
  const Trajectory* run = nullptr;
  Eigen::MatrixXd rho;  // n_rho × N
};

Eigen::MatrixXd frozenRho(const Eigen::VectorXd& rho, Eigen::Index n) {
  return rho.replicate(1, n);
}

// Error curve of one method sweep on one case; optionally keeps the prediction at `detail_order`.
ErrorCurve evaluate(const MethodSweep& sweep, const Case& c, const RomData& data, int lag,
                    const ErrorNormalisation& scale, const std::string& study, int detail_order,
                    Eigen::MatrixXd* detail_prediction, Eigen::MatrixXd* aligned_truth) {
  ErrorCurve curve;
  curve.study = study;
  curve.case_name = c.name;
  curve.method = toString(sweep.method);
  const Trajectory& r = *c.run;
  const Eigen::Index N = r.u.cols();
  const Eigen::Index M = N - lag;  // ŷ_k predicts y_{k+lag}
  const Eigen::MatrixXd truth = r.y.middleCols(lag, M);
  const Eigen::MatrixXd ybar = outputTrimAlong(data, c.rho.middleCols(lag, M));
  Eigen::VectorXd x0;
  if (r.hasStates()) x0 = r.x.col(0);
  for (const auto& m : sweep.models) {
    const Prediction p = predict(m, c.rho, r.u, r.hasStates() ? &x0 : nullptr);
    const Eigen::MatrixXd yhat = p.y.leftCols(M);
    curve.orders.push_back(m.order);
    RelativeError e = relativeError(truth, yhat, ybar, scale);
    curve.errors.push_back(std::move(e.percent));
    curve.floored.push_back(std::move(e.floored));
    curve.seconds_per_step.push_back(p.seconds_per_step);
    if (detail_prediction && m.order == detail_order) *detail_prediction = yhat;
  }
  if (aligned_truth) *aligned_truth = truth;
  return curve;
}

std::vector<std::size_t> subsetIndices(std::size_t n, int ng) {
  std::vector<std::size_t> idx;
  if (ng >= static_cast<int>(n)) {
    idx.resize(n);
    std::iota(idx.begin(), idx.end(), 0);
    return idx;
  }
  for (int k = 0; k < ng; ++k) {
    const std::size_t i = static_cast<std::size_t>(std::lround(double(k) * double(n - 1) / double(ng - 1)));
    if (idx.empty() || idx.back() != i) idx.push_back(i);
  }
  return idx;
}

// Every method of `full` fitted again on the grid points `indices` (S3 sub-grids, LOSO), with the
// Gramians of those points (a point's Gramian does not depend on the grid). A method that cannot be
// fitted there is left out with a warning.
struct Refit {
  Training training;
  std::vector<MethodSweep> sweeps;
};

Refit refitOnPoints(const Dataset& d, const std::vector<std::size_t>& indices,
                    const std::vector<MethodSweep>& full, const std::vector<GramianFactors>& gram,
                    const CompareOptions& options, Warnings& warnings) {
  Refit out{trainingData(d, indices), {}};
  std::vector<GramianFactors> g;
  if (!gram.empty())
    for (std::size_t i : indices) g.push_back(gram[i]);
  for (const auto& s0 : full) {
    try {
      out.sweeps.push_back(fitMethodSweep(s0.method, out.training.data, g.empty() ? nullptr : &g,
                                          options.orders, options.method_options));
    } catch (const InputError& e) {
      warnings.push_back(
          {"method_skipped", std::string(toString(s0.method)) + " on a sub-grid: " + e.what()});
    }
  }
  return out;
}

}  // namespace

std::vector<int> summaryOrders(const std::vector<int>& available, int extra) {
  std::vector<int> out;
  for (int o : {1, 2, 4, 6, 8, 10, 14, 20, 30, 40})
    if (std::find(available.begin(), available.end(), o) != available.end()) out.push_back(o);
  for (int e : {extra, available.empty() ? 0 : *std::max_element(available.begin(), available.end())})
    if (e > 0 && std::find(available.begin(), available.end(), e) != available.end() &&
        std::find(out.begin(), out.end(), e) == out.end())
      out.push_back(e);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<const ErrorCurve*> CompareResult::curvesOf(const std::string& study,
                                                       const std::string& case_name) const {
  std::vector<const ErrorCurve*> out;
  for (const auto& c : curves)
    if (c.study == study && (case_name.empty() || c.case_name == case_name)) out.push_back(&c);
  return out;
}

// ------------------------------------------------------------------------------------ the studies
CompareResult runComparison(const Dataset& d, const CompareOptions& options, const Progress& progress,
                            const std::string& dataset_name) {
  options.validate();
  if (d.points.empty()) throw InputError(dataset_name + ": no grid points");
  CompareResult res;
  res.dataset = dataset_name;
  const Eigen::Index ny = d.ny();
  for (Eigen::Index i = 0; i < ny; ++i) {
    res.output_names.push_back(outputNameOf(d, i));
    res.output_units.push_back(i < static_cast<Eigen::Index>(d.channels.output_units.size())
                                   ? d.channels.output_units[static_cast<std::size_t>(i)]
                                   : std::string());
  }
  if (!d.parameter_names.empty()) res.parameter_name = d.parameter_names.front();
  if (!d.channels.parameter_units.empty()) res.parameter_unit = d.channels.parameter_units.front();
  res.primary_output = primaryOutputIndex(d, options.primary_output);
  res.other_outputs = otherOutputs(d, res.primary_output);
  for (const auto& p : d.points) res.grid.push_back(p.rho(0));

  std::vector<std::size_t> all(d.points.size());
  std::iota(all.begin(), all.end(), 0);
  const auto t_setup = std::chrono::steady_clock::now();
  Training full = trainingData(d, all);
  const int lag = full.output_lag;
  res.error_scale.output_range = trainingOutputRange(d);

  // Gramians once for all points (a point's Gramian does not depend on the grid).
  std::vector<GramianFactors> gram;
  const bool need_bmd =
      std::find(options.methods.begin(), options.methods.end(), Method::bmd) != options.methods.end();
  if (need_bmd) {
    reportProgress(progress, "Gramians", 0, 1);
    DatasetGramians g = gramiansForDataset(d, full.data.points, options.gramians);
    gram = std::move(g.points);
    res.gramian_source = std::string(toString(g.used)) + " (" + g.reason + ")";
    for (auto& w : g.warnings) res.warnings.push_back(w);
    reportProgress(progress, "Gramians", 1, 1);
  }
  res.timings.emplace_back("setup",
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t_setup).count());

  // Full-grid sweeps.
  std::vector<MethodSweep> sweeps;
  for (std::size_t m = 0; m < options.methods.size(); ++m) {
    reportProgress(progress, "Fitting", m, options.methods.size());
    std::vector<int> orders = options.orders;
    if (std::find(orders.begin(), orders.end(), options.detail_order) == orders.end())
      orders.push_back(options.detail_order);
    try {
      sweeps.push_back(fitMethodSweep(options.methods[m], full.data, need_bmd ? &gram : nullptr, orders,
                                      options.method_options));
    } catch (const InputError& e) {
      // A method that cannot be fitted at any requested order is left out, not fatal.
      res.skipped.push_back(std::string(toString(options.methods[m])) + ": not fitted: " + e.what());
      res.warnings.push_back({"method_skipped", std::string(toString(options.methods[m])) + ": " + e.what()});
      continue;
    }
    res.fit_seconds[toString(options.methods[m])] = sweeps.back().fit_seconds;
    for (auto& w : sweeps.back().warnings) res.warnings.push_back(w);
  }
  reportProgress(progress, "Fitting", options.methods.size(), options.methods.size());

  // Pole migration at the detail order.
  for (const auto& s : sweeps)
    for (const auto& m : s.models) {
      if (m.order != options.detail_order) continue;
      PoleSet ps;
      ps.method = toString(s.method);
      ps.order = m.order;
      for (std::size_t j = 0; j < d.points.size(); ++j) {
        const Eigen::MatrixXd& F = m.lpv ? m.lpv->points[j].F : m.bank->members[j].model.F;
        Eigen::VectorXcd lam = F.eigenvalues();
        if (d.dt > 0)
          for (Eigen::Index i = 0; i < lam.size(); ++i) lam(i) = std::log(lam(i)) / d.dt;
        ps.rho.push_back(d.points[j].rho(0));
        ps.poles.push_back(lam);
      }
      res.poles.push_back(std::move(ps));
    }

  // The detail-order models as `snaprom plot` shows them (studies/model_plots.h), without their bases.
  {
    std::vector<ReferenceModel> refs;
    for (const auto& p : d.points)
      if (p.model) refs.push_back({p.id, p.rho, *p.model});
    ModelChannels ch;
    ch.parameter_units = d.channels.parameter_units;
    ch.inputs = d.channels.inputs;
    ch.input_units = d.channels.input_units;
    ch.outputs = res.output_names;
    ch.output_units = res.output_units;
    for (const auto& s : sweeps)
      for (const auto& m : s.models) {
        if (m.order != options.detail_order) continue;
        ModelFileContent c;
        if (m.lpv) {
          c.lpv.method = m.lpv->method;
          // The rom fits leave dt to the caller (fit writes it into the model file): the data's.
          c.lpv.dt = m.lpv->dt > 0 ? m.lpv->dt : d.dt;
          c.lpv.grid = m.lpv->grid;
          c.lpv.points = m.lpv->points;
        } else {
          c.lpv.method = toString(s.method);
          c.lpv.dt = d.dt;
          c.lpv.grid = m.bank->grid;
          for (const auto& mem : m.bank->members) c.lpv.points.push_back(mem.model);
        }
        for (auto& p : c.lpv.points) p.W.resize(0, 0), p.xbar.resize(0);
        c.order = m.order;
        c.channels = ch;
        ModelPlotSet mp;
        mp.method = toString(s.method);
        mp.summary = summarizeModel(c);
        mp.channels = ch;
        try {
          mp.sigma = sigmaMaxPlot(c, refs, {}, "sigma_max_" + mp.method);
        } catch (const InputError& e) {
          res.warnings.push_back({"plot_skipped", mp.method + ": no σ_max plot: " + e.what()});
        }
        for (auto& w : mp.sigma.warnings) res.warnings.push_back(w);
        res.model_plots.push_back(std::move(mp));
      }
  }

  // Cases.
  std::vector<Case> s1_cases, sweep_cases;
  for (const auto& p : d.points)
    for (const auto& r : p.runs)
      if (r.role == RunRole::validation && signalOf(r.name) == "sine")
        s1_cases.push_back({p.id + "/" + r.name, "sine", &r, frozenRho(p.rho, r.u.cols())});
  if (s1_cases.size() > 3) {  // three points spread over the grid (seed 003: 30, 40, 50 m/s)
    std::vector<Case> pick = {s1_cases.front(), s1_cases[s1_cases.size() / 2], s1_cases.back()};
    s1_cases = pick;
  }
  for (const auto& s : d.sweeps)
    if (s.role == RunRole::validation || s.role == RunRole::training) {
      if (s.rho.rows() != d.points.front().rho.size() || s.rho.cols() != s.u.cols())
        throw InputError(dataset_name + ": sweeps/" + s.name + "/rho has " + std::to_string(s.rho.rows()) +
                         " × " + std::to_string(s.rho.cols()) + " entries, expected " +
                         std::to_string(d.points.front().rho.size()) + " × " + std::to_string(s.u.cols()));
      sweep_cases.push_back({"sweeps/" + s.name, signalOf(s.name), &s, s.rho});
    }

  const std::size_t total_steps = 4;
  std::size_t step = 0;
  // S1.
  if (wants(options, "S1")) {
    reportProgress(progress, "S1 fixed-speed runs", step, total_steps);
    if (s1_cases.empty()) {
      res.skipped.push_back(
          "S1: no fixed-parameter validation runs with a sine input (role validation, name containing "
          "'sine')");
    } else {
      for (const auto& c : s1_cases)
        for (const auto& s : sweeps)
          res.curves.push_back(
              evaluate(s, c, full.data, lag, res.error_scale, "S1", options.detail_order, nullptr, nullptr));
      res.ran.push_back("S1");
    }
  }
  ++step;
  // S2 (+ time histories, S4).
  if (wants(options, "S2") || wants(options, "S4")) {
    reportProgress(progress, "S2 manoeuvres", step, total_steps);
    if (sweep_cases.empty()) {
      res.skipped.push_back(
          "S2/S4: the dataset has no parameter-varying sweep (/sweeps); leave-one-point-out runs instead");
    } else {
      std::map<std::string, std::vector<double>> sim;
      for (const auto& c : sweep_cases) {
        TimeHistory h;
        h.case_name = c.name;
        h.order = options.detail_order;
        for (const auto& s : sweeps) {
          Eigen::MatrixXd pred;
          ErrorCurve curve =
              evaluate(s, c, full.data, lag, res.error_scale, "S2", options.detail_order, &pred, &h.truth);
          for (std::size_t k = 0; k < curve.orders.size(); ++k)
            if (curve.orders[k] == options.detail_order)
              sim[curve.method].push_back(curve.seconds_per_step[k]);
          if (pred.size() > 0) h.predicted[curve.method] = pred;
          res.curves.push_back(std::move(curve));
        }
        const Eigen::Index M = h.truth.cols();
        h.t = Eigen::VectorXd::LinSpaced(M, lag * d.dt, (M - 1 + lag) * d.dt);
        h.rho = c.rho.row(0).segment(lag, M).transpose();
        res.histories.push_back(std::move(h));
      }
      for (auto& [m, v] : sim) res.sim_seconds_per_step[m] = medianOfFinite(v);
      if (wants(options, "S2")) res.ran.push_back("S2");
      if (wants(options, "S4")) res.ran.push_back("S4");
    }
  }
  // Diagnostics on the manoeuvres at the summary orders (why a method is good or bad).
  if (!sweep_cases.empty()) {
    std::vector<DiagnosticCase> dc;
    for (const auto& c : sweep_cases) dc.push_back({c.run, c.rho});
    std::vector<const LinearModel*> ops;
    if (d.dt > 0)
      for (const auto& p : d.points) ops.push_back(p.model ? &*p.model : nullptr);
    std::vector<int> fitted = options.orders;
    fitted.push_back(options.detail_order);
    const auto t0 = std::chrono::steady_clock::now();
    res.diagnostics =
        modelDiagnostics(sweeps, full.data, ops, dc, summaryOrders(fitted, options.detail_order),
                         res.primary_output, lag, res.error_scale);
    res.timings.emplace_back("diagnostics",
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  ++step;
  // LOSO when there is no sweep.
  if ((sweep_cases.empty() && wants(options, "S2")) || wants(options, "LOSO")) {
    reportProgress(progress, "leave-one-point-out", step, total_steps);
    if (d.points.size() < 3) {
      res.skipped.push_back("LOSO: needs at least 3 grid points");
    } else {
      for (std::size_t j = 1; j + 1 < d.points.size(); ++j) {  // interior points only: no extrapolation
        std::vector<std::size_t> keep;
        for (std::size_t i = 0; i < d.points.size(); ++i)
          if (i != j) keep.push_back(i);
        const Refit sub = refitOnPoints(d, keep, sweeps, gram, options, res.warnings);
        const GridPoint& p = d.points[j];
        std::vector<const Trajectory*> runs = p.runsWithRole(RunRole::validation);
        if (runs.empty()) runs = p.runsWithRole(RunRole::training);
        for (const auto& s : sub.sweeps)
          for (const auto* r : runs) {
            Case c{p.id + "/" + r->name, signalOf(r->name), r, frozenRho(p.rho, r->u.cols())};
            res.curves.push_back(evaluate(s, c, sub.training.data, lag, res.error_scale, "LOSO",
                                          options.detail_order, nullptr, nullptr));
          }
      }
      res.ran.push_back("LOSO");
    }
  }
  ++step;
  // S3 grid density.
  if (wants(options, "S3")) {
    reportProgress(progress, "S3 grid density", step, total_steps);
    const Case* prbs = nullptr;
    for (const auto& c : sweep_cases)
      if (c.signal == "prbs") prbs = &c;
    if (!prbs && !sweep_cases.empty()) prbs = &sweep_cases.front();
    if (!prbs) {
      res.skipped.push_back("S3: no sweep to validate the grid-density fits on");
    } else if (d.points.size() < 3) {
      res.skipped.push_back("S3: needs at least 3 grid points");
    } else {
      for (int ng : options.grid_sizes) {
        const auto idx = subsetIndices(d.points.size(), ng);
        std::ostringstream cname;
        cname << prbs->name << " n_g=" << idx.size();
        if (idx.size() == d.points.size()) {
          // The full grid: reuse the S2 fits.
          for (const auto& s : sweeps) {
            Case c = *prbs;
            c.name = cname.str();
            res.curves.push_back(evaluate(s, c, full.data, lag, res.error_scale, "S3", options.detail_order,
                                          nullptr, nullptr));
          }
          continue;
        }
        const Refit sub = refitOnPoints(d, idx, sweeps, gram, options, res.warnings);
        for (const auto& s : sub.sweeps) {
          Case c = *prbs;
          c.name = cname.str();
          res.curves.push_back(evaluate(s, c, sub.training.data, lag, res.error_scale, "S3",
                                        options.detail_order, nullptr, nullptr));
        }
      }
      res.ran.push_back("S3");
    }
  }
  reportProgress(progress, "studies", total_steps, total_steps);

  // ---------------------------------------------------------------- findings (seed 003 Sec. 4)
  FindingsOptions fo;
  fo.orders = options.orders;
  fo.detail_order = options.detail_order;
  fo.grid_points = d.points.size();
  fo.state_dimension = static_cast<long>(d.nx());
  for (const auto& f : paperFindings(res, fo)) res.findings.push_back(f.text);
  return res;
}

std::string CompareResult::summaryTable(const std::vector<int>& orders_in) const {
  const std::string study = !curvesOf("S2").empty() ? "S2" : (!curvesOf("LOSO").empty() ? "LOSO" : "S1");
  const auto cs = curvesOf(study);
  if (cs.empty()) return "(no study produced errors)\n";
  std::vector<int> orders = orders_in;
  if (orders.empty()) {
    std::vector<int> all;
    for (const auto* c : cs) all.insert(all.end(), c->orders.begin(), c->orders.end());
    orders = summaryOrders(all);
  }
  std::ostringstream os;
  os << study << ": relative error of " << output_names[primary_output]
     << " in % (‖y − ŷ‖₂ / max(‖y − ȳ‖₂, 1 % of the training range), see the report)\n";
  os << std::left << std::setw(28) << "case" << std::setw(8) << "method";
  for (int o : orders) os << std::right << std::setw(9) << ("n_z=" + std::to_string(o));
  os << "\n";
  for (const auto* c : cs) {
    os << std::left << std::setw(28) << c->case_name.substr(0, 27) << std::setw(8) << c->method;
    for (int o : orders) {
      std::string v = "-";
      for (std::size_t k = 0; k < c->orders.size(); ++k)
        if (c->orders[k] == o) v = report::formatNumber(c->errors[k](primary_output), 3);
      os << std::right << std::setw(9) << v;
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace snaprom
