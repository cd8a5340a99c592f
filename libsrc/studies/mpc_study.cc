#include "studies/mpc_study.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <sstream>

#include "core/error.h"
#include "gramian/dataset_gramians.h"
#include "io/snapshot_conventions.h"
#include "report/svg_plot.h"
#include "rom/rom_common.h"

namespace snaprom {

void MpcStudyOptions::validate() const {
  if (methods.empty()) throw OptionError("methods", "(empty)", "give at least one method");
  if (orders.empty()) throw OptionError("orders", "(empty)", "give at least one order");
  for (int o : orders)
    if (o < 1) throw OptionError("orders", std::to_string(o), "orders must be >= 1");
  if (cases.empty()) throw OptionError("cases", "(empty)", "give lift, bending or both");
  for (const auto& c : cases)
    if (c != "lift" && c != "bending") throw OptionError("cases", c, "expected lift or bending");
  if (reference_order < 1)
    throw OptionError("reference_order", std::to_string(reference_order), "must be >= 1");
  MpcScenarioOptions s = scenario;
  s.case_name = "lift";
  s.validate();
}

const MpcStudyEntry* MpcStudyResult::find(const std::string& case_name, const std::string& method,
                                          int order) const {
  for (const auto& e : entries)
    if (e.case_name == case_name && e.method == method && e.order == order) return &e;
  return nullptr;
}

const MpcStudyEntry* MpcStudyResult::best(const std::string& case_name) const {
  const MpcStudyEntry* b = nullptr;
  for (const auto& e : entries)
    if (e.case_name == case_name && (!b || e.loop.J_CL < b->loop.J_CL)) b = &e;
  return b;
}

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Normalisation entry of a case: BMD at the reference order, else the highest BMD order, else the
// highest order of the first method with runs.
const MpcStudyEntry* referenceEntry(const MpcStudyResult& r, const std::string& case_name, int order) {
  if (const auto* e = r.find(case_name, "bmd", order)) return e;
  const MpcStudyEntry* best = nullptr;
  for (const auto& e : r.entries)
    if (e.case_name == case_name && e.method == "bmd" && (!best || e.order > best->order)) best = &e;
  if (best) return best;
  for (const auto& e : r.entries)
    if (e.case_name == case_name && (!best || (e.method == best->method && e.order > best->order))) best = &e;
  return best;
}

}  // namespace

MpcStudyResult runMpcStudy(const Dataset& d, InterpolatedWing& plant, const MpcStudyOptions& options,
                           const Progress& progress, const std::string& dataset_name) {
  options.validate();
  MpcStudyResult res;
  res.dataset = dataset_name;
  res.options = options;
  res.nx = d.nx();
  if (d.points.empty()) throw InputError(dataset_name + ": no grid points");
  if (d.nx() != plant.nx() || d.nu() != plant.nu() || d.ny() != plant.ny())
    throw InputError(dataset_name + ": n_x/n_u/n_y = " + std::to_string(d.nx()) + "/" +
                     std::to_string(d.nu()) + "/" + std::to_string(d.ny()) + ", the closed-loop wing has " +
                     std::to_string(plant.nx()) + "/" + std::to_string(plant.nu()) + "/" +
                     std::to_string(plant.ny()) + " (the dataset must come from the same plant)");
  const std::size_t nm = options.methods.size(), ncase = options.cases.size();
  const std::size_t n_orders = options.orders.size();
  // Progress units: one per method fit, one per closed loop (models + exact).
  const std::size_t total = nm + ncase * (nm * n_orders + (options.exact ? 1 : 0)) + 1;
  std::size_t done = 0;
  auto tick = [&](const std::string& what) { reportProgress(progress, what, done, total); };

  // --- fits
  auto t0 = std::chrono::steady_clock::now();
  tick("training data");
  const RomData data = RomData::fromDataset(d, snapshotOptionsFromAttributes(d));
  std::vector<GramianFactors> gram;
  const bool want_bmd =
      std::find(options.methods.begin(), options.methods.end(), Method::bmd) != options.methods.end();
  bool have_gram = false;
  if (want_bmd) {
    tick("Gramians");
    try {
      DatasetGramianOptions go;
      go.identified.nz_hint = *std::max_element(options.orders.begin(), options.orders.end());
      DatasetGramians g = gramiansForDataset(d, data.points, go);
      gram = std::move(g.points);
      res.gramian_source = std::string(toString(g.used)) + " (" + g.reason + ")";
      for (auto& w : g.warnings) res.warnings.push_back(w);
      have_gram = true;
    } catch (const Error& e) {
      res.skipped.push_back(std::string("bmd: no Gramians: ") + e.what());
    }
    res.timings.emplace_back("gramians", secondsSince(t0));
  }
  std::vector<MethodSweep> sweeps;
  for (Method m : options.methods) {
    const std::string name = toString(m);
    tick("fitting " + name);
    if (m == Method::bmd && !have_gram) {
      ++done;
      continue;
    }
    try {
      MethodSweep s = fitMethodSweep(m, data, have_gram ? &gram : nullptr, options.orders, MethodOptions{});
      for (auto& w : s.warnings) res.warnings.push_back(w);
      res.fit_seconds[name] = s.fit_seconds;
      res.fitted[name] = s.orders;
      for (int o : options.orders)
        if (std::find(s.orders.begin(), s.orders.end(), o) == s.orders.end())
          res.skipped.push_back(name + " n_z = " + std::to_string(o) +
                                ": not fitted (exceeds the rank of the data)");
      sweeps.push_back(std::move(s));
    } catch (const Error& e) {
      res.skipped.push_back(name + ": not fitted: " + e.what());
    }
    ++done;
  }
  res.timings.emplace_back("fit", secondsSince(t0));

  // --- closed loops
  const auto t1 = std::chrono::steady_clock::now();
  LpvModel exact;
  if (options.exact) exact = plant.exactModel();
  for (const auto& cn : options.cases) {
    MpcScenarioOptions so = options.scenario;
    so.case_name = cn;
    const MpcCase c = makeMpcCase(so, plant);
    res.ys_scale[cn] = {c.s_F, c.amp};
    res.tracked[cn] = c.tracked;
    res.dt = plant.dt();
    if (options.exact) {
      tick(cn + ": exact operators");
      res.exact[cn] = runExactLoop(plant, exact, c);
      ++done;
    }
    for (const auto& s : sweeps) {
      for (const auto& m : s.models) {
        MpcStudyEntry e;
        e.case_name = cn;
        e.method = toString(s.method);
        e.order = m.order;
        tick(cn + ": " + e.method + " n_z = " + std::to_string(m.order));
        try {
          if (m.lpv) {
            LpvModel lpv = *m.lpv;
            if (lpv.dt <= 0.0) lpv.dt = d.dt;  // the regressors leave the sample time to the caller
            e.loop = runLpvLoop(plant, lpv, c, &e.estimate_ms);
          } else {
            e.loop = runBankLoop(plant, *m.bank, c, &e.estimate_ms);
          }
          for (const auto& w : e.loop.warnings)
            res.warnings.push_back(
                {w.code, cn + " " + e.method + " " + std::to_string(m.order) + ": " + w.message});
          res.entries.push_back(std::move(e));
        } catch (const Error& err) {
          res.skipped.push_back(cn + " " + e.method + " n_z = " + std::to_string(m.order) +
                                ": closed loop failed: " + err.what());
        }
        ++done;
      }
      done += n_orders - s.models.size();
    }
    done += (nm - sweeps.size()) * n_orders;
  }
  res.timings.emplace_back("closed loops", secondsSince(t1));

  // --- normalisation (seed 003 Fig. 9: ÷ J_CL of BMD at n_z = 40)
  for (const auto& cn : options.cases) {
    const MpcStudyEntry* ref = referenceEntry(res, cn, options.reference_order);
    if (!ref) continue;
    const double J = ref->loop.J_CL;
    res.reference[cn] = ref->method + " " + std::to_string(ref->order);
    res.reference_J[cn] = J;
    if (ref->method != "bmd" || ref->order != options.reference_order)
      res.warnings.push_back(
          {"reference_fallback", cn + ": BMD n_z = " + std::to_string(options.reference_order) +
                                     " not available, normalised by " + res.reference[cn]});
    const auto ex = res.exact.find(cn);
    for (auto& e : res.entries) {
      if (e.case_name != cn) continue;
      e.ratio = e.loop.J_CL / J;
      if (ex != res.exact.end()) e.factor_exact = e.loop.J_CL / ex->second.J_CL;
    }
  }
  reportProgress(progress, "done", total, total);
  return res;
}

// ------------------------------------------------------------------------------------ report
namespace {

using report::formatNumber;

std::string label(const std::string& m) {
  return methodLabel(m);
}

std::string color(const std::string& m) {
  if (m == "bmd") return report::paletteColor(0);
  if (m == "iorom") return report::paletteColor(1);
  if (m == "admdc") return report::paletteColor(2);
  return report::paletteColor(3);
}

}  // namespace

report::Report mpcStudyReport(const MpcStudyResult& r) {
  const MpcStudyOptions& o = r.options;
  report::Report rep("snaprom MPC study (seed 003 Fig. 9) — " + r.dataset);
  rep.heading("Summary");
  std::vector<std::string> facts;
  std::vector<std::string> methods;
  for (Method m : o.methods) methods.push_back(toString(m));
  for (const auto& cn : o.cases) {
    std::ostringstream os;
    os << "**" << cn << "**: ";
    if (r.reference.count(cn))
      os << "J_CL normalised by " << r.reference.at(cn)
         << " (J_CL = " << formatNumber(r.reference_J.at(cn), 5) << ")";
    const auto ex = r.exact.find(cn);
    if (ex != r.exact.end()) {
      os << "; exact-operator MPC J_CL = " << formatNumber(ex->second.J_CL, 5);
      if (r.reference_J.count(cn))
        os << " (ratio " << formatNumber(ex->second.J_CL / r.reference_J.at(cn), 4) << ")";
      if (const auto* b = r.best(cn))
        os << "; best model " << label(b->method) << " n_z = " << b->order
           << ", J_CL / J_CL(exact) = " << formatNumber(b->factor_exact, 4);
      if (const auto* b14 = r.find(cn, "bmd", 14))
        os << "; BMD n_z = 14: J_CL / J_CL(exact) = " << formatNumber(b14->factor_exact, 4);
    }
    facts.push_back(os.str() + ".");
  }
  {
    std::ostringstream os;
    os << "Plant: the V-interpolated full-order wing (n_x = " << r.nx
       << "), speed schedule 27 → 50 m/s, 1 − cos gust "
       << "(0.5 s, 1°) at the top speed, Dryden turbulence σ = " << o.scenario.turbulence_sigma
       << " m/s (seed " << o.scenario.seed << "), " << o.scenario.duration
       << " s; N_c = " << o.scenario.horizon << ", |F_s| ≤ 3 (normalised), weights N = "
       << (o.scenario.output_weight > 0 ? formatNumber(o.scenario.output_weight, 5)
                                        : std::string("1300 (lift) / 13000 (bending)"))
       << ", M = " << o.scenario.input_weight << ", MΔ = " << o.scenario.rate_weight
       << " on the normalised input and output; "
       << (o.scenario.known_schedule ? "known speed schedule" : "frozen ρ") << " prediction, QP backend "
       << o.scenario.backend << ".";
    facts.push_back(os.str());
  }
  for (const auto& [cn, s] : r.ys_scale)
    facts.push_back(cn + ": input unit s_F = " + formatNumber(s.first, 4) + " rad, output unit y_s = " +
                    formatNumber(s.second, 4) + " (the tracked output change of F_s,n = 3 at 27 m/s).");
  if (!r.gramian_source.empty()) facts.push_back("BMD Gramians: " + r.gramian_source + ".");
  for (const auto& [m, s] : r.fit_seconds)
    facts.push_back("Fit time of the " + label(m) + " sweep: " + formatNumber(s, 3) + " s.");
  for (const auto& [name, s] : r.timings)
    facts.push_back("Time, " + name + ": " + formatNumber(s, 3) + " s.");
  rep.bullets(facts);
  if (!r.skipped.empty()) {
    rep.heading("Skipped", 3);
    rep.bullets(r.skipped);
  }

  // Fig. 9 table: rows n_z, columns case × method.
  std::set<int> orders;
  for (const auto& e : r.entries) orders.insert(e.order);
  report::Table t;
  t.name = "jcl_ratio";
  t.caption = "J_CL / J_CL(reference) per case and method (seed 003 Fig. 9); empty: not fitted or not run";
  t.header = {"n_z"};
  std::vector<std::pair<std::string, std::string>> cols;
  for (const auto& cn : o.cases)
    for (const auto& m : methods) {
      cols.push_back({cn, m});
      t.header.push_back(cn + " " + label(m));
    }
  for (int ord : orders) {
    std::vector<std::string> row = {std::to_string(ord)};
    for (const auto& [cn, m] : cols) {
      const auto* e = r.find(cn, m, ord);
      row.push_back(e ? formatNumber(e->ratio, 4) : "");
    }
    t.rows.push_back(row);
  }
  rep.heading("Normalised closed-loop cost (seed 003 Fig. 9)");
  rep.paragraph(
      "J_CL is the cost of eq. (23) incurred by the full-order plant over the run with the inputs the MPC "
      "chose using each reduced model, divided per case by the reference entry (BMD at n_z = " +
      std::to_string(o.reference_order) +
      "; the summary names the entry used when that order is not available). The dashed line is the MPC with "
      "the plant's exact operators.");
  rep.table(t);
  for (const auto& cn : o.cases) {
    std::vector<report::Series> ss;
    for (const auto& m : methods) {
      report::Series s;
      s.label = label(m);
      s.color = color(m);
      s.markers = true;
      for (const auto& e : r.entries)
        if (e.case_name == cn && e.method == m) {
          s.x.push_back(e.order);
          s.y.push_back(e.ratio);
        }
      if (!s.x.empty()) ss.push_back(s);
    }
    const auto ex = r.exact.find(cn);
    if (ex != r.exact.end() && r.reference_J.count(cn) && !orders.empty()) {
      report::Series s;
      s.label = "exact operators";
      s.color = "#000000";
      s.dashed = true;
      s.x = {double(*orders.begin()), double(*orders.rbegin())};
      s.y = {ex->second.J_CL / r.reference_J.at(cn), ex->second.J_CL / r.reference_J.at(cn)};
      ss.push_back(s);
    }
    report::PlotOptions po;
    po.title = cn + " tracking: normalised closed-loop cost";
    po.xlabel = "model order n_z";
    po.ylabel =
        "J_CL / J_CL(" + (r.reference.count(cn) ? r.reference.at(cn) : std::string("reference")) + ")";
    po.log_y = true;
    rep.figure({"jcl_ratio_" + cn, cn + ": J_CL ratio vs n_z per method", report::linePlot(ss, po)});
  }

  // Time histories of the tracked output: reference, exact operators, BMD 14 and the lowest J_CL.
  rep.heading("Time histories", 3);
  for (const auto& cn : o.cases) {
    if (!r.tracked.count(cn)) continue;
    const int out = r.tracked.at(cn);
    const double ys = r.ys_scale.at(cn).second;
    auto series = [&](const std::string& lbl, const Eigen::RowVectorXd& v, const std::string& col,
                      bool dashed) {
      report::Series s;
      s.label = lbl;
      s.color = col;
      s.dashed = dashed;
      for (Eigen::Index k = 0; k < v.size(); ++k) {
        s.x.push_back(k * r.dt);
        s.y.push_back(v(k) / ys);
      }
      return s;
    };
    std::vector<report::Series> ss;
    std::vector<const MpcStudyEntry*> shown;
    if (const auto* b = r.find(cn, "bmd", 14)) shown.push_back(b);
    if (const auto* b = r.best(cn); b && (shown.empty() || b != shown.front())) shown.push_back(b);
    if (shown.empty()) continue;
    ss.push_back(series("reference", shown.front()->loop.reference.row(0), "#000000", false));
    const auto ex = r.exact.find(cn);
    if (ex != r.exact.end()) ss.push_back(series("exact operators", ex->second.y.row(out), "#777777", true));
    for (const auto* e : shown)
      ss.push_back(series(label(e->method) + " n_z = " + std::to_string(e->order), e->loop.y.row(out),
                          color(e->method), false));
    report::PlotOptions po;
    po.title = cn + " tracking";
    po.xlabel = "time (s)";
    po.ylabel = "tracked output / y_s";
    po.width = 900;
    po.height = 320;
    rep.figure(
        {"history_" + cn,
         cn + ": tracked output (÷ y_s) with BMD n_z = 14, the lowest-J_CL model and the exact-operator MPC",
         report::linePlot(ss, po)});
  }

  // Details.
  report::Table dt;
  dt.name = "jcl_details";
  dt.caption =
      "Per run: J_CL and its parts, J_CL / J_CL(exact), RMS of tracking error and of the one-step prediction "
      "error "
      "(output units y_s), median MPC step and state-estimator times";
  dt.header = {"case",         "method",         "n_z",
               "J_CL",         "J tracking",     "J effort",
               "J rate",       "ratio",          "factor vs exact",
               "tracking RMS", "prediction RMS", "MPC step ms",
               "estimator ms", "QPs not solved"};
  for (const auto& e : r.entries) {
    const double ys = r.ys_scale.count(e.case_name) ? r.ys_scale.at(e.case_name).second : 1.0;
    dt.rows.push_back({e.case_name, label(e.method), std::to_string(e.order), formatNumber(e.loop.J_CL, 5),
                       formatNumber(e.loop.J_tracking, 4), formatNumber(e.loop.J_effort, 4),
                       formatNumber(e.loop.J_rate, 4), formatNumber(e.ratio, 4),
                       e.factor_exact > 0 ? formatNumber(e.factor_exact, 4) : "",
                       formatNumber(e.loop.tracking_rms(0) / ys, 4),
                       formatNumber(e.loop.prediction_rms(0) / ys, 4), formatNumber(e.loop.median_step_ms, 3),
                       formatNumber(e.estimate_ms, 3), std::to_string(e.loop.qp_not_solved)});
  }
  for (const auto& [cn, x] : r.exact) {
    const double ys = r.ys_scale.count(cn) ? r.ys_scale.at(cn).second : 1.0;
    dt.rows.push_back({cn, "exact", std::to_string(r.nx), formatNumber(x.J_CL, 5),
                       formatNumber(x.J_tracking, 4), formatNumber(x.J_effort, 4), formatNumber(x.J_rate, 4),
                       r.reference_J.count(cn) ? formatNumber(x.J_CL / r.reference_J.at(cn), 4) : "", "1.000",
                       formatNumber(x.tracking_rms(0) / ys, 4), formatNumber(x.prediction_rms(0) / ys, 4),
                       formatNumber(x.median_step_ms, 3), "", std::to_string(x.qp_not_solved)});
  }
  rep.heading("Details");
  rep.table(dt);

  // Per-step cost by method at the detail order (bank vs LPV: seed 003 reports an order of magnitude).
  report::Table st;
  st.name = "step_times";
  st.caption =
      "Median MPC step (condensing + QP) and state-estimator time per sample in ms, per method and n_z";
  st.header = {"case", "n_z"};
  for (const auto& m : methods) {
    st.header.push_back(label(m) + " MPC step");
    st.header.push_back(label(m) + " estimator");
  }
  for (const auto& cn : o.cases)
    for (int ord : orders) {
      std::vector<std::string> row = {cn, std::to_string(ord)};
      for (const auto& m : methods) {
        const auto* e = r.find(cn, m, ord);
        row.push_back(e ? formatNumber(e->loop.median_step_ms, 3) : "");
        row.push_back(e ? formatNumber(e->estimate_ms, 3) : "");
      }
      st.rows.push_back(row);
    }
  rep.heading("Time per MPC step");
  rep.table(st);

  if (!r.warnings.empty()) {
    // Grouped by code (closed loops repeat the same warning per run): count and the first message.
    std::map<std::string, std::pair<std::size_t, std::string>> by_code;
    for (const auto& w : r.warnings) {
      auto& slot = by_code[w.code];
      if (slot.first++ == 0) slot.second = w.message;
    }
    std::vector<std::string> items;
    for (const auto& [code, v] : by_code)
      items.push_back("`" + code + "` ×" + std::to_string(v.first) + ", e.g. " + v.second);
    rep.heading("Warnings");
    rep.bullets(items);
  }
  return rep;
}

nlohmann::json mpcStudyJson(const MpcStudyResult& r) {
  nlohmann::json j;
  j["dataset"] = r.dataset;
  j["reference"] = r.reference;
  j["reference_J"] = r.reference_J;
  j["skipped"] = r.skipped;
  j["fit_seconds"] = r.fit_seconds;
  nlohmann::json ex = nlohmann::json::object();
  for (const auto& [cn, x] : r.exact) ex[cn] = loopJson(x);
  j["exact"] = ex;
  nlohmann::json es = nlohmann::json::array();
  for (const auto& e : r.entries) {
    nlohmann::json je = loopJson(e.loop);
    je.update({{"case", e.case_name},
               {"method", e.method},
               {"order", e.order},
               {"ratio", e.ratio},
               {"factor_vs_exact", e.factor_exact},
               {"median_estimator_ms", e.estimate_ms}});
    es.push_back(je);
  }
  j["entries"] = es;
  nlohmann::json tm = nlohmann::json::object();
  for (const auto& [k, v] : r.timings) tm[k] = v;
  j["seconds"] = tm;
  return j;
}

}  // namespace snaprom
