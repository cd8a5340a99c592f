// The comparison report: findings, one table + one error-vs-n_z plot per study and case, time
// histories of truth vs each method, pole migration over the grid (docs/design.md §8, issue 5).
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "report/svg_plot.h"
#include "studies/compare.h"

namespace snaprom {

namespace {

using report::Figure;
using report::formatNumber;
using report::linePlot;
using report::PlotOptions;
using report::Series;
using report::Table;

std::string slug(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

std::string methodColor(const std::string& m) {
  if (m == "bmd") return report::paletteColor(0);
  if (m == "iorom") return report::paletteColor(1);
  if (m == "admdc") return report::paletteColor(2);
  return report::paletteColor(3);
}

// "C_l on sweeps/ramp_sine (all methods), …": the outputs measured against the floor at `order`.
std::string flooredList(const CompareResult& r, const std::vector<const ErrorCurve*>& cs, int order) {
  std::map<std::pair<std::string, std::size_t>, std::vector<std::string>> hit;
  std::map<std::string, int> methods;
  for (const auto* c : cs) {
    methods[c->case_name]++;
    for (std::size_t k = 0; k < c->orders.size() && k < c->floored.size(); ++k)
      if (c->orders[k] == order)
        for (std::size_t i = 0; i < c->floored[k].size(); ++i)
          if (c->floored[k][i]) hit[{c->case_name, i}].push_back(methodLabel(c->method));
  }
  std::string out;
  for (const auto& [key, ms] : hit) {
    out += (out.empty() ? "" : "; ") + r.output_names[key.second] + " on " + key.first + " (";
    if (static_cast<int>(ms.size()) == methods[key.first]) {
      out += "all methods";
    } else {
      for (std::size_t m = 0; m < ms.size(); ++m) out += (m ? ", " : "") + ms[m];
    }
    out += ")";
  }
  return out;
}

// Error table of one study: rows = orders, columns = case × method (primary output).
void studyTables(report::Report& rep, const CompareResult& r, const std::string& study,
                 const std::string& what) {
  const auto cs = r.curvesOf(study);
  if (cs.empty()) return;
  const int po = r.primary_output;
  std::vector<std::string> cases;
  for (const auto* c : cs)
    if (std::find(cases.begin(), cases.end(), c->case_name) == cases.end()) cases.push_back(c->case_name);
  Table t;
  t.name = slug(study) + "_errors";
  t.caption = study + ": relative error of " + r.output_names[po] + " in % vs n_z (" + what + ")";
  t.header = {"n_z"};
  std::set<int> orders;
  for (const auto* c : cs) {
    t.header.push_back(c->case_name + " " + methodLabel(c->method));
    orders.insert(c->orders.begin(), c->orders.end());
  }
  for (int o : orders) {
    std::vector<std::string> row = {std::to_string(o)};
    for (const auto* c : cs) {
      std::string v = "";
      for (std::size_t k = 0; k < c->orders.size(); ++k)
        if (c->orders[k] == o) v = formatNumber(c->errors[k](po), 4);
      row.push_back(v);
    }
    t.rows.push_back(row);
  }
  rep.table(t);
  {
    std::vector<const ErrorCurve*> floored;
    for (const auto* c : cs)
      for (const auto& f : c->floored)
        if (po < static_cast<int>(f.size()) && f[static_cast<std::size_t>(po)]) {
          floored.push_back(c);
          break;
        }
    std::set<std::string> names;
    for (const auto* c : floored) names.insert(c->case_name + " " + methodLabel(c->method));
    if (!names.empty()) {
      std::string l;
      for (const auto& n : names) l += (l.empty() ? "" : ", ") + n;
      rep.paragraph("At some orders " + r.output_names[po] +
                    " is measured against the floor (1 % of its training range): " + l + ".");
    }
  }
  for (const auto& cn : cases) {
    std::vector<Series> ss;
    for (const auto* c : cs) {
      if (c->case_name != cn) continue;
      Series s;
      s.label = methodLabel(c->method);
      s.color = methodColor(c->method);
      s.markers = true;
      for (std::size_t k = 0; k < c->orders.size(); ++k) {
        s.x.push_back(c->orders[k]);
        s.y.push_back(c->errors[k](po));
      }
      ss.push_back(s);
    }
    PlotOptions o;
    o.title = study + ": " + cn;
    o.xlabel = "model order n_z";
    o.ylabel = "relative error of " + r.output_names[po] + " (%)";
    o.log_y = true;
    rep.figure({slug(study + "_" + cn), study + " — error of " + r.output_names[po] + " vs n_z, " + cn,
                linePlot(ss, o)});
  }
}

void historyFigures(report::Report& rep, const CompareResult& r, const std::vector<int>& outputs,
                    const std::string& prefix, const std::string& what) {
  std::string plabel = r.parameter_name.empty() ? std::string("scheduling parameter") : r.parameter_name;
  if (!r.parameter_unit.empty()) plabel += " (" + r.parameter_unit + ")";
  for (const auto& h : r.histories) {
    for (int out : outputs) {
      const std::size_t o_ = static_cast<std::size_t>(out);
      const std::string unit = o_ < r.output_units.size() ? r.output_units[o_] : std::string();
      std::vector<Series> ss;
      Series truth;
      truth.label = "truth";
      truth.color = "#000000";
      for (Eigen::Index k = 0; k < h.t.size(); ++k) {
        truth.x.push_back(h.t(k));
        truth.y.push_back(h.truth(out, k));
      }
      ss.push_back(truth);
      for (const auto& [m, y] : h.predicted) {
        Series s;
        s.label = methodLabel(m);
        s.color = methodColor(m);
        // Dashes turn fast (PRBS) histories into a block; solid lines in the method colours stay legible.
        s.dashed = false;
        for (Eigen::Index k = 0; k < h.t.size(); ++k) {
          s.x.push_back(h.t(k));
          s.y.push_back(y(out, k));
        }
        ss.push_back(s);
      }
      // The scheduling parameter along the run, against the right axis.
      if (h.rho.size() == h.t.size() && h.rho.size() > 0) {
        Series v;
        v.label = r.parameter_name.empty() ? std::string("parameter") : r.parameter_name;
        v.color = "#999999";
        v.dashed = true;
        v.right_axis = true;
        v.x.assign(h.t.data(), h.t.data() + h.t.size());
        v.y.assign(h.rho.data(), h.rho.data() + h.rho.size());
        ss.push_back(v);
      }
      PlotOptions o;
      o.title = r.output_names[o_] + ", " + h.case_name + ", n_z = " + std::to_string(h.order);
      o.xlabel = "time (s)";
      o.ylabel = r.output_names[o_] + (unit.empty() ? "" : " (" + unit + ")");
      o.y2label = plabel;
      o.width = 900;
      o.height = 320;
      rep.figure({slug(prefix + "_" + h.case_name + "_" + r.output_names[o_]),
                  what + ": " + r.output_names[o_] + (unit.empty() ? "" : " in " + unit) + ", " +
                      h.case_name + "; grey dashed: " + plabel + " along the run (right axis)",
                  linePlot(ss, o)});
    }
  }
}

}  // namespace

report::Report comparisonReport(const CompareResult& r) {
  report::Report rep("snaprom comparison — " + r.dataset);
  rep.heading("Summary");
  if (!r.findings.empty()) rep.bullets(r.findings);
  std::vector<std::string> facts;
  {
    std::ostringstream os;
    os << "Grid: " << r.grid.size() << " points (" << formatNumber(r.grid.front(), 4) << " … "
       << formatNumber(r.grid.back(), 4) << "); outputs: ";
    for (std::size_t i = 0; i < r.output_names.size(); ++i) os << (i ? ", " : "") << r.output_names[i];
    os << "; primary output for the error plots: " << r.output_names[r.primary_output] << ".";
    facts.push_back(os.str());
  }
  {
    std::ostringstream os;
    os << "Studies run: ";
    for (std::size_t i = 0; i < r.ran.size(); ++i) os << (i ? ", " : "") << r.ran[i];
    facts.push_back(os.str() + ".");
  }
  for (const auto& s : r.skipped) facts.push_back("Skipped — " + s);
  if (!r.gramian_source.empty()) facts.push_back("BMD Gramians: " + r.gramian_source + ".");
  for (const auto& [m, s] : r.fit_seconds)
    facts.push_back("Fit time of the " + methodLabel(m) + " sweep on the full grid: " + formatNumber(s, 3) +
                    " s.");
  facts.push_back("Metric: " + r.error_scale.rule() + ".");
  rep.bullets(facts);

  if (!r.curvesOf("S2").empty()) {
    rep.heading("S2 — parameter-varying manoeuvres (seed 003 Fig. 4)");
    rep.paragraph(
        "Error of the primary output against the model order for each manoeuvre of the dataset's sweeps.");
    studyTables(rep, r, "S2", "speed-varying manoeuvres");
    rep.heading(
        "Time histories at n_z = " + std::to_string(r.histories.empty() ? 0 : r.histories.front().order) +
            " (seed 003 Fig. 3)",
        3);
    historyFigures(rep, r, {r.primary_output}, "history", "Truth vs each method");
  }
  if (!r.diagnostics.empty()) {
    rep.heading("Model diagnostics (what limits each method)", 3);
    const bool exact = std::any_of(r.diagnostics.begin(), r.diagnostics.end(), [](const ModelDiagnostic& d) {
      return std::isfinite(d.exact_projection_error);
    });
    rep.paragraph(
        "Per method and order: the one-step regression residual ‖T − ΘΦ‖_F/‖T‖_F of seed 003 eq. (21) "
        "(median and "
        "largest over the grid points), the largest spectral radius of the local models and how many are "
        "unstable, and for the fixed-basis models (IOROM Q, BMD V) the share of the training states and of "
        "the "
        "manoeuvres' states outside span(V), ‖(I − VVᵀ)X‖_F/‖X‖_F. " +
        std::string(
            exact ? "The dataset stores the solver's operators, so the last column gives the error of the "
                    "same basis with the exact operators (F_j = W_jᵀA_jV, G_j = W_jᵀB_j, L_j = W_jᵀR_j, "
                    "H_j = C_jV; W_j = V for IOROM): when it is close to the fitted model's error, the "
                    "basis and not the regression limits the method. The last column is the share of the "
                    "primary output "
                    "that the projection x → V W_jᵀx itself loses on the manoeuvres' states."
                  : "With the solver's operators stored in the dataset (`snaprom plant export-linear`) "
                    "the table would also show the error of the same basis with the exact operators."));
    Table t;
    t.name = "diagnostics";
    t.caption = "Model diagnostics on the manoeuvres (errors: median over the sweeps, " +
                r.output_names[r.primary_output] + ", %)";
    t.header = {"method",
                "n_z",
                "residual median",
                "residual max",
                "max ρ(F_j)",
                "unstable",
                "train states outside V (%)",
                "validation states outside V (%)",
                "error fitted (%)"};
    if (exact) {
      t.header.push_back("error exact operators, same basis (%)");
      t.header.push_back(r.output_names[r.primary_output] + " lost by the projection (%)");
    }
    auto num = [](double v) { return std::isfinite(v) ? formatNumber(v, 3) : std::string(""); };
    for (const auto& d : r.diagnostics) {
      std::vector<std::string> row = {
          methodLabel(d.method),      std::to_string(d.order),
          num(d.median_residual),     num(d.max_residual),
          num(d.max_spectral_radius), std::to_string(d.unstable_points) + "/" + std::to_string(d.points),
          num(d.train_unexplained),   num(d.validation_unexplained),
          num(d.fitted_error)};
      if (exact) {
        row.push_back(num(d.exact_projection_error));
        row.push_back(num(d.output_projection_loss));
      }
      t.rows.push_back(row);
    }
    rep.table(t);
  }
  if (!r.curvesOf("S1").empty()) {
    rep.heading("S1 — fixed-parameter sine runs (seed 003 Fig. 2)");
    studyTables(rep, r, "S1", "frozen parameter, sine inputs");
  }
  if (!r.curvesOf("LOSO").empty()) {
    rep.heading("Leave-one-point-out validation");
    rep.paragraph(
        "Each interior grid point is left out of the training, and its runs are predicted by the model "
        "interpolated from the remaining points.");
    studyTables(rep, r, "LOSO", "leave one point out");
  }
  if (!r.curvesOf("S3").empty()) {
    rep.heading("S3 — grid density (seed 003 Fig. 5)");
    studyTables(rep, r, "S3", "fits on coarser grids, PRBS manoeuvre");
  }
  if (!r.histories.empty() && r.output_names.size() > 1) {
    rep.heading("S4 — other outputs at n_z = " + std::to_string(r.histories.front().order) +
                " (seed 003 Figs. 6–7)");
    Table t;
    t.name = "S4_errors";
    t.caption =
        "S4: relative error in % of every output at n_z = " + std::to_string(r.histories.front().order);
    t.header = {"case", "method"};
    for (const auto& n : r.output_names) t.header.push_back(n);
    for (const auto* c : r.curvesOf("S2"))
      for (std::size_t k = 0; k < c->orders.size(); ++k) {
        if (c->orders[k] != r.histories.front().order) continue;
        std::vector<std::string> row = {c->case_name, methodLabel(c->method)};
        for (Eigen::Index i = 0; i < c->errors[k].size(); ++i)
          row.push_back(formatNumber(c->errors[k](i), 4));
        t.rows.push_back(row);
      }
    rep.table(t);
    const std::string fl = flooredList(r, r.curvesOf("S2"), r.histories.front().order);
    if (!fl.empty())
      rep.paragraph(
          "Measured against the floor (1 % of the training range, see Metric), because the "
          "manoeuvre hardly excites them: " +
          fl + ".");
    historyFigures(rep, r, r.other_outputs, "s4", "S4");
  }
  if (!r.poles.empty()) {
    rep.heading("Pole migration over the grid");
    rep.paragraph(
        "Continuous-equivalent poles s = log(λ)/Δt of every local model at the detail order: frequency and "
        "damping against the scheduling parameter. Smooth tracks mean the local models vary continuously.");
    for (const auto& ps : r.poles) {
      Series f, z;
      f.label = z.label = methodLabel(ps.method);
      f.color = z.color = methodColor(ps.method);
      f.line = z.line = false;
      f.markers = z.markers = true;
      for (std::size_t j = 0; j < ps.rho.size(); ++j)
        for (Eigen::Index i = 0; i < ps.poles[j].size(); ++i) {
          const std::complex<double> s = ps.poles[j](i);
          if (s.imag() < 0) continue;
          f.x.push_back(ps.rho[j]);
          f.y.push_back(std::abs(s.imag()) / (2 * M_PI));
          z.x.push_back(ps.rho[j]);
          z.y.push_back(std::abs(s) > 0 ? -s.real() / std::abs(s) : 0.0);
        }
      PlotOptions o;
      o.xlabel = r.parameter_name.empty() ? std::string("scheduling parameter") : r.parameter_name;
      if (!r.parameter_unit.empty()) o.xlabel += " (" + r.parameter_unit + ")";
      o.legend = false;
      o.width = 460;
      o.height = 320;
      o.title = methodLabel(ps.method) + " n_z = " + std::to_string(ps.order) + ": frequency";
      o.ylabel = "frequency (Hz)";
      rep.figure({slug("poles_freq_" + ps.method), methodLabel(ps.method) + " pole frequencies over the grid",
                  linePlot({f}, o)});
      o.title = methodLabel(ps.method) + " n_z = " + std::to_string(ps.order) + ": damping";
      o.ylabel = "damping ratio ζ";
      rep.figure({slug("poles_damping_" + ps.method), methodLabel(ps.method) + " pole damping over the grid",
                  linePlot({z}, o)});
    }
  }
  if (!r.model_plots.empty()) {
    rep.heading("Fitted models at n_z = " + std::to_string(r.model_plots.front().summary.order) +
                ": poles, Hankel singular values, σ_max");
    rep.paragraph(
        "What `snaprom plot MODEL.h5` shows for a model file: the eigenvalues of every local model in the "
        "z-plane coloured by " +
        parameterLabel(r.model_plots.front().summary, r.model_plots.front().channels) +
        ", the stored Hankel singular values, and σ_max of the local models at the first, middle and last "
        "grid point" +
        std::string(
            std::any_of(r.model_plots.begin(), r.model_plots.end(),
                        [](const ModelPlotSet& m) {
                          for (const auto& x : m.sigma.reference_sigma)
                            if (x.size() > 0) return true;
                          return false;
                        })
                ? " against the data set's exact linear models (dashed)."
                : " (the data set stores no linear models; `snaprom plant export-linear` adds them)."));
    for (const auto& mp : r.model_plots) {
      const std::string label = methodLabel(mp.method) + ": ";
      report::Figure f = poleMapFigure(mp.summary, mp.channels, slug("model_poles_" + mp.method), label);
      rep.figure(f);
      if (hsvFigure(mp.summary, mp.channels, slug("model_hsv_" + mp.method), &f, label)) rep.figure(f);
      if (!mp.sigma.figure.svg.empty()) {
        f = mp.sigma.figure;
        f.name = slug("model_sigma_max_" + mp.method);
        f.caption = label + f.caption;
        rep.figure(f);
      }
    }
  }
  if (!r.warnings.empty()) {
    rep.heading("Warnings");
    std::vector<std::string> w;
    for (std::size_t i = 0; i < r.warnings.size() && i < 40; ++i)
      w.push_back("`" + r.warnings[i].code + "` " + r.warnings[i].message);
    if (r.warnings.size() > 40) w.push_back("… and " + std::to_string(r.warnings.size() - 40) + " more");
    rep.bullets(w);
  }
  return rep;
}

}  // namespace snaprom
