#include "studies/model_plots.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "core/error.h"
#include "mor/state_space.h"
#include "report/svg_plot.h"

namespace snaprom {

using report::Figure;
using report::PlotOptions;
using report::Series;

void ModelPlotOptions::validate() const {
  if (frequencies < 2)
    throw InputError("plot options: frequencies = " + std::to_string(frequencies) + " must be at least 2");
  if (!(fmin_hz >= 0.0) || !std::isfinite(fmin_hz))
    throw InputError("plot options: fmin_hz = " + std::to_string(fmin_hz) + " must be finite and >= 0");
}

std::string parameterLabel(const ModelSummary& s, const ModelChannels& channels) {
  std::string name = s.parameter_names.empty() ? std::string() : s.parameter_names.front();
  if (name.empty()) name = "scheduling parameter";
  const std::string unit = ModelChannels::at(channels.parameter_units, 0);
  return unit.empty() ? name : name + " (" + unit + ")";
}

namespace {

std::string shortNumber(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

// "V = 20 m/s" for grid point j.
std::string pointLabel(const ModelSummary& s, const ModelChannels& channels, std::size_t j) {
  const auto& p = s.points[j];
  if (p.rho.size() == 0) return p.id;
  std::string name = s.parameter_names.empty() ? std::string("rho") : s.parameter_names.front();
  const std::string unit = ModelChannels::at(channels.parameter_units, 0);
  return name + " = " + shortNumber(p.rho(0)) + (unit.empty() ? "" : " " + unit);
}

// Position of point j on the colour scale: the first parameter between its smallest and largest value.
double colourPosition(const ModelSummary& s, std::size_t j) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : s.points)
    if (p.rho.size() > 0) lo = std::min(lo, p.rho(0)), hi = std::max(hi, p.rho(0));
  // The scale stops short of its lightest yellow, which is hard to see on white.
  constexpr double kTop = 0.85;
  if (s.points[j].rho.size() == 0 || !(hi > lo))
    return s.points.size() > 1 ? kTop * double(j) / double(s.points.size() - 1) : 0.0;
  return kTop * (s.points[j].rho(0) - lo) / (hi - lo);
}

// With many grid points the legend names the first, the last and a few in between.
bool inLegend(std::size_t j, std::size_t n) {
  if (n <= 8) return true;
  const std::size_t step = (n + 4) / 5;
  return j == 0 || j + 1 == n || j % step == 0;
}

std::string colourNote(const ModelSummary& s, const ModelChannels& channels) {
  return "colour: " + parameterLabel(s, channels) + ", dark blue = smallest, yellow = largest";
}

}  // namespace

Figure poleMapFigure(const ModelSummary& s, const ModelChannels& channels, const std::string& name,
                     const std::string& title_prefix) {
  const bool discrete = s.dt > 0.0;
  std::vector<Series> ss;
  if (discrete) {
    Series c;
    c.label = "|z| = 1";
    c.color = "#888888";
    c.dashed = true;
    c.in_legend = false;
    for (int i = 0; i <= 360; ++i) {
      c.x.push_back(std::cos(i * M_PI / 180.0));
      c.y.push_back(std::sin(i * M_PI / 180.0));
    }
    ss.push_back(c);
  }
  for (std::size_t j = 0; j < s.points.size(); ++j) {
    Series p;
    p.label = pointLabel(s, channels, j);
    p.color = report::sequentialColor(colourPosition(s, j));
    p.line = false;
    p.markers = true;
    p.marker_radius = 3.0;
    p.in_legend = inLegend(j, s.points.size());
    for (Eigen::Index i = 0; i < s.points[j].poles.size(); ++i) {
      p.x.push_back(s.points[j].poles(i).real());
      p.y.push_back(s.points[j].poles(i).imag());
    }
    ss.push_back(p);
  }
  PlotOptions o;
  o.title = title_prefix + (discrete ? "Poles (z-plane), n_z = " : "Poles (s-plane), n_z = ") +
            std::to_string(s.order);
  o.xlabel = discrete ? "Re z" : "Re s (1/s)";
  o.ylabel = discrete ? "Im z" : "Im s (rad/s)";
  o.equal_aspect = true;
  o.width = 640;
  o.height = 520;
  return {name,
          std::string(discrete
                          ? "Eigenvalues of F at every grid point, with the unit circle (stability: inside). "
                          : "Eigenvalues of F at every grid point (stability: left half-plane). ") +
              colourNote(s, channels) + ".",
          report::linePlot(ss, o)};
}

bool hsvFigure(const ModelSummary& s, const ModelChannels& channels, const std::string& name, Figure* out,
               const std::string& title_prefix) {
  std::vector<Series> ss;
  for (std::size_t j = 0; j < s.points.size(); ++j) {
    const Eigen::VectorXd& h = s.points[j].hsv;
    if (h.size() == 0 || !(h(0) > 0)) continue;
    Series p;
    p.label = pointLabel(s, channels, j);
    p.color = report::sequentialColor(colourPosition(s, j));
    p.markers = h.size() <= 60;
    p.marker_radius = 2.0;
    p.in_legend = inLegend(j, s.points.size());
    // The decay that matters for the order: the first max(4 n_z, 30) values down to 1e-16 σ_1
    // (below that the stored values are round-off).
    const Eigen::Index shown = std::min<Eigen::Index>(h.size(), std::max(4 * s.order, 30));
    for (Eigen::Index i = 0; i < shown && h(i) >= 1e-16 * h(0); ++i) {
      p.x.push_back(double(i + 1));
      p.y.push_back(h(i) / h(0));
    }
    ss.push_back(p);
  }
  if (ss.empty()) return false;
  PlotOptions o;
  o.title = title_prefix + "Hankel singular values (model order n_z = " + std::to_string(s.order) + ")";
  o.xlabel = "index i";
  o.ylabel = "σ_i / σ_1";
  o.log_y = true;
  o.width = 640;
  o.height = 400;
  *out = {name,
          "Stored Hankel singular values per grid point, each divided by its largest; " +
              colourNote(s, channels) + ".",
          report::linePlot(ss, o)};
  return true;
}

Eigen::VectorXd localSigmaMax(const LocalModel& m, double dt, const Eigen::VectorXd& omega) {
  // ξ = z − L u: ξ⁺ = F ξ + (G + F L) u, y = H ξ + (D + H L) u + P u⁺ (the P term is added per z).
  StateSpace g{m.F, m.G, m.H, m.D, dt};
  const bool alg = m.L.size() > 0 && m.L.rows() == m.F.rows();
  if (alg) {
    g.B = m.G + m.F * m.L;
    g.D = m.D + m.H * m.L;
  }
  g.validate("local model");
  const FrequencyResponse fr(g);
  Eigen::VectorXd out(omega.size());
  for (Eigen::Index q = 0; q < omega.size(); ++q) {
    Eigen::MatrixXcd G = fr.at(omega(q));
    if (m.P.size() > 0 && m.P.rows() == G.rows() && m.P.cols() == G.cols() && dt > 0.0)
      G += std::exp(std::complex<double>(0.0, omega(q) * dt)) * m.P.cast<std::complex<double>>();
    out(q) = sigmaMax(G);
  }
  return out;
}

SigmaMaxPlot sigmaMaxPlot(const ModelFileContent& content, const std::vector<ReferenceModel>& references,
                          const ModelPlotOptions& options, const std::string& name) {
  options.validate();
  const LpvModel& m = content.lpv;
  if (m.points.empty())
    throw InputError("the model file holds no local state-space models (an aDMDc/DMDc bank): no σ_max plot");
  const ModelSummary s = summarizeModel(content);
  std::vector<std::size_t> idx;
  if (options.points.empty()) {
    idx = {0, m.points.size() / 2, m.points.size() - 1};
    idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  } else {
    for (const auto& id : options.points) {
      std::size_t j = 0;
      while (j < s.points.size() && s.points[j].id != id) ++j;
      if (j == s.points.size())
        throw InputError("plot: no grid point '" + id + "' (the model has " + s.points.front().id + " … " +
                         s.points.back().id + ")");
      idx.push_back(j);
    }
  }
  const double dt = m.dt;
  double fmax = 0.0;
  if (dt > 0.0) {
    fmax = 0.5 / dt;
  } else {
    for (const auto& p : s.points)
      for (Eigen::Index i = 0; i < p.poles.size(); ++i) fmax = std::max(fmax, std::abs(p.poles(i)));
    fmax = std::max(1.0, 10.0 * fmax) / (2 * M_PI);
  }
  const double fmin = options.fmin_hz > 0.0 ? options.fmin_hz : 1e-3 * fmax;
  if (!(fmin < fmax))
    throw InputError("plot: fmin_hz = " + std::to_string(fmin) + " must be below the highest frequency " +
                     std::to_string(fmax) + " Hz");
  SigmaMaxPlot r;
  r.frequency_hz = logspace(fmin, dt > 0.0 ? fmax * (1 - 1e-9) : fmax, options.frequencies);
  const Eigen::VectorXd omega = 2 * M_PI * r.frequency_hz;
  std::vector<Series> ss;
  bool any_ref = false;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::size_t j = idx[k];
    const std::string label = pointLabel(s, content.channels, j);
    const std::string colour =
        report::sequentialColor(idx.size() > 1 ? 0.85 * double(k) / double(idx.size() - 1) : 0.0);
    r.points.push_back(s.points[j].id);
    r.model_sigma.push_back(localSigmaMax(m.points[j], dt, omega));
    Series a;
    a.label = label + " model";
    a.color = colour;
    a.x.assign(r.frequency_hz.data(), r.frequency_hz.data() + r.frequency_hz.size());
    a.y.assign(r.model_sigma.back().data(), r.model_sigma.back().data() + r.model_sigma.back().size());
    ss.push_back(a);
    // The data's model at the same parameter values.
    const Eigen::VectorXd& rho = s.points[j].rho;
    const ReferenceModel* ref = nullptr;
    for (const auto& rm : references)
      if (rm.rho.size() == rho.size() && (rm.rho - rho).norm() <= 1e-9 * std::max(1.0, rho.norm())) ref = &rm;
    Eigen::VectorXd rs;
    if (ref) {
      try {
        const StateSpace g = fromLinearModel(ref->model, dt, "data model " + ref->id);
        const FrequencyResponse fr(g);
        rs.resize(omega.size());
        for (Eigen::Index q = 0; q < omega.size(); ++q) rs(q) = fr.sigmaMax(omega(q));
      } catch (const InputError& e) {
        r.warnings.push_back(
            {"reference_not_evaluated",
             "point " + s.points[j].id + ": the data's linear model is not plotted: " + e.what()});
        rs.resize(0);
      }
    } else if (!references.empty()) {
      r.warnings.push_back(
          {"no_reference", "point " + s.points[j].id + " (" + label +
                               "): the data set has no linear model at these parameter values"});
    }
    if (rs.size() > 0) {
      any_ref = true;
      Series b;
      b.label = label + " data";
      b.color = colour;
      b.dashed = true;
      b.x = a.x;
      b.y.assign(rs.data(), rs.data() + rs.size());
      ss.push_back(b);
    }
    r.reference_sigma.push_back(rs);
  }
  PlotOptions o;
  o.title = "σ_max of the local models (" + m.method + "), n_z = " + std::to_string(s.order);
  o.xlabel = "frequency (Hz)";
  o.ylabel = "σ_max(G)";
  o.log_x = o.log_y = true;
  o.width = 900;
  o.height = 420;
  std::string cap = "Largest singular value of the transfer matrix of the local model";
  cap += dt > 0.0 ? " G(e^{jωΔt}) up to the Nyquist frequency" : " G(jω)";
  cap += any_ref ? " (solid) and of the data set's exact linear model at the same point (dashed)."
                 : (references.empty() ? "; `--data DATASET.h5` with linear models adds the exact ones."
                                       : "; the data set has no usable linear model at these points.");
  r.figure = {name, cap, report::linePlot(ss, o)};
  return r;
}

report::Report modelPlotReport(const std::string& file, const ModelFileContent& content,
                               const std::vector<ReferenceModel>& references, const ModelPlotOptions& options,
                               Warnings* warnings) {
  options.validate();
  const ModelSummary s = summarizeModel(content);
  if (s.points.empty())
    throw InputError("'" + file +
                     "' holds no local state-space models (an aDMDc/DMDc bank): nothing to plot");
  report::Report rep("snaprom model plots — " + file);
  std::ostringstream os;
  os << "Method " << s.method << ", n_z = " << s.order << ", " << s.points.size() << " grid points of "
     << parameterLabel(s, content.channels) << ", Δt = " << s.dt << " s.";
  rep.paragraph(os.str());
  std::vector<std::string> ch;
  auto list = [](const std::vector<std::string>& n, const std::vector<std::string>& u, Eigen::Index k,
                 const char* fallback) {
    std::string t;
    for (Eigen::Index i = 0; i < k; ++i) {
      const std::size_t ii = static_cast<std::size_t>(i);
      std::string nm = ModelChannels::at(n, ii);
      if (nm.empty()) nm = fallback + std::to_string(i);
      const std::string un = ModelChannels::at(u, ii);
      t += (i ? ", " : "") + nm + (un.empty() ? "" : " (" + un + ")");
    }
    return t;
  };
  ch.push_back("inputs: " + list(content.channels.inputs, content.channels.input_units, s.nu, "u"));
  ch.push_back("outputs: " + list(content.channels.outputs, content.channels.output_units, s.ny, "y"));
  rep.bullets(ch);
  report::Table t;
  t.name = "points";
  t.caption = "Grid points: stability of the local models";
  t.header = {"point", parameterLabel(s, content.channels),
              s.dt > 0.0 ? "spectral radius" : "spectral abscissa", "stable", "HSVs stored"};
  for (const auto& p : s.points)
    t.rows.push_back({p.id, p.rho.size() ? report::formatNumber(p.rho(0), 5) : "",
                      report::formatNumber(p.stability, 6), p.stable ? "yes" : "NO",
                      std::to_string(p.hsv.size())});
  rep.table(t);
  rep.heading("Poles");
  rep.figure(poleMapFigure(s, content.channels, "poles"));
  report::Figure h;
  rep.heading("Hankel singular values");
  if (hsvFigure(s, content.channels, "hsv", &h))
    rep.figure(h);
  else
    rep.paragraph("The model file stores no Hankel singular values (the fit did not compute them).");
  rep.heading("Frequency response");
  SigmaMaxPlot sp = sigmaMaxPlot(content, references, options, "sigma_max");
  rep.figure(sp.figure);
  Warnings all = s.warnings;
  all.insert(all.end(), sp.warnings.begin(), sp.warnings.end());
  if (!all.empty()) {
    rep.heading("Warnings");
    std::vector<std::string> w;
    for (const auto& x : all) w.push_back(x.message);
    rep.bullets(w);
  }
  if (warnings) *warnings = sp.warnings;
  return rep;
}

}  // namespace snaprom
