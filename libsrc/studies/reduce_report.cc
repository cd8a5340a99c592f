#include "studies/reduce_report.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "core/error.h"
#include "mor/reduction_check.h"
#include "report/report_writer.h"
#include "report/svg_plot.h"

namespace snaprom {
namespace {

using report::formatNumber;
using report::PlotOptions;
using report::Series;

// Continuous-time equivalent s of a pole: λ itself, or ln(z)/dt in discrete time (−∞ for z = 0).
std::complex<double> sPlane(std::complex<double> l, double dt) {
  if (dt == 0.0) return l;
  if (std::abs(l) == 0.0) return {-INFINITY, 0.0};
  return std::log(l) / dt;
}

Series scatter(const std::string& label, const std::string& color, double radius) {
  Series s;
  s.label = label;
  s.color = color;
  s.markers = true;
  s.line = false;
  s.marker_radius = radius;
  return s;
}

std::string num(double v) {
  return formatNumber(v, 4);
}

}  // namespace

void ReduceReportOptions::validate() const {
  auto plain = [](double v) {  // the value as the user typed it (6 significant digits)
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (!(wmin > 0) || !std::isfinite(wmin))
    throw OptionError("wmin", plain(wmin), "must be a finite frequency > 0 rad/s");
  if (!(wmax > wmin) || !std::isfinite(wmax))
    throw OptionError("wmax", plain(wmax), "must be finite and above wmin = " + plain(wmin) + " rad/s");
  if (frequencies < 1) throw OptionError("frequencies", std::to_string(frequencies), "must be ≥ 1");
}

nlohmann::json ReduceReportResult::toJson() const {
  nlohmann::json j = {{"max_nu_gap_grid", max_nu_gap_grid},
                      {"unstable_reduced_points", unstable_reduced_points},
                      {"report", report.string()}};
  if (max_nu_gap_mid) j["max_nu_gap_mid"] = *max_nu_gap_mid;
  if (max_entry_jump) j["max_entry_jump"] = *max_entry_jump;
  if (rate_stability_status) j["rate_stability_status"] = *rate_stability_status;
  return j;
}

ReduceReportResult writeReduceReport(const ReduceReportInput& in, const ReduceReportOptions& options,
                                     const std::filesystem::path& dir, const Progress& progress) {
  options.validate();
  namespace fs = std::filesystem;
  const std::size_t ng = in.full.size();
  if (ng == 0 || in.model.points.size() != ng || in.ids.size() != ng ||
      in.grid.size() != static_cast<Eigen::Index>(ng))
    throw InputError("reduce report: " + std::to_string(ng) + " full models, " +
                     std::to_string(in.model.points.size()) + " reduced models, " +
                     std::to_string(in.ids.size()) + " ids and " + std::to_string(in.grid.size()) +
                     " grid points must agree");
  const double dt = in.full[0].dt;
  const double wmax = dt > 0 ? std::min(options.wmax, M_PI / dt) : options.wmax;
  if (!(options.wmin > 0 && wmax > options.wmin))
    throw OptionError("wmin", std::to_string(options.wmin),
                      "need 0 < wmin < wmax = " + std::to_string(wmax) + (dt > 0 ? " (capped at π/dt)" : ""));
  const Eigen::VectorXd w = logspace(options.wmin, wmax, options.frequencies);
  const ReductionCheck chk = checkReduction(in.full, in.grid, in.model, w, progress,
                                            in.poles_full.empty() ? nullptr : &in.poles_full);
  const bool oneD = in.grid.dimension() == 1;
  auto rho = [&](std::size_t k) { return oneD ? in.grid.value(static_cast<Eigen::Index>(k)) : double(k); };
  const std::string rhoName = oneD ? in.grid.parameterNames().at(0) : "grid point index";
  // Markers at the first and last grid point stay inside the plot area.
  auto padX = [&](PlotOptions& o) {
    double lo = rho(0), hi = rho(0);
    for (std::size_t k = 0; k < ng; ++k) lo = std::min(lo, rho(k)), hi = std::max(hi, rho(k));
    const double pad = hi > lo ? 0.04 * (hi - lo) : 1.0;
    o.xmin = lo - pad;
    o.xmax = hi + pad;
  };

  fs::create_directories(dir);
  // Raw data (all poles, every frequency): unchanged file formats.
  {
    std::ostringstream poles, nug, bodes;
    poles << "point,rho,model,re,im\n";
    for (std::size_t k = 0; k < ng; ++k) {
      for (Eigen::Index i = 0; i < chk.poles_full[k].size(); ++i)
        poles << in.ids[k] << "," << rho(k) << ",full," << chk.poles_full[k](i).real() << ","
              << chk.poles_full[k](i).imag() << "\n";
      for (Eigen::Index i = 0; i < chk.poles_reduced[k].size(); ++i)
        poles << in.ids[k] << "," << rho(k) << ",reduced," << chk.poles_reduced[k](i).real() << ","
              << chk.poles_reduced[k](i).imag() << "\n";
    }
    nug << "omega";
    for (const auto& id : in.ids) nug << ",grid_" << id;
    for (Eigen::Index k = 0; k < chk.nu_gap_mid.cols(); ++k)
      nug << ",mid_" << in.ids[k] << "_" << in.ids[k + 1];
    nug << "\n";
    for (Eigen::Index q = 0; q < w.size(); ++q) {
      nug << w(q);
      for (Eigen::Index k = 0; k < chk.nu_gap_grid.cols(); ++k) nug << "," << chk.nu_gap_grid(q, k);
      for (Eigen::Index k = 0; k < chk.nu_gap_mid.cols(); ++k) nug << "," << chk.nu_gap_mid(q, k);
      nug << "\n";
    }
    bodes << "omega";
    for (const auto& id : in.ids) bodes << ",full_" << id << ",reduced_" << id;
    bodes << "\n";
    // The responses of the ν-gap check, evaluated once.
    for (Eigen::Index q = 0; q < w.size(); ++q) {
      bodes << w(q);
      const std::size_t qq = static_cast<std::size_t>(q);
      for (std::size_t k = 0; k < ng; ++k)
        bodes << "," << sigmaMax(chk.response_full[k][qq]) << "," << sigmaMax(chk.response_reduced[k][qq]);
      bodes << "\n";
    }
    report::writeFileAtomic(dir / "poles.csv", poles.str());
    report::writeFileAtomic(dir / "nu_gap.csv", nug.str());
    report::writeFileAtomic(dir / "bode_sigma_max.csv", bodes.str());
  }

  report::Report rep("snaprom reduce — " + in.method + " — " + in.dataset);
  rep.paragraph("Model-based reduction of the gridded linear models of **" + in.dataset + "** (" +
                (dt == 0.0 ? std::string("continuous time") : "discrete time, dt = " + num(dt) + " s") +
                "): n_x = " + std::to_string(in.full[0].nx()) + " → n_z = " + std::to_string(in.model.nz()) +
                " at " + std::to_string(ng) + " grid points. Frequencies " + num(options.wmin) + " … " +
                num(wmax) + " rad/s" +
                (dt > 0 && options.wmax > wmax ? " (capped at the Nyquist frequency π/dt)" : "") + ", " +
                std::to_string(w.size()) + " points, logarithmic.");
  {
    std::vector<std::string> lines;
    std::istringstream ss(in.summary);
    for (std::string l; std::getline(ss, l);)
      if (!l.empty()) lines.push_back(l);
    rep.heading("Method summary");
    rep.bullets(lines);
  }

  // Per-point table.
  double worstGrid = 0, worstMid = 0;
  Eigen::Index unstableReduced = 0;
  auto stabilityFigure = [&](const Eigen::VectorXcd& p) {
    double m = -INFINITY;
    for (Eigen::Index i = 0; i < p.size(); ++i) m = std::max(m, dt == 0 ? p(i).real() : std::abs(p(i)));
    return m;
  };
  const std::string stabName = dt == 0 ? "max Re λ" : "max |λ|";
  {
    report::Table t;
    t.name = "points";
    t.caption =
        "Per grid point: spectral abscissa (continuous) or radius (discrete) of the full and reduced "
        "frozen models, largest pointwise ν-gap κ over frequency and where it occurs, largest "
        "relative jump of the reduced matrix entries to the next point";
    t.header = {"point",          rhoName,     "full " + stabName, "reduced " + stabName,
                "reduced stable", "max ν-gap", "at ω [rad/s]",     "entry jump to next"};
    for (std::size_t k = 0; k < ng; ++k) {
      const double sf = stabilityFigure(chk.poles_full[k]), sr = stabilityFigure(chk.poles_reduced[k]);
      const bool stable = dt == 0 ? sr < 0 : sr < 1;
      if (!stable) ++unstableReduced;
      Eigen::Index q = 0;
      const double m = chk.nu_gap_grid.col(static_cast<Eigen::Index>(k)).maxCoeff(&q);
      worstGrid = std::max(worstGrid, m);
      t.rows.push_back({in.ids[k], num(rho(k)), num(sf), num(sr), stable ? "yes" : "no", num(m), num(w(q)),
                        k + 1 < ng ? num(chk.entry_jump(static_cast<Eigen::Index>(k))) : "–"});
    }
    rep.heading("Grid points");
    rep.table(t);
  }
  if (chk.nu_gap_mid.cols() > 0) {
    report::Table t;
    t.name = "midpoints";
    t.caption =
        "Between neighbouring grid points: full models interpolated entry-wise, reduced model by "
        "LpvModel::at; largest pointwise ν-gap over frequency";
    t.header = {"between", rhoName, "max ν-gap", "at ω [rad/s]"};
    for (Eigen::Index k = 0; k < chk.nu_gap_mid.cols(); ++k) {
      Eigen::Index q = 0;
      const double m = chk.nu_gap_mid.col(k).maxCoeff(&q);
      worstMid = std::max(worstMid, m);
      t.rows.push_back(
          {in.ids[k] + "–" + in.ids[k + 1], num(0.5 * (rho(k) + rho(k + 1))), num(m), num(w(q))});
    }
    rep.heading("Midpoints");
    rep.table(t);
  }

  // Pole map and pole migration.
  rep.heading("Poles before and after reduction");
  {
    Series full = scatter("full", "#777777", 2.2), red = scatter("reduced", "#D55E00", 3.0);
    std::size_t hidden = 0;
    for (std::size_t k = 0; k < ng; ++k) {
      for (int which = 0; which < 2; ++which) {
        const Eigen::VectorXcd& p = which == 0 ? chk.poles_full[k] : chk.poles_reduced[k];
        Series& s = which == 0 ? full : red;
        for (Eigen::Index i = 0; i < p.size(); ++i) {
          if (dt == 0 && std::abs(p(i)) > wmax) {
            ++hidden;
            continue;
          }
          s.x.push_back(p(i).real());
          s.y.push_back(p(i).imag());
        }
      }
    }
    std::vector<Series> ss;
    if (dt > 0) {
      Series circle;
      circle.label = "|z| = 1";
      circle.color = "#333333";
      circle.dashed = true;
      for (int i = 0; i <= 360; ++i) {
        circle.x.push_back(std::cos(i * M_PI / 180));
        circle.y.push_back(std::sin(i * M_PI / 180));
      }
      ss.push_back(circle);
    }
    ss.push_back(full);
    ss.push_back(red);
    PlotOptions o;
    o.title = dt == 0 ? "Poles in the s-plane, all grid points" : "Poles in the z-plane, all grid points";
    o.xlabel = dt == 0 ? "Re λ [rad/s]" : "Re z";
    o.ylabel = dt == 0 ? "Im λ [rad/s]" : "Im z";
    o.width = 760;
    o.height = 560;
    o.equal_aspect = true;
    rep.figure(
        {"poles",
         "Frozen-point poles of the full (grey) and reduced (orange) models at all " + std::to_string(ng) +
             " grid points" +
             (hidden ? " (" + std::to_string(hidden) + " poles with |λ| > " + num(wmax) + " rad/s not shown)"
                     : ""),
         report::linePlot(ss, o)});
  }
  {
    Series fw = scatter("full", "#777777", 2.2), rw = scatter("reduced", "#D55E00", 3.0);
    Series fz = fw, rz = rw;
    for (std::size_t k = 0; k < ng; ++k)
      for (int which = 0; which < 2; ++which) {
        const Eigen::VectorXcd& p = which == 0 ? chk.poles_full[k] : chk.poles_reduced[k];
        for (Eigen::Index i = 0; i < p.size(); ++i) {
          const std::complex<double> s = sPlane(p(i), dt);
          const double wn = std::abs(s);
          if (!std::isfinite(wn) || wn < options.wmin || wn > wmax || p(i).imag() < 0) continue;
          (which == 0 ? fw : rw).x.push_back(rho(k));
          (which == 0 ? fw : rw).y.push_back(wn);
          (which == 0 ? fz : rz).x.push_back(rho(k));
          (which == 0 ? fz : rz).y.push_back(-s.real() / wn);
        }
      }
    PlotOptions o;
    o.xlabel = rhoName;
    padX(o);
    o.title = "Pole migration: natural frequency";
    o.ylabel = "ω_n [rad/s]";
    o.log_y = true;
    rep.figure(
        {"pole_migration_frequency",
         "Natural frequency |s| of the poles (upper half plane; discrete: s = ln z / dt) over the grid, "
         "full (grey) and reduced (orange), " +
             num(options.wmin) + " ≤ ω_n ≤ " + num(wmax) + " rad/s",
         report::linePlot({fw, rw}, o)});
    o.title = "Pole migration: damping ratio";
    o.ylabel = "ζ = −Re s / |s|";
    o.log_y = false;
    rep.figure({"pole_migration_damping", "Damping ratio of the same poles over the grid",
                report::linePlot({fz, rz}, o)});
  }

  // ν-gap.
  rep.heading("ν-gap between full and reduced models");
  auto nuGapFigure = [&](const Eigen::MatrixXd& K, bool mid, const std::string& name) {
    std::vector<Series> ss;
    for (Eigen::Index k = 0; k < K.cols(); ++k) {
      Series s;
      s.label = mid ? in.ids[k] + "–" + in.ids[k + 1] : in.ids[k];
      s.dashed = mid;
      s.x.assign(w.data(), w.data() + w.size());
      s.y.assign(K.col(k).data(), K.col(k).data() + K.rows());
      ss.push_back(std::move(s));
    }
    PlotOptions o;
    o.title = mid ? "Pointwise ν-gap at the midpoints" : "Pointwise ν-gap at the grid points";
    o.xlabel = "ω [rad/s]";
    o.ylabel = "κ(G(jω), G_r(jω))";
    o.log_x = true;
    o.legend = K.cols() <= 12;
    o.height = 420;
    o.ymin = 0;
    rep.figure({name,
                std::string("Chordal distance κ (seed 000 eq. 33) over frequency ") +
                    (mid ? "at the midpoints between neighbouring grid points (full models interpolated "
                           "entry-wise)"
                         : "at the grid points") +
                    (o.legend ? "" : "; one line per point, colours cycle"),
                report::linePlot(ss, o)});
  };
  nuGapFigure(chk.nu_gap_grid, false, "nu_gap_frequency_grid");
  if (chk.nu_gap_mid.cols() > 0) nuGapFigure(chk.nu_gap_mid, true, "nu_gap_frequency_mid");
  {
    Series g, m;
    g.label = "grid points";
    g.markers = true;
    m.label = "midpoints";
    m.markers = true;
    m.dashed = true;
    for (std::size_t k = 0; k < ng; ++k) {
      g.x.push_back(rho(k));
      g.y.push_back(chk.max_nu_gap_grid(static_cast<Eigen::Index>(k)));
    }
    for (Eigen::Index k = 0; k < chk.max_nu_gap_mid.size(); ++k) {
      m.x.push_back(0.5 * (rho(k) + rho(k + 1)));
      m.y.push_back(chk.max_nu_gap_mid(k));
    }
    PlotOptions o;
    o.title = "Largest ν-gap over the grid";
    o.xlabel = rhoName;
    padX(o);
    o.ylabel = "max over ω of κ";
    o.ymin = 0;
    rep.figure({"nu_gap_grid", "Largest pointwise ν-gap over frequency, at the grid points and the midpoints",
                report::linePlot({g, m}, o)});
  }

  // Bode (σ_max) at chosen points.
  std::vector<std::size_t> chosen;
  if (options.bode_points.empty()) {
    chosen = {0, ng / 2, ng - 1};
    chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  } else {
    for (const auto& id : options.bode_points) {
      const auto it = std::find(in.ids.begin(), in.ids.end(), id);
      if (it == in.ids.end())
        throw OptionError("bode-points", id, "not a (kept) grid point id of " + in.dataset);
      chosen.push_back(static_cast<std::size_t>(it - in.ids.begin()));
    }
  }
  rep.heading("Frequency response at chosen points");
  for (std::size_t k : chosen) {
    Series a, b, e;
    a.label = "full";
    b.label = "reduced";
    b.dashed = true;
    e.label = "σ_max(G − G_r)";
    e.color = "#009E73";
    for (Eigen::Index q = 0; q < w.size(); ++q) {
      const Eigen::MatrixXcd& gf = chk.response_full[k][static_cast<std::size_t>(q)];
      const Eigen::MatrixXcd& gr = chk.response_reduced[k][static_cast<std::size_t>(q)];
      for (Series* s : {&a, &b, &e}) s->x.push_back(w(q));
      a.y.push_back(sigmaMax(gf));
      b.y.push_back(sigmaMax(gr));
      e.y.push_back(Eigen::JacobiSVD<Eigen::MatrixXcd>(gf - gr).singularValues()(0));
    }
    PlotOptions o;
    o.title = "σ_max at " + in.ids[k] + " (" + rhoName + " = " + num(rho(k)) + ")";
    o.xlabel = "ω [rad/s]";
    o.ylabel = "σ_max";
    o.log_x = true;
    o.log_y = true;
    rep.figure({"bode_" + in.ids[k],
                "Largest singular value of the full and reduced frequency responses and of their "
                "difference at " +
                    in.ids[k],
                report::linePlot({a, b, e}, o)});
  }
  if (in.stability) {
    const RateStabilityResult& st = *in.stability;
    rep.heading("Rate-bounded stability of the reduced model");
    std::string rates;
    for (Eigen::Index i = 0; i < st.rate.size(); ++i) rates += (i ? ", " : "") + num(st.rate(i));
    std::string basis;
    for (const auto& b : st.basis_names) basis += (basis.empty() ? "" : ", ") + b;
    rep.paragraph(
        "A-posteriori test of seed 002 Sec. III-C (the LMI after eq. (27), its ref. [27]): a "
        "parameter-dependent "
        "Lyapunov function xᵀP(ρ)x with P(ρ) = Σ f_j(ρ) P_j, f_j ∈ {" +
        basis + "}, " +
        (st.continuous ? std::string("A_kᵀP + PA_k ± Σ ν_i ∂P/∂ρ_i ≺ 0")
                       : std::string("A_kᵀP(ρ_k + Δ)A_k − P(ρ_k) ≺ 0, |Δ_i| ≤ ν_i dt")) +
        " and P ≻ 0 at every grid point, rate bounds |dρ/dt| ≤ [" + rates + "] per second, solved by CSDP (" +
        std::to_string(st.variables) + " variables, " + std::to_string(st.blocks) + " LMI blocks)" +
        (st.exact_in_rate ? "" : "; the discrete steps Δ are sampled, not exact") + ". Result: **" +
        toString(st.status) + "** — " + st.message + ".");
    report::Table t;
    t.name = "rate_stability";
    t.caption = "Certificate figures (re-checked by eigenvalues after the SDP)";
    t.header = {"quantity", "value"};
    t.rows.push_back({"status", toString(st.status)});
    t.rows.push_back({"SDP optimum t* (scaled; < 0: no certificate)", num(st.solver_objective)});
    t.rows.push_back({"min λ(P(ρ_k))", num(st.min_eig_P)});
    t.rows.push_back({"max λ(L) over grid and rate vertices", num(st.max_eig_L)});
    t.rows.push_back(
        {std::string("decay margin ") + (st.continuous ? "[1/s]" : "[per step]"), num(st.margin)});
    if (st.midpoints_checked) t.rows.push_back({"max λ(L) at the midpoints", num(st.midpoint_max_eig_L)});
    t.rows.push_back({"csdp exit code", std::to_string(st.solver_code)});
    rep.table(t);
  }
  {
    report::Table t;
    t.name = "checks";
    t.caption = "What each check of this report implements";
    t.header = {"check", "source"};
    t.rows.push_back(
        {"frozen-point poles, spectral abscissa/radius",
         "seed 002 Sec. III-C eqs. (26)–(27): stable frozen reduced models for Lyapunov Gramians "
         "(not guaranteed with weighted or empirical Gramians, eqs. (7)–(8))"});
    t.rows.push_back({"pointwise ν-gap κ(G(jω), G_r(jω)) at grid points", "seed 000 eq. (33)"});
    t.rows.push_back(
        {"ν-gap at the midpoints (entry-wise interpolation)",
         "seed 002 Sec. III-D (the gridded reduced model \"can be interpolated\") with seed 000 eq. (33)"});
    t.rows.push_back(
        {"entry jump to the next point", "no paper equation: smoothness of the interpolated matrices"});
    t.rows.push_back(
        {"σ_max Bode of G, G_r and G − G_r", "seed 002 Sec. IV (Fig. 2, frozen Bode comparison)"});
    if (in.stability)
      t.rows.push_back({"rate-bounded stability certificate",
                        "seed 002 Sec. III-C (LMI with ∂X/∂ρ_i ρ̇_i after eq. (27), refs. [1], [27])"});
    if (in.method == "oblique") {
      t.rows.push_back({"basis V, test spaces W_k, W_kᵀV = I",
                        "seed 002 Prop. 3 eq. (23), Prop. 2 eq. (21), Sec. III-D; HSV weighting eq. (25)"});
      t.rows.push_back({"order rule trace(Σ₂²) < ε (relative or absolute)", "seed 002 Sec. III-D"});
      t.rows.push_back(
          {"Gramians", "seed 002 eq. (4) (Lyapunov), eq. (8) (Butterworth weights) or eq. (7) (empirical)"});
    } else if (in.method == "modal") {
      t.rows.push_back({"mode matching metric and tolerance", "seed 000 eqs. (23)–(24)"});
      t.rows.push_back({"reduced model V_r, W_r; residualization", "seed 000 eqs. (29)–(31); eq. (32)"});
      if (in.refined_grid)
        t.rows.push_back({"grid refined where neighbouring points do not match", "seed 000 Sec. 3.4 step 2"});
      if (in.model.method == "modal_matching+balanced_matching")
        t.rows.push_back({"final balanced truncation, HSVs paired along the grid", "seed 000 Remark 3"});
      else if (in.model.method == "modal_matching+balanced_truncation")
        t.rows.push_back({"final balanced truncation, one fixed basis", "seed 002 Prop. 3 eq. (23)"});
    } else if (in.method == "align") {
      t.rows.push_back({"σ-shifted H2/H∞ mode distances, assignment", "seed 001 eq. (7), Sec. 3"});
      t.rows.push_back({"AGSSD grid thinning", "seed 001 Algorithm 2"});
      t.rows.push_back({"composite modal cost (CMCA)", "seed 001 eqs. (16)–(22)"});
    }
    rep.heading("Checks and their sources");
    rep.table(t);
  }
  rep.paragraph(
      "Raw data: poles.csv (all frozen-point poles, full and reduced), nu_gap.csv (κ at every "
      "frequency, grid points and midpoints), bode_sigma_max.csv (σ_max of full and reduced "
      "models at every point).");
  rep.write(dir);

  ReduceReportResult res;
  res.max_nu_gap_grid = worstGrid;
  res.unstable_reduced_points = unstableReduced;
  res.report = dir / "report.html";
  if (chk.nu_gap_mid.cols() > 0) res.max_nu_gap_mid = worstMid;
  if (chk.entry_jump.size() > 0) res.max_entry_jump = chk.entry_jump.maxCoeff();
  if (in.stability) res.rate_stability_status = toString(in.stability->status);
  return res;
}

}  // namespace snaprom
