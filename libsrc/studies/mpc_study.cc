#include "studies/mpc_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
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
  if (seeds.empty())
    throw OptionError("MpcStudyOptions::seeds", "(empty)", "give at least one turbulence seed");
  if (prediction_stride < 0)
    throw OptionError("MpcStudyOptions::prediction_stride", std::to_string(prediction_stride),
                      "must be >= 0");
  MpcScenarioOptions s = scenario;
  s.case_name = "lift";
  s.validate();
}

bool MpcStudyEntry::limitCycle() const {
  return bound_fraction > 0.2 && reversals_per_s >= 2.0;
}

const MpcStudyEntry* MpcStudyResult::find(const std::string& case_name, const std::string& method,
                                          int order) const {
  for (const auto& e : entries)
    if (e.case_name == case_name && e.method == method && e.order == order) return &e;
  return nullptr;
}

const MpcStudyEntry* MpcStudyResult::findSeedPreset(const std::string& case_name, const std::string& method,
                                                    int order) const {
  for (const auto& e : seed_entries)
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

double studentT95(int dof) {
  if (dof < 1) throw InputError("studentT95: dof = " + std::to_string(dof) + ", must be >= 1");
  // One-sided 95 % quantiles of Student's t (e.g. NIST/SEMATECH e-Handbook, Table 1.4.2.5.3.3.1).
  static const double table[30] = {6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860, 1.833, 1.812,
                                   1.796, 1.782, 1.771, 1.761, 1.753, 1.746, 1.740, 1.734, 1.729, 1.725,
                                   1.721, 1.717, 1.714, 1.711, 1.708, 1.706, 1.703, 1.701, 1.699, 1.697};
  if (dof <= 30) return table[dof - 1];
  const double z = 1.6448536269514722, n = double(dof);
  return z + (z * z * z + z) / (4.0 * n) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96.0 * n * n);
}

double pairedUpperBound(const std::vector<double>& f) {
  if (f.empty()) return 0.0;
  const double n = double(f.size());
  double mean = 0.0;
  for (double v : f) mean += v;
  mean /= n;
  if (f.size() < 2) return mean;
  double ss = 0.0;
  for (double v : f) ss += (v - mean) * (v - mean);
  return mean + studentT95(static_cast<int>(f.size()) - 1) * std::sqrt(ss / (n - 1.0) / n);
}

MpcCaseVerdict judgeCase(const std::vector<MpcStudyEntry>& entries, const MpcStudyEntry& x, double band) {
  MpcCaseVerdict v;
  v.band = band;
  const MpcStudyEntry* worst = nullptr;
  for (const auto& e : entries) {
    if (e.case_name != x.case_name || e.factor_seeds.empty()) continue;
    const double upper = pairedUpperBound(e.factor_seeds);
    if (upper < 1.0 - band) {
      v.exact_lowest = false;
      v.beaten_by.push_back(methodLabel(e.method) + " n_z = " + std::to_string(e.order) + " (" +
                            report::formatNumber(e.factor_exact, 6) + ", 95 % upper bound " +
                            report::formatNumber(upper, 6) + " < 1 − " + report::formatNumber(band, 2) + ")");
      if (!worst || e.factor_exact < worst->factor_exact) worst = &e;
    }
  }
  if (v.exact_lowest) return v;
  std::ostringstream os;
  if (x.limitCycle())
    os << "limit cycle of the exact-operator MPC: the input is on the bound in "
       << report::formatNumber(100.0 * x.bound_fraction, 3) << " % of the steps and reverses "
       << report::formatNumber(x.reversals_per_s, 3) << " times per second";
  else if (x.bound_fraction > worst->bound_fraction + 0.05)
    os << "constraint activity: the exact-operator MPC has the input on the bound in "
       << report::formatNumber(100.0 * x.bound_fraction, 3) << " % of the steps, "
       << methodLabel(worst->method) << " n_z = " << worst->order << " in "
       << report::formatNumber(100.0 * worst->bound_fraction, 3) << " %";
  else
    os << "neither a limit cycle nor more constraint activity of the exact-operator MPC (on the bound in "
       << report::formatNumber(100.0 * x.bound_fraction, 3) << " % of the steps, "
       << methodLabel(worst->method) << " n_z = " << worst->order << ": "
       << report::formatNumber(100.0 * worst->bound_fraction, 3)
       << " %): the model's error detunes the controller towards a lower cost, so the tuning, not the model, "
          "decides the ranking";
  v.cause = os.str();
  return v;
}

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
  const bool two_tunings = options.beside_seed_preset && options.scenario.preset != "seed";
  const bool long_exact = options.exact && options.equivalence_horizon_factor > 1.0;
  const std::size_t total = nm + (two_tunings ? 2 : 1) * ncase * (nm * n_orders + (options.exact ? 1 : 0)) +
                            (long_exact ? ncase : 0) + 1;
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

  // --- closed loops: per tuning, case and seed; the models and the exact operators
  const auto t1 = std::chrono::steady_clock::now();
  LpvModel exact;
  if (options.exact) exact = plant.exactModel();
  res.tuning = options.scenario.tuning();
  const bool beside = options.beside_seed_preset && options.scenario.preset != "seed";
  if (beside) res.seed_tuning = MpcTuning::seed();
  const double dt = plant.dt();
  res.dt = dt;
  // Runs one configuration over `seeds`; the first seed also gives histories and prediction error.
  auto runEntry = [&](MpcStudyEntry& e, const MpcScenarioOptions& so, const std::vector<unsigned long>& seeds,
                      const std::function<ClosedLoopResult(const MpcCase&, MpcRunExtras*, int)>& run) {
    double bf = 0.0;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      MpcScenarioOptions si = so;
      si.seed = seeds[i];
      const MpcCase c = makeMpcCase(si, plant);
      MpcRunExtras x;
      ClosedLoopResult r = run(c, &x, i == 0 ? options.prediction_stride : 0);
      e.J_seeds.push_back(r.J_CL);
      bf += r.bound_fraction;
      if (i == 0) {
        e.estimate_ms = x.estimate_ms;
        e.prediction = x.prediction;
        e.reversals_per_s = r.bound_reversals / (double(r.u.cols() - 1) * dt);
        e.loop = std::move(r);
      }
    }
    e.bound_fraction = bf / double(seeds.size());
    double sum = 0.0;
    for (double j : e.J_seeds) sum += j;
    e.J_CL = sum / double(e.J_seeds.size());
  };
  auto runTuning = [&](const std::string& preset, const std::vector<unsigned long>& seeds,
                       std::vector<MpcStudyEntry>& entries, std::map<std::string, MpcStudyEntry>& ex_map,
                       const std::string& tag) {
    for (const auto& cn : options.cases) {
      MpcScenarioOptions so = options.scenario;
      so.case_name = cn;
      so.preset = preset;
      if (preset != options.scenario.preset) {  // the seed preset as published: no overrides
        so.horizon.reset();
        so.output_weight.reset();
        so.input_weight.reset();
        so.rate_weight.reset();
        so.disturbance_gain.reset();
        so.disturbance.reset();
        so.applied_residual.reset();
        so.known_schedule.reset();
      }
      {
        const MpcCase c = makeMpcCase(so, plant);
        res.ys_scale[cn] = {c.s_F, c.amp};
        res.tracked[cn] = c.tracked;
      }
      if (options.exact) {
        tick(cn + tag + ": exact operators");
        MpcStudyEntry e;
        e.case_name = cn;
        e.method = "exact";
        e.order = static_cast<int>(plant.nx());
        runEntry(e, so, seeds, [&](const MpcCase& c, MpcRunExtras* x, int stride) {
          return runExactLoop(plant, exact, c, x, stride);
        });
        ex_map[cn] = std::move(e);
        ++done;
      }
      for (const auto& s : sweeps) {
        for (const auto& m : s.models) {
          MpcStudyEntry e;
          e.case_name = cn;
          e.method = toString(s.method);
          e.order = m.order;
          tick(cn + tag + ": " + e.method + " n_z = " + std::to_string(m.order));
          try {
            if (m.lpv) {
              LpvModel lpv = *m.lpv;
              if (lpv.dt <= 0.0) lpv.dt = d.dt;  // the regressors leave the sample time to the caller
              runEntry(e, so, seeds, [&](const MpcCase& c, MpcRunExtras* x, int stride) {
                return runLpvLoop(plant, lpv, c, x, stride);
              });
            } else {
              runEntry(e, so, seeds, [&](const MpcCase& c, MpcRunExtras* x, int stride) {
                return runBankLoop(plant, *m.bank, c, x, stride);
              });
            }
            for (const auto& w : e.loop.warnings)
              res.warnings.push_back(
                  {w.code, cn + tag + " " + e.method + " " + std::to_string(m.order) + ": " + w.message});
            entries.push_back(std::move(e));
          } catch (const Error& err) {
            res.skipped.push_back(cn + tag + " " + e.method + " n_z = " + std::to_string(m.order) +
                                  ": closed loop failed: " + err.what());
          }
          ++done;
        }
        done += n_orders - s.models.size();
      }
      done += (nm - sweeps.size()) * n_orders;
    }
  };
  runTuning(options.scenario.preset, options.seeds, res.entries, res.exact, "");
  // Practical-equivalence band per case: the exact-operator MPC with a longer horizon, same seeds.
  if (options.exact && options.equivalence_horizon_factor > 1.0)
    for (const auto& cn : options.cases) {
      const auto ex = res.exact.find(cn);
      if (ex == res.exact.end()) continue;
      MpcScenarioOptions so = options.scenario;
      so.case_name = cn;
      so.horizon = static_cast<int>(std::lround(options.equivalence_horizon_factor * res.tuning.horizon));
      tick(cn + ": exact operators, N_c = " + std::to_string(*so.horizon) + " (equivalence band)");
      MpcStudyEntry e;
      e.case_name = cn;
      e.method = "exact";
      e.order = static_cast<int>(plant.nx());
      runEntry(e, so, options.seeds,
               [&](const MpcCase& c, MpcRunExtras* x, int) { return runExactLoop(plant, exact, c, x, 0); });
      double band = 0.0;
      for (std::size_t i = 0; i < e.J_seeds.size(); ++i) {
        e.factor_seeds.push_back(e.J_seeds[i] / ex->second.J_seeds[i]);
        band += std::abs(e.factor_seeds.back() - 1.0);
      }
      e.factor_exact = e.J_CL / ex->second.J_CL;
      res.equivalence_band[cn] = band / double(e.J_seeds.size());
      res.exact_long[cn] = std::move(e);
      ++done;
    }
  if (beside) runTuning("seed", {options.seeds.front()}, res.seed_entries, res.seed_exact, " (seed tuning)");
  res.timings.emplace_back("closed loops", secondsSince(t1));

  // Factors to the exact-operator MPC: of the means, and their spread over the seeds.
  auto factors = [](std::vector<MpcStudyEntry>& entries, const std::map<std::string, MpcStudyEntry>& ex_map) {
    for (auto& e : entries) {
      const auto ex = ex_map.find(e.case_name);
      if (ex == ex_map.end()) continue;
      e.factor_exact = e.J_CL / ex->second.J_CL;
      e.factor_seeds.clear();
      for (std::size_t i = 0; i < e.J_seeds.size() && i < ex->second.J_seeds.size(); ++i)
        e.factor_seeds.push_back(e.J_seeds[i] / ex->second.J_seeds[i]);
      const auto [lo, hi] = std::minmax_element(e.factor_seeds.begin(), e.factor_seeds.end());
      e.factor_spread = e.factor_seeds.empty() ? 0.0 : *hi - *lo;
      double ss = 0.0;
      for (double f : e.factor_seeds) ss += (f - e.factor_exact) * (f - e.factor_exact);
      e.factor_sd = e.factor_seeds.size() > 1 ? std::sqrt(ss / double(e.factor_seeds.size() - 1)) : 0.0;
      e.factor_upper = pairedUpperBound(e.factor_seeds);
    }
  };
  factors(res.entries, res.exact);
  factors(res.seed_entries, res.seed_exact);
  for (auto& [cn, e] : res.exact) {
    e.factor_exact = 1.0;
    e.factor_seeds.assign(e.J_seeds.size(), 1.0);
  }

  // --- normalisation (seed 003 Fig. 9: ÷ J_CL of BMD at n_z = 40)
  for (const auto& cn : options.cases) {
    const MpcStudyEntry* ref = referenceEntry(res, cn, options.reference_order);
    if (!ref) continue;
    const double J = ref->J_CL;
    res.reference[cn] = ref->method + " " + std::to_string(ref->order);
    res.reference_J[cn] = J;
    if (ref->method != "bmd" || ref->order != options.reference_order)
      res.warnings.push_back(
          {"reference_fallback", cn + ": BMD n_z = " + std::to_string(options.reference_order) +
                                     " not available, normalised by " + res.reference[cn]});
    for (auto& e : res.entries)
      if (e.case_name == cn) e.ratio = e.J_CL / J;
    if (res.exact.count(cn)) res.exact[cn].ratio = res.exact[cn].J_CL / J;
  }

  // --- verdicts: does any model beat the exact operators beyond the seed spread, and why
  for (const auto& cn : options.cases) {
    const auto ex = res.exact.find(cn);
    const double band =
        options.band_in_verdict && res.equivalence_band.count(cn) ? res.equivalence_band.at(cn) : 0.0;
    MpcCaseVerdict v = ex == res.exact.end() ? MpcCaseVerdict{} : judgeCase(res.entries, ex->second, band);
    v.best = res.best(cn);
    if (ex != res.exact.end()) {
      if (!v.exact_lowest)
        res.warnings.push_back(
            {"exact_not_lowest", cn + ": the exact-operator MPC is not the lowest J_CL; beaten by " +
                                     std::to_string(v.beaten_by.size()) + " model(s), e.g. " +
                                     v.beaten_by.front() + "; likely cause: " + v.cause});
      if (ex->second.limitCycle())
        res.warnings.push_back(
            {"limit_cycle", cn + ": the exact-operator MPC is in a bang-bang limit cycle (" +
                                report::formatNumber(100.0 * ex->second.bound_fraction, 3) +
                                " % of steps on the bound)"});
    }
    res.verdict[cn] = v;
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
      os << ", input on the bound in " << formatNumber(100.0 * ex->second.bound_fraction, 3)
         << " % of the steps";
      if (const auto* b = r.best(cn))
        os << "; best model " << label(b->method) << " n_z = " << b->order
           << ", J_CL / J_CL(exact) = " << formatNumber(b->factor_exact, 6) << " (sd over the seeds "
           << formatNumber(b->factor_sd, 2) << ")";
      if (const auto* b14 = r.find(cn, "bmd", 14))
        os << "; BMD n_z = 14: J_CL / J_CL(exact) = " << formatNumber(b14->factor_exact, 4);
      const auto v = r.verdict.find(cn);
      if (v != r.verdict.end()) {
        if (r.equivalence_band.count(cn))
          os << ". The exact-operator MPC's own J_CL changes by "
             << formatNumber(100.0 * r.equivalence_band.at(cn), 2) << " % with a "
             << formatNumber(o.equivalence_horizon_factor, 3)
             << " times longer horizon (mean over the seeds; the measured practical-equivalence band)";
        os << ". Verdict band " << formatNumber(v->second.band, 2)
           << (o.band_in_verdict ? " (the measured band)" : " (strict paired test)");
        if (v->second.exact_lowest)
          os << ". **The exact-operator MPC has the lowest J_CL** (no model's one-sided 95 % upper bound of "
                "the "
                "paired factor below 1 − band)";
        else
          os << ". **Warning: the exact-operator MPC is not the lowest J_CL**: significantly below it beyond "
                "the band: ";
        for (std::size_t i = 0; i < v->second.beaten_by.size(); ++i)
          os << (i ? ", " : "") << v->second.beaten_by[i];
        if (!v->second.exact_lowest) os << "; likely cause: " << v->second.cause;
      }
      if (const auto sx = r.seed_exact.find(cn); sx != r.seed_exact.end()) {
        os << ". Seed-003 tuning beside it: exact-operator J_CL = " << formatNumber(sx->second.J_CL, 5)
           << ", input on the bound in " << formatNumber(100.0 * sx->second.bound_fraction, 3) << " %";
        const MpcStudyEntry* sb = nullptr;
        for (const auto& e : r.seed_entries)
          if (e.case_name == cn && (!sb || e.J_CL < sb->J_CL)) sb = &e;
        if (sb)
          os << ", best model " << label(sb->method) << " n_z = " << sb->order << " at "
             << formatNumber(sb->factor_exact, 4) << " × the exact operators";
      }
    }
    facts.push_back(os.str() + ".");
  }
  {
    auto describe = [](const MpcTuning& t) {
      std::ostringstream os;
      os << "N_c = " << t.horizon << ", N = " << formatNumber(t.output_weight_lift, 5) << " (lift) / "
         << formatNumber(t.output_weight_bending, 5) << " (bending), M = " << formatNumber(t.input_weight, 4)
         << ", MΔ = " << formatNumber(t.rate_weight, 4) << ", output-disturbance state "
         << (t.disturbance_gain > 0
                 ? "gain " + formatNumber(t.disturbance_gain, 3) +
                       (t.applied_residual ? " (innovation from the applied inputs)"
                                           : " (innovation from the controller's prediction)")
                 : std::string("off"))
         << ", gust + turbulence over the horizon: "
         << (t.disturbance == DisturbanceModel::dryden
                 ? "Dryden conditional mean"
                 : (t.disturbance == DisturbanceModel::preview ? "previewed" : "last value held"));
      return os.str();
    };
    std::string line = "Tuning (preset `" + o.scenario.preset + "`): " + describe(r.tuning) + "; " +
                       std::to_string(o.seeds.size()) + " turbulence seed(s).";
    if (!r.seed_exact.empty() || !r.seed_entries.empty())
      line += " Beside it, the seed-003 tuning (preset `seed`, first seed only): " + describe(r.seed_tuning) +
              ".";
    facts.push_back(line);
    if (o.scenario.preset == "default") facts.push_back(MpcTuning::wellPosedRationale());
  }
  {
    std::ostringstream os;
    os << "Plant: the V-interpolated full-order wing (n_x = " << r.nx
       << "), speed schedule 27 → 50 m/s, 1 − cos gust "
       << "(0.5 s, 1°) at the top speed, Dryden turbulence σ = " << o.scenario.turbulence_sigma
       << " m/s (seeds";
    for (auto sd : o.seeds) os << " " << sd;
    os << "), " << o.scenario.duration
       << " s; |F_s| ≤ 3 (normalised), weights on the normalised input and output; "
       << (r.tuning.known_schedule ? "known speed schedule" : "frozen ρ") << " prediction, QP backend "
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
    if (ex != r.exact.end())
      ss.push_back(series("exact operators", ex->second.loop.y.row(out), "#777777", true));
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

  // J_CL / J_CL(exact): the ranking of the models against the exact operators, both tunings.
  report::Table ft;
  ft.name = "jcl_vs_exact";
  ft.caption =
      "J_CL / J_CL(exact operators) per case and method: mean of the paired factors over the turbulence "
      "seeds ± their standard deviation (≤ one-sided 95 % upper confidence bound of the mean), and with the "
      "seed-003 tuning (first seed); an upper bound below 1 − band = the model beats the exact-operator MPC";
  ft.header = {"n_z"};
  for (const auto& [cn, m] : cols) {
    ft.header.push_back(cn + " " + label(m));
    if (!r.seed_entries.empty()) ft.header.push_back(cn + " " + label(m) + " (seed tuning)");
  }
  for (int ord : orders) {
    std::vector<std::string> row = {std::to_string(ord)};
    for (const auto& [cn, m] : cols) {
      const auto* e = r.find(cn, m, ord);
      row.push_back(
          e && !e->factor_seeds.empty()
              ? formatNumber(e->factor_exact, 6) + " ± " + formatNumber(e->factor_sd, 2) +
                    (e->factor_seeds.size() > 1 ? " (≤ " + formatNumber(e->factor_upper, 6) + ")" : "")
              : "");
      if (!r.seed_entries.empty()) {
        const auto* se = r.findSeedPreset(cn, m, ord);
        row.push_back(se && se->factor_exact > 0 ? formatNumber(se->factor_exact, 4) : "");
      }
    }
    ft.rows.push_back(row);
  }
  if (!r.exact.empty()) {
    rep.heading("Closed-loop cost against the exact-operator MPC");
    rep.paragraph(
        "Every controller sees the same turbulence per seed, so the factors are paired. A model is said to "
        "beat the exact operators only when the one-sided 95 % upper confidence bound (Student t) of its "
        "mean factor lies below 1 − band (band 0 unless the measured band — the exact-operator MPC's own "
        "cost change with a longer horizon — is asked for); the summary names such models and the likely "
        "cause.");
    rep.table(ft);
  }

  // Details.
  report::Table dt;
  dt.name = "jcl_details";
  dt.caption =
      "Per run: J_CL (mean over the seeds) and its parts (first seed), J_CL / J_CL(exact) with its seed "
      "spread, "
      "share of steps with the input on the bound and bound-to-bound reversals per second, RMS of the "
      "tracking "
      "error, of the one-step prediction error and of the N_c-step prediction error along the loop (output "
      "units y_s, first seed), median MPC step and state-estimator times; tuning: the preset";
  dt.header = {"case",        "tuning",          "method",         "n_z",
               "J_CL",        "J tracking",      "J effort",       "J rate",
               "ratio",       "factor vs exact", "seed spread",    "on bound %",
               "reversals/s", "tracking RMS",    "prediction RMS", "N_c-step prediction RMS",
               "MPC step ms", "estimator ms",    "QPs not solved"};
  auto detailRow = [&](const MpcStudyEntry& e, const std::string& tuning) {
    const double ys = r.ys_scale.count(e.case_name) ? r.ys_scale.at(e.case_name).second : 1.0;
    const bool is_exact = e.method == "exact";
    dt.rows.push_back(
        {e.case_name, tuning, is_exact ? "exact" : label(e.method), std::to_string(e.order),
         formatNumber(e.J_CL, 5), formatNumber(e.loop.J_tracking, 4), formatNumber(e.loop.J_effort, 4),
         formatNumber(e.loop.J_rate, 4), e.ratio > 0 ? formatNumber(e.ratio, 4) : "",
         e.factor_exact > 0 ? formatNumber(e.factor_exact, 4) : "",
         e.factor_seeds.size() > 1 ? formatNumber(e.factor_spread, 2) : "",
         formatNumber(100.0 * e.bound_fraction, 3), formatNumber(e.reversals_per_s, 3),
         formatNumber(e.loop.tracking_rms(0) / ys, 4), formatNumber(e.loop.prediction_rms(0) / ys, 4),
         e.prediction.starts > 0 ? formatNumber(e.prediction.final_rms(0) / ys, 4) : "",
         formatNumber(e.loop.median_step_ms, 3), is_exact ? "" : formatNumber(e.estimate_ms, 3),
         std::to_string(e.loop.qp_not_solved)});
  };
  for (const auto& e : r.entries) detailRow(e, o.scenario.preset);
  for (const auto& [cn, x] : r.exact) detailRow(x, o.scenario.preset);
  for (const auto& [cn, x] : r.exact_long)
    detailRow(x, o.scenario.preset + ", N_c × " + formatNumber(o.equivalence_horizon_factor, 3));
  for (const auto& e : r.seed_entries) detailRow(e, "seed");
  for (const auto& [cn, x] : r.seed_exact) detailRow(x, "seed");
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

}  // namespace snaprom

namespace snaprom {

namespace {

nlohmann::json entryJson(const MpcStudyEntry& e) {
  nlohmann::json je = loopJson(e.loop);
  nlohmann::json pe = nullptr;
  if (e.prediction.starts > 0)
    pe = {{"steps", e.prediction.steps},
          {"starts", e.prediction.starts},
          {"final_rms", e.prediction.final_rms(0)},
          {"horizon_rms", e.prediction.horizon_rms(0)}};
  je.update({{"case", e.case_name},
             {"method", e.method},
             {"order", e.order},
             {"J_CL", e.J_CL},
             {"J_CL_seeds", e.J_seeds},
             {"ratio", e.ratio},
             {"factor_vs_exact", e.factor_exact},
             {"factor_seeds", e.factor_seeds},
             {"factor_spread", e.factor_spread},
             {"factor_sd", e.factor_sd},
             {"factor_upper95", e.factor_upper},
             {"bound_fraction", e.bound_fraction},
             {"reversals_per_s", e.reversals_per_s},
             {"limit_cycle", e.limitCycle()},
             {"prediction_error", pe},
             {"median_estimator_ms", e.estimate_ms}});
  return je;
}

nlohmann::json tuningJson(const MpcTuning& t) {
  return {{"horizon", t.horizon},
          {"output_weight_lift", t.output_weight_lift},
          {"output_weight_bending", t.output_weight_bending},
          {"input_weight", t.input_weight},
          {"rate_weight", t.rate_weight},
          {"disturbance_gain", t.disturbance_gain},
          {"applied_residual", t.applied_residual},
          {"disturbance", toString(t.disturbance)},
          {"known_schedule", t.known_schedule}};
}

}  // namespace

nlohmann::json mpcStudyJson(const MpcStudyResult& r) {
  nlohmann::json j;
  j["dataset"] = r.dataset;
  j["preset"] = r.options.scenario.preset;
  j["tuning"] = tuningJson(r.tuning);
  j["seeds"] = r.options.seeds;
  j["reference"] = r.reference;
  j["reference_J"] = r.reference_J;
  j["skipped"] = r.skipped;
  j["fit_seconds"] = r.fit_seconds;
  nlohmann::json ex = nlohmann::json::object(), verdict = nlohmann::json::object();
  for (const auto& [cn, x] : r.exact) ex[cn] = entryJson(x);
  for (const auto& [cn, v] : r.verdict)
    verdict[cn] = {{"exact_lowest", v.exact_lowest},
                   {"equivalence_band", v.band},
                   {"best", v.best ? v.best->method + " " + std::to_string(v.best->order) : std::string()},
                   {"beaten_by", v.beaten_by},
                   {"cause", v.cause}};
  j["exact"] = ex;
  j["verdict"] = verdict;
  nlohmann::json xl = nlohmann::json::object();
  for (const auto& [cn, x] : r.exact_long)
    xl[cn] = {
        {"horizon", static_cast<int>(std::lround(r.options.equivalence_horizon_factor * r.tuning.horizon))},
        {"J_CL", x.J_CL},
        {"J_CL_seeds", x.J_seeds},
        {"factor_seeds", x.factor_seeds},
        {"band", r.equivalence_band.at(cn)}};
  j["exact_long_horizon"] = xl;
  nlohmann::json es = nlohmann::json::array();
  for (const auto& e : r.entries) es.push_back(entryJson(e));
  j["entries"] = es;
  if (!r.seed_exact.empty() || !r.seed_entries.empty()) {
    nlohmann::json sx = nlohmann::json::object(), se = nlohmann::json::array();
    for (const auto& [cn, x] : r.seed_exact) sx[cn] = entryJson(x);
    for (const auto& e : r.seed_entries) se.push_back(entryJson(e));
    j["seed_preset"] = {{"tuning", tuningJson(r.seed_tuning)}, {"exact", sx}, {"entries", se}};
  }
  nlohmann::json tm = nlohmann::json::object();
  for (const auto& [k, v] : r.timings) tm[k] = v;
  j["seconds"] = tm;
  return j;
}

}  // namespace snaprom
