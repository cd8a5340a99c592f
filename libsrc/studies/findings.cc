#include "studies/findings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "report/report_writer.h"
#include "studies/error_metrics.h"

namespace snaprom {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string pct(double v) {
  return report::formatNumber(v, 3) + " %";
}

double errAt(const ErrorCurve& c, int order, int po) {
  for (std::size_t k = 0; k < c.orders.size(); ++k)
    if (c.orders[k] == order) return c.errors[k](po);
  return kNaN;
}

const ModelDiagnostic* diagnosticAt(const CompareResult& r, const std::string& method, int max_order) {
  const ModelDiagnostic* best = nullptr;
  for (const auto& d : r.diagnostics)
    if (d.method == method && d.order <= max_order && (!best || d.order > best->order)) best = &d;
  return best;
}

// 1. BMD lowest at low orders (seed 003 Figs. 2, 4).
void lowOrder(const CompareResult& r, const FindingsOptions& o, const std::string& study,
              const std::vector<const ErrorCurve*>& curves, const std::set<std::string>& cases,
              std::vector<Finding>& out) {
  const int po = r.primary_output;
  std::map<std::string, std::vector<double>> low;
  int bmd_best = 0, pairs = 0;
  for (const auto& cn : cases)
    for (int ord : o.orders) {
      if (ord > o.low_order_max) continue;
      std::map<std::string, double> e;
      for (const auto* c : curves)
        if (c->case_name == cn) e[c->method] = errAt(*c, ord, po);
      if (!e.count("bmd") || !std::isfinite(e["bmd"])) continue;
      ++pairs;
      bool best = true;
      for (auto& [m, v] : e) {
        low[m].push_back(v);
        if (m != "bmd" && std::isfinite(v) && v < e["bmd"]) best = false;
      }
      bmd_best += best;
    }
  if (pairs == 0) return;
  Finding f;
  f.key = "low_order";
  const double mb = medianOfFinite(low["bmd"]), mi = medianOfFinite(low["iorom"]),
               ma = medianOfFinite(low["admdc"]);
  f.values = {{"bmd_best", bmd_best},
              {"pairs", pairs},
              {"median_bmd", mb},
              {"median_iorom", mi},
              {"median_admdc", ma}};
  f.agrees = mb <= mi && mb <= ma;
  std::ostringstream os;
  os << "**BMD at low order (n_z ≤ " << o.low_order_max << ", " << study
     << ")**: BMD has the lowest error in " << bmd_best << " of " << pairs
     << " (case, n_z) pairs; median errors BMD " << pct(mb) << ", IOROM " << pct(mi) << ", aDMDc " << pct(ma)
     << ". "
     << (f.agrees ? "Agrees with seed 003 (Figs. 2, 4)."
                  : "Disagrees with seed 003, which reports BMD lowest at low orders.");
  f.text = os.str();
  out.push_back(std::move(f));
}

// 2. Convergence at high orders: spread among the methods at the last `high_orders` orders; when a
// method lags, the diagnostics say whether its basis or its regression limits it.
void convergence(const CompareResult& r, const FindingsOptions& o,
                 const std::vector<const ErrorCurve*>& curves, const std::set<std::string>& cases,
                 std::vector<Finding>& out) {
  const int po = r.primary_output;
  std::vector<int> common = o.orders;
  std::sort(common.begin(), common.end());
  if (common.empty()) return;
  const std::size_t first = common.size() > std::size_t(o.high_orders) ? common.size() - o.high_orders : 0;
  std::vector<double> spreads;
  std::map<std::string, std::vector<double>> high;
  for (std::size_t k = first; k < common.size(); ++k)
    for (const auto& cn : cases) {
      double lo = INFINITY, hi = 0;
      for (const auto* c : curves)
        if (c->case_name == cn) {
          const double v = errAt(*c, common[k], po);
          if (!std::isfinite(v)) continue;
          lo = std::min(lo, v);
          hi = std::max(hi, v);
          high[c->method].push_back(v);
        }
      if (std::isfinite(lo) && lo > 0) spreads.push_back(hi / lo);
    }
  if (spreads.empty()) return;
  Finding f;
  f.key = "convergence";
  const double sp = medianOfFinite(spreads);
  f.values["ratio"] = sp;
  double best = INFINITY;
  for (auto& [m, v] : high) {
    f.values["median_" + m] = medianOfFinite(v);
    best = std::min(best, medianOfFinite(v));
  }
  f.agrees = sp < o.converged_ratio;
  std::ostringstream os;
  os << "**Convergence at high order (n_z = " << common[first] << "…" << common.back()
     << ")**: median ratio of the largest to the smallest method error " << report::formatNumber(sp, 3)
     << " (medians";
  for (const char* m : {"bmd", "iorom", "admdc", "dmdc"})
    if (high.count(m)) os << " " << methodLabel(m) << " " << pct(medianOfFinite(high[m]));
  os << "). "
     << (f.agrees ? "The methods converge, as seed 003 reports (ratio below " +
                        report::formatNumber(o.converged_ratio, 3) + ")."
                  : "The methods have not converged within a factor " +
                        report::formatNumber(o.converged_ratio, 3) + " at these orders, unlike seed 003.");
  // Evidence for every lagging method with a fixed basis (model diagnostics table).
  for (auto& [m, v] : high) {
    if (f.agrees || !(medianOfFinite(v) > o.converged_ratio * best)) continue;
    const ModelDiagnostic* d = diagnosticAt(r, m, common.back());
    if (!d) continue;
    std::vector<std::string> parts;
    if (std::isfinite(d->validation_unexplained))
      parts.push_back("its basis leaves " + pct(d->validation_unexplained) +
                      " of the validation states outside its span (" + pct(d->train_unexplained) +
                      " of the training states)" +
                      (std::isfinite(d->output_projection_loss)
                           ? ", and the projection onto it loses " + pct(d->output_projection_loss) + " of " +
                                 r.output_names[po]
                           : std::string()));
    if (std::isfinite(d->median_residual))
      parts.push_back("median one-step regression residual " + report::formatNumber(d->median_residual, 3));
    if (d->points > 0)
      parts.push_back(std::to_string(d->unstable_points) + " of " + std::to_string(d->points) +
                      " local models unstable");
    if (std::isfinite(d->exact_projection_error)) {
      const bool basis = d->exact_projection_error > 0.5 * d->fitted_error;
      parts.push_back(
          "the same basis with the exact operators gives " + pct(d->exact_projection_error) + " (fitted " +
          pct(d->fitted_error) + "), so the " +
          (basis ? "basis, not the regression, limits it" : "regression, not the basis, limits it"));
      f.values["exact_projection_" + m] = d->exact_projection_error;
    } else if (std::isfinite(d->validation_unexplained)) {
      parts.push_back(
          "with the solver's operators stored (`snaprom plant export-linear`) the report also checks "
          "the same basis with the exact operators");
    }
    os << " " << methodLabel(m) << " at n_z = " << d->order << ":";
    for (std::size_t i = 0; i < parts.size(); ++i) os << (i ? "; " : " ") << parts[i];
    os << ".";
    f.values["validation_unexplained_" + m] = d->validation_unexplained;
  }
  f.text = os.str();
  out.push_back(std::move(f));
}

// 3. Run-time cost of the aDMDc bank against one interpolated LPV model.
void bankCost(const CompareResult& r, const FindingsOptions& o, std::vector<Finding>& out) {
  const auto& sim = r.sim_seconds_per_step;
  if (!sim.count("admdc") || !(sim.count("bmd") || sim.count("iorom"))) return;
  const double a = sim.at("admdc");
  const double b = sim.count("bmd") ? sim.at("bmd") : sim.at("iorom");
  Finding f;
  f.key = "bank_cost";
  f.agrees = true;
  f.values = {{"admdc_us", a * 1e6}, {"lpv_us", b * 1e6}, {"ratio", a / std::max(b, 1e-12)}};
  std::ostringstream os;
  os << "**Cost of the aDMDc bank**: simulating the manoeuvre at n_z = " << o.detail_order << " takes "
     << report::formatNumber(a * 1e6, 3) << " µs per step with aDMDc's " << o.grid_points
     << " parallel local models (lifted n_x = " << o.state_dimension << " states interpolated) against "
     << report::formatNumber(b * 1e6, 3) << " µs for one interpolated LPV model ("
     << report::formatNumber(a / std::max(b, 1e-12), 3)
     << "×). aDMDc needs the whole bank at run time; BMD and IOROM do not.";
  f.text = os.str();
  out.push_back(std::move(f));
}

// 4. Grid density (Fig. 5): per method, the worst coarse/fine error ratio over n_z and the orders
// where the coarse grid is more than `degraded_ratio` times worse.
void gridDensity(const CompareResult& r, const FindingsOptions& o, std::vector<Finding>& out) {
  const int po = r.primary_output;
  const auto s3 = r.curvesOf("S3");
  if (s3.empty()) return;
  std::string coarse, fine;
  std::size_t cmin = SIZE_MAX, cmax = 0;
  for (const auto* c : s3) {
    const auto eq = c->case_name.rfind('=');
    if (eq == std::string::npos) continue;
    const std::size_t ng = std::stoul(c->case_name.substr(eq + 1));
    if (ng < cmin) cmin = ng, coarse = c->case_name;
    if (ng > cmax) cmax = ng, fine = c->case_name;
  }
  if (coarse.empty() || coarse == fine) return;
  struct Hurt {
    double worst = 0, coarse = kNaN, fine = kNaN;  // largest ratio and the errors at that order
    int count = 0, lo = 0, hi = 0, at = 0;
  };
  std::map<std::string, Hurt> hurt;
  for (const auto* cc : s3) {
    if (cc->case_name != coarse) continue;
    for (const auto* cf : s3) {
      if (cf->case_name != fine || cf->method != cc->method) continue;
      Hurt h;
      for (std::size_t k = 0; k < cc->orders.size(); ++k) {
        const double a = cc->errors[k](po), b = errAt(*cf, cc->orders[k], po);
        if (!std::isfinite(a) || !std::isfinite(b) || b <= 0) continue;
        if (a / b > h.worst) h.worst = a / b, h.at = cc->orders[k], h.coarse = a, h.fine = b;
        if (a > o.degraded_ratio * b) {
          if (h.count++ == 0) h.lo = cc->orders[k];
          h.hi = cc->orders[k];
        }
      }
      hurt[cc->method] = h;
    }
  }
  if (hurt.empty()) return;
  Finding f;
  f.key = "grid_density";
  std::ostringstream os;
  os << "**Grid density (S3, n_g = " << cmin << " vs " << cmax
     << ")**: worst error ratio coarse/fine over n_z —";
  const char* sep = "";
  for (const char* m : {"admdc", "iorom", "bmd", "dmdc"}) {
    if (!hurt.count(m)) continue;
    const Hurt& h = hurt[m];
    os << sep;
    sep = ",";
    f.values["worst_" + std::string(m)] = h.worst;
    f.values["hurt_orders_" + std::string(m)] = h.count;
    os << " " << methodLabel(m) << " " << report::formatNumber(h.worst, 3) << "× at n_z = " << h.at << " ("
       << pct(h.coarse) << " vs " << pct(h.fine) << "; " << h.count << " orders worse than "
       << report::formatNumber(o.degraded_ratio, 3) << "×";
    if (h.count) os << ", n_z = " << h.lo << "…" << h.hi;
    os << ")";
  }
  os << ".";
  if (hurt.count("admdc") && (hurt.count("bmd") || hurt.count("iorom"))) {
    const Hurt& a = hurt["admdc"];
    std::vector<std::string> more, not_more;
    for (const char* m : {"iorom", "bmd"}) {
      if (!hurt.count(m)) continue;
      const Hurt& h = hurt[m];
      (h.count > a.count && h.worst > a.worst ? more : not_more).push_back(methodLabel(m));
    }
    f.agrees = !more.empty();
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " and " : "") + v[i];
      return s;
    };
    if (f.agrees) {
      os << " The coarse grid hurts " << join(more)
         << " more than aDMDc at some orders, as in seed 003 Fig. 5";
      if (!not_more.empty()) os << "; not " << join(not_more) << ", unlike the paper";
      os << ".";
    } else {
      os << " Here aDMDc degrades at least as much as " << join(not_more)
         << " on the coarse grid, unlike seed "
            "003 Fig. 5.";
    }
  }
  f.text = os.str();
  out.push_back(std::move(f));
}

}  // namespace

std::vector<Finding> paperFindings(const CompareResult& r, const FindingsOptions& o) {
  std::vector<Finding> out;
  const std::string study = !r.curvesOf("S2").empty() ? "S2" : (!r.curvesOf("LOSO").empty() ? "LOSO" : "S1");
  const auto curves = r.curvesOf(study);
  std::set<std::string> cases;
  for (const auto* c : curves) cases.insert(c->case_name);
  bool have = !curves.empty();
  for (const char* m : {"bmd", "iorom", "admdc"})
    have = have &&
           std::any_of(curves.begin(), curves.end(), [&](const ErrorCurve* c) { return c->method == m; });
  if (have) {
    lowOrder(r, o, study, curves, cases, out);
    convergence(r, o, curves, cases, out);
  }
  bankCost(r, o, out);
  gridDensity(r, o, out);
  return out;
}

}  // namespace snaprom
