// `snaprom reduce`: model-based reduction of a gridded LPV model (docs/design.md §10) read from the dataset's
// points/*/model/ groups (continuous time when the dataset's dt = 0):
//   --method oblique  parameter-varying oblique projection (seed 002), optional Butterworth weights;
//   --method modal    oblique-projection modal matching (seed 000), band / list selection, optional
//                     residualization and balanced truncation afterwards (--order);
//   --method align    modal alignment (seed 001), AGSSD grid thinning (--delta), CMCA mode selection
//                     (--modes N).
// Writes the model file and, with --report DIR, the report of studies/reduce_report.h (pole maps and
// migration, ν-gap over frequency and grid, Bode at chosen points; md + html + csv + svg).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "command.h"
#include "core/error.h"
#include "core/memory_budget.h"
#include "gramian/dataset_gramians.h"
#include "io/atomic_file.h"
#include "io/dataset_file.h"
#include "io/snapshot_conventions.h"
#include "lpv/model_file.h"
#include "mor/agssd.h"
#include "mor/balanced_matching.h"
#include "mor/cmca.h"
#include "mor/modal_alignment.h"
#include "mor/modal_matching.h"
#include "mor/norms.h"
#include "mor/oblique_projection.h"
#include "mor/rate_stability.h"
#include "rom/rom_common.h"
#include "solvers/dataset_generator.h"
#include "stage_progress.h"
#include "studies/error_metrics.h"
#include "studies/reduce_report.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string method, input, output, report, band, keep, input_filter, output_filter, bode_points,
      distance = "h2";
  int order = 0, modes = 0;
  double epsilon = 1e-6, tol = 0.1, delta = 0.0, sigma = -1.0, wmin = 0.01, wmax = 1000.0;
  bool no_hsv_weighting = false, residualize = false;
  // Seed 002 eq. (7): empirical Gramian factors; absolute order rule; Sec. III-C rate-bounded test.
  std::string gramian = "lyapunov", stability_rate;
  // Seed 001 eqs. (16)–(18): CMCA disturbance channels (columns of B) and intensity; Table 2 variant.
  std::string disturbance_inputs, intensity;
  bool cmca_omit_unstable = false;
  std::string reference_point;  // seed 000 eq. (31): point id of V_0
  double h2_band = 0.0;         // AGSSD: band-limited H2 distances including D
  bool epsilon_absolute = false;
  int stability_degree = 1;
  double stability_max_condition = 1e6;
  // Seed 000 Remark 3 (HSV pairing of the final balanced truncation); Sec. 3.4 step 2 (refinement).
  bool hsv_pairing = false;
  int refine_grid = 0;
};

std::vector<double> parseList(const std::string& s, const std::string& field) {
  std::vector<double> v;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(t, &used));
      if (used != t.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::logic_error&) {
      throw OptionError(field, s, "expected comma-separated numbers");
    }
  }
  if (v.empty()) throw OptionError(field, s, "expected comma-separated numbers");
  return v;
}

// Seed 002 eq. (7): the dataset's Gramian factors (impulse/adjoint or initial-state runs, an
// identified model, or the stored operators: gramian/dataset_gramians.h, the factors `fit --method
// bmd` uses) as the input of the oblique projection.
ObliqueGramianFactors datasetFactors(const std::string& file, const std::string& source, Context& ctx,
                                     nlohmann::json& info) {
  ReadOptions ro;
  ro.sweeps = false;
  const Dataset ds = readDataset(file, ro);
  const RomData data = RomData::fromDataset(ds, snapshotOptionsFromAttributes(ds), RunRole::training);
  DatasetGramianOptions go;
  go.source = gramianSourceFromString(source);
  const DatasetGramians g = gramiansForDataset(ds, data.points, go);
  ctx.info("gramians: " + std::string(toString(g.used)) + " (" + g.reason + ")");
  for (const auto& w : g.warnings) ctx.warn(w.message);
  info["gramian"] = toString(g.used);
  info["gramian_reason"] = g.reason;
  ObliqueGramianFactors f;
  for (const auto& p : g.points) {
    f.Lc.push_back(p.Lc);
    f.Lo.push_back(p.Lo);
  }
  return f;
}

std::pair<double, double> parsePair(const std::string& s, const std::string& field) {
  const auto c = s.find(':');
  try {
    if (c == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t na = 0, nb = 0;
    const std::string sa = s.substr(0, c), sb = s.substr(c + 1);
    const double x = std::stod(sa, &na), y = std::stod(sb, &nb);
    if (na != sa.size() || nb != sb.size()) throw std::invalid_argument("trailing characters");
    return {x, y};
  } catch (const std::logic_error&) {
    throw OptionError(field, s, "expected A:B (two numbers)");
  }
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("--method", a->method, "oblique, modal or align")
      ->check(CLI::IsMember({"oblique", "modal", "align"}));
  sub.add_option(
         "--order", a->order,
         "oblique: n_z (0 = from --epsilon); modal: balanced truncation to n_z after matching (0 = none)")
      ->check(kNonNegative);
  sub.add_option("--epsilon", a->epsilon, "oblique: trace(Σ₂²) < ε·trace(Σ²) when --order 0");
  sub.add_flag(
      "--epsilon-absolute", a->epsilon_absolute,
      "oblique: the absolute rule trace(Σ₂²) < ε of seed 002 Sec. III-D instead of the relative one");
  sub.add_option(
         "--gramian", a->gramian,
         "oblique: Gramian factors: lyapunov (exact, default), or the dataset's as in fit --method bmd "
         "(seed 002 eq. 7): runs (impulse/adjoint or initial-state runs), identified, model, automatic")
      ->check(CLI::IsMember({"lyapunov", "runs", "identified", "model", "automatic"}));
  sub.add_option("--stability-rate", a->stability_rate,
                 "a-posteriori stability test of the reduced model with |dρ_i/dt| ≤ NU_i per second "
                 "(seed 002 Sec. III-C; parameter-dependent Lyapunov LMIs solved by CSDP): NU or NU1,NU2,…");
  sub.add_option("--stability-degree", a->stability_degree,
                 "stability test: polynomial degree of P(ρ) (0 = quadratic stability, 1 = P0 + ρ P1)")
      ->check(CLI::Range(0, 4));
  sub.add_option("--stability-max-condition", a->stability_max_condition,
                 "stability test: bound κ of the normalisation I ⪯ P(ρ) ⪯ κ I");
  sub.add_flag("--no-hsv-weighting", a->no_hsv_weighting,
               "oblique: do not weight the bases by HSVs (eq. 25)");
  sub.add_option("--input-filter", a->input_filter, "oblique: Butterworth input weight ORDER:CUTOFF_RAD_S");
  sub.add_option("--output-filter", a->output_filter,
                 "oblique: Butterworth output weight ORDER:CUTOFF_RAD_S");
  sub.add_option("--band", a->band, "modal: kept natural-frequency band LO:HI in rad/s");
  sub.add_option("--keep", a->keep, "modal: kept subset indices, comma separated (overrides --band)");
  sub.add_option("--tol", a->tol, "modal: matching tolerance of seed 000 eq. (24)");
  sub.add_option(
      "--reference-point", a->reference_point,
      "modal: point id whose Π_r defines V_0 (seed 000 eq. 31, Remark 1; default: the middle point)");
  sub.add_flag("--residualize", a->residualize, "modal: residualize the truncated subsets (eq. 32)");
  sub.add_flag("--hsv-pairing", a->hsv_pairing,
               "modal with --order: pointwise balanced truncation whose Hankel singular values are paired "
               "along the grid by the matching metric (seed 000 Remark 3) instead of one fixed basis");
  sub.add_option("--refine-grid", a->refine_grid,
                 "modal: up to N rounds of midpoints where the metric says neighbouring points do not match "
                 "(seed 000 Sec. 3.4 step 2); the new points' models come from the built-in plant that "
                 "generated the data set")
      ->check(CLI::Range(0, 10));
  sub.add_option("--delta", a->delta, "align: AGSSD error bound δ (0 = keep every grid point)")
      ->check(kNonNegative);
  sub.add_option("--modes", a->modes, "align: keep the N modes of largest composite modal cost (0 = all)")
      ->check(kNonNegative);
  sub.add_option("--distance", a->distance, "align: h2 or hinf (σ-shifted)")
      ->check(CLI::IsMember({"h2", "hinf"}));
  sub.add_option(
         "--h2-band", a->h2_band,
         "align: AGSSD H2 distances over |ω| ≤ W rad/s including D (finite when D varies over the grid; "
         "0 = full-band H2 of the strictly proper parts)")
      ->check(kNonNegative);
  sub.add_option("--sigma", a->sigma, "align: σ of the shifted norms (negative = automatic)");
  sub.add_option("--disturbance-inputs", a->disturbance_inputs,
                 "align: CMCA disturbance input 𝒟 of seed 001 eq. (16) = these columns of B (0-based, comma "
                 "separated; default: all inputs)");
  sub.add_option(
      "--intensity", a->intensity,
      "align: CMCA disturbance intensity W of eq. (18): one value (W = w I) or one per disturbance "
      "channel (diagonal), all > 0");
  sub.add_flag("--cmca-omit-unstable", a->cmca_omit_unstable,
               "align: unshifted CMCA costs with the unstable/marginal modes omitted (seed 001 Table 2; they "
               "are retained)");
  sub.add_option("--report", a->report,
                 "report folder: report.md/.html, tables (CSV), figures (SVG), raw poles/ν-gap/Bode CSV");
  sub.add_option("--bode-points", a->bode_points,
                 "report: point ids for the Bode plots, comma separated (default: first, middle, last)");
  sub.add_option("--wmin", a->wmin, "report: lowest frequency [rad/s]");
  sub.add_option("--wmax", a->wmax, "report: highest frequency [rad/s]");
  sub.add_option("input", a->input, "dataset file with points/*/model groups (.h5)")->required();
  sub.add_option("-o,--output", a->output, "model file (.h5)")->required();
  return [a, &ctx]() {
    if (a->method.empty()) throw OptionError("method", "\"\"", "--method oblique|modal|align is required");
    if (a->method != "modal" && !a->reference_point.empty())
      throw OptionError("reference-point", a->reference_point, "only --method modal uses it");
    if (a->method != "modal" && (a->hsv_pairing || a->refine_grid > 0))
      throw OptionError(a->hsv_pairing ? "hsv-pairing" : "refine-grid", "given",
                        "only --method modal uses it");
    if (a->hsv_pairing && a->order <= 0)
      throw OptionError("hsv-pairing", "given", "needs --order N > 0 (the final balanced truncation)");
    if (a->method != "align" &&
        (!a->disturbance_inputs.empty() || !a->intensity.empty() || a->cmca_omit_unstable))
      throw OptionError(!a->disturbance_inputs.empty() ? "disturbance-inputs"
                        : !a->intensity.empty()        ? "intensity"
                                                       : "cmca-omit-unstable",
                        "given", "only --method align uses it");
    if (a->method != "oblique" && (a->gramian != "lyapunov" || a->epsilon_absolute))
      throw OptionError(a->gramian != "lyapunov" ? "gramian" : "epsilon-absolute",
                        a->gramian != "lyapunov" ? a->gramian : "true", "only --method oblique uses it");
    checkOutputPath(a->output, {a->input});
    if (!a->report.empty())
      checkReduceReportOptions(a->report, a->wmin, a->wmax);  // before any file is written
    ctx.info("reading " + a->input);
    // One bar over the long phases: the oblique Gramians and the report's frequency sweeps.
    std::vector<Eigen::VectorXcd> polesFull;  // oblique: the full models' eigenvalues, for the report
    StageProgress stages(ctx.progress(), "reduce",
                         std::max<std::size_t>(1, (a->method == "oblique") + !a->report.empty()));
    ReadOptions ro;
    ro.sweeps = false;
    ro.states = false;
    const Dataset ds = readDataset(a->input, ro);
    std::vector<StateSpace> full;
    std::vector<std::string> ids;
    for (const auto& p : ds.points) {
      if (!p.model)
        throw FileError(a->input, "points/" + p.id + "/model",
                        "missing: reduce needs A, B, C, D at every point");
      full.push_back(fromLinearModel(*p.model, ds.dt, a->input + ": points/" + p.id + "/model"));
      ids.push_back(p.id);
    }
    if (full.empty()) throw FileError(a->input, "points", "no grid points");
    if (!a->report.empty()) checkListedIds("bode-points", a->bode_points, ids, a->input);
    checkOrdersWithinStates({a->order}, static_cast<long>(full[0].nx()), a->input, "order");
    const Grid grid = ds.grid();
    nlohmann::json info = {{"method", a->method},
                           {"dataset", a->input},
                           {"n_x", full[0].nx()},
                           {"n_g", full.size()},
                           {"dt", ds.dt}};
    LpvModel model;
    std::string summary;
    std::vector<StateSpace> fullUsed = full;
    Grid gridUsed = grid;
    if (a->method == "oblique") {
      ObliqueProjectionOptions o;
      o.order = a->order;
      o.epsilon = a->epsilon;
      o.hsv_weighting = !a->no_hsv_weighting;
      o.relative_epsilon = !a->epsilon_absolute;
      if (!a->input_filter.empty()) {
        const auto [n, w] = parsePair(a->input_filter, "input-filter");
        o.input_filter_order = integerOption("input-filter", a->input_filter, n);
        o.input_filter_cutoff = w;
      }
      if (!a->output_filter.empty()) {
        const auto [n, w] = parsePair(a->output_filter, "output-filter");
        o.output_filter_order = integerOption("output-filter", a->output_filter, n);
        o.output_filter_cutoff = w;
      }
      ObliqueGramianFactors given;
      if (a->gramian != "lyapunov") {
        if (o.input_filter_order > 0 || o.output_filter_order > 0)
          throw OptionError(
              "gramian", a->gramian,
              "the Butterworth weights (eq. 8) need the Lyapunov Gramians (--gramian lyapunov)");
        given = datasetFactors(a->input, a->gramian, ctx, info);
      } else {
        info["gramian"] = "lyapunov";
      }
      const ObliqueProjectionResult r = obliqueProjection(
          full, grid, o, a->gramian != "lyapunov" ? &given : nullptr, stages.stage("Gramians"));
      stages.next();
      for (const auto& w : r.warnings) ctx.warn(w.message);
      model = r.reduced;
      summary = r.summary();
      for (const auto& p : r.points) polesFull.push_back(p.poles_full);
      info["order"] = r.order;
      info["n_unstable_kept"] = r.n_unstable;
      info["order_reason"] = r.order_reason;
    } else if (a->method == "modal") {
      ModalMatchingOptions o;
      o.tol = a->tol;
      o.residualize = a->residualize;
      if (!a->reference_point.empty()) {
        const auto it = std::find(ids.begin(), ids.end(), a->reference_point);
        if (it == ids.end())
          throw OptionError("reference-point", a->reference_point, "not a point id of " + a->input);
        o.reference_point = static_cast<Eigen::Index>(it - ids.begin());
        info["reference_point"] = a->reference_point;
      }
      if (!a->band.empty()) std::tie(o.band_low, o.band_high) = parsePair(a->band, "band");
      if (!a->keep.empty()) {
        std::stringstream ss(a->keep);
        std::string t;
        while (std::getline(ss, t, ',')) {
          try {
            o.keep.push_back(std::stol(t));
          } catch (const std::logic_error&) {
            throw OptionError("keep", a->keep, "expected comma-separated subset indices");
          }
        }
      }
      ModalMatchingResult r;
      if (a->refine_grid > 0) {
        if (grid.dimension() != 1)
          throw OptionError("refine-grid", std::to_string(a->refine_grid), "needs a 1-D grid");
        GridRefinementOptions ro;
        ro.max_rounds = a->refine_grid;
        const ModelAtParameter at = [&](const Eigen::VectorXd& rho) {
          const std::string where =
              (grid.parameterNames().empty() ? std::string("rho") : grid.parameterNames()[0]) + " = " +
              std::to_string(rho(0));
          try {
            return fromLinearModel(plantLinearModel(ds, rho(0)), ds.dt, "plant at " + where);
          } catch (const InputError& e) {
            throw InputError("--refine-grid needs the model at the new point " + where + ": " + e.what());
          }
        };
        RefinedModalMatching rr = modalMatchingWithRefinement(full, grid, at, o, ro);
        summary = rr.summary() + "\n";
        info["refined_points"] = rr.added;
        info["refinement_converged"] = rr.converged;
        std::vector<std::string> rids;
        for (Eigen::Index k = 0; k < rr.grid.size(); ++k) {
          const Eigen::Index j = grid.find(rr.grid.point(k));
          rids.push_back(j >= 0 ? ids[static_cast<std::size_t>(j)] : "refined_" + std::to_string(k));
        }
        ids = rids;
        gridUsed = rr.grid;
        fullUsed = rr.points;
        r = std::move(rr.matching);
      } else {
        r = modalMatching(full, grid, o);
      }
      for (const auto& w : r.warnings) ctx.warn(w.message);
      model = r.reduced;
      summary += r.summary();
      info["subsets"] = r.subsets.size();
      info["special_merges"] = r.merges;
      nlohmann::json subs = nlohmann::json::array();
      for (const auto& s : r.subsets)
        subs.push_back({{"rank", s.rank},
                        {"kind", toString(s.kind)},
                        {"reason", s.reason},
                        {"mean_frequency", s.mean_frequency},
                        {"kept", s.kept}});
      info["subset_list"] = subs;
      if (a->order > 0) {
        std::vector<StateSpace> red;
        for (const auto& p : model.points) red.push_back(fromLocalModel(p, model.dt));
        std::vector<Eigen::MatrixXd> Wb;
        if (a->hsv_pairing) {
          BalancedMatchingOptions bo;
          bo.order = a->order;
          bo.matching.tol = a->tol;
          const BalancedMatchingResult b = balancedTruncationMatching(red, gridUsed, bo);
          for (const auto& w : b.warnings) ctx.warn(w.message);
          for (std::size_t k = 0; k < b.reduced.points.size(); ++k) model.points[k] = b.reduced.points[k];
          Wb = b.matching.Wr;
          model.method = "modal_matching+balanced_matching";
          summary += "\n" + b.summary();
          info["hsv_bound_max"] = b.max_bound;
          info["hsv_bound_mean"] = b.mean_bound;
        } else {
          ObliqueProjectionOptions bo;
          bo.order = a->order;
          const ObliqueProjectionResult b = obliqueProjection(red, gridUsed, bo);
          for (const auto& w : b.warnings) ctx.warn(w.message);
          for (std::size_t k = 0; k < b.reduced.points.size(); ++k) model.points[k] = b.reduced.points[k];
          Wb = b.W;
          model.method = "modal_matching+balanced_truncation";
          summary += "\n" + b.summary();
        }
        for (std::size_t k = 0; k < model.points.size(); ++k)
          model.points[k].W = r.Wr[k] * Wb[k];  // composed test space in the original coordinates
      }
      model.V.resize(0, 0);  // parameter-varying basis V_r(ρ): not a fixed basis
    } else {
      ModalAlignmentOptions o;
      o.distance = modalDistanceFromString(a->distance);
      o.sigma = a->sigma;
      const ModalAlignmentResult al = alignModes(full, grid, o);
      summary = al.summary();
      std::vector<Eigen::Index> keepPts;
      for (Eigen::Index k = 0; k < grid.size(); ++k) keepPts.push_back(k);
      if (a->delta > 0) {
        AgssdOptions ao;
        ao.delta = a->delta;
        ao.distance = o.distance;
        ao.feedthrough_band = a->h2_band;
        const AgssdResult g = agssd(al, grid, ao);
        for (const auto& w : g.warnings) ctx.warn(w.message);
        keepPts = g.kept;
        summary += "\n" + g.summary();
        info["kept_points"] = g.kept;
        info["max_interpolation_error"] = g.max_interpolation_error;
      }
      CmcaOptions co;
      co.omit_unstable = a->cmca_omit_unstable;
      if (!a->disturbance_inputs.empty() || !a->intensity.empty()) {
        std::vector<Eigen::Index> cols;
        if (a->disturbance_inputs.empty()) {
          for (Eigen::Index j = 0; j < full[0].nu(); ++j) cols.push_back(j);
        } else {
          for (double v : parseList(a->disturbance_inputs, "disturbance-inputs")) {
            if (v != std::floor(v) || v < 0 || v >= static_cast<double>(full[0].nu()))
              throw OptionError(
                  "disturbance-inputs", a->disturbance_inputs,
                  "input indices must be integers in [0, " + std::to_string(full[0].nu()) + ")");
            cols.push_back(static_cast<Eigen::Index>(v));
          }
        }
        for (const auto& g : full) {
          Eigen::MatrixXd Bw(g.nx(), static_cast<Eigen::Index>(cols.size()));
          for (std::size_t q = 0; q < cols.size(); ++q)
            Bw.col(static_cast<Eigen::Index>(q)) = g.B.col(cols[q]);
          co.disturbance_input.push_back(Bw);
        }
        if (!a->intensity.empty()) {
          const std::vector<double> w = parseList(a->intensity, "intensity");
          if (w.size() != 1 && w.size() != cols.size())
            throw OptionError(
                "intensity", a->intensity,
                "needs 1 or " + std::to_string(cols.size()) + " values (one per disturbance channel)");
          co.intensity = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(cols.size()),
                                               static_cast<Eigen::Index>(cols.size()));
          for (std::size_t q = 0; q < cols.size(); ++q) {
            const double v = w.size() == 1 ? w[0] : w[q];
            if (!(v > 0)) throw OptionError("intensity", a->intensity, "intensities must be > 0");
            co.intensity(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(q)) = v;
          }
        }
        info["cmca_disturbance_inputs"] = cols;
      }
      info["cmca_omit_unstable"] = a->cmca_omit_unstable;
      const CmcaResult c = cmca(al, full, co);
      summary += "\n" + c.summary();
      std::vector<Eigen::Index> modes;
      const std::size_t m = al.order[0].size();
      if (a->modes > 0)
        modes = c.select(a->modes);
      else
        for (std::size_t j = 0; j < m; ++j) modes.push_back(static_cast<Eigen::Index>(j));
      std::vector<Eigen::Index> states;
      for (auto j : modes) {
        const Eigen::Index sz = al.mode(0, j).size();
        for (Eigen::Index q = 0; q < sz; ++q) states.push_back(al.offset[j] + q);
      }
      const Eigen::Index nz = static_cast<Eigen::Index>(states.size());
      Eigen::MatrixXd rhoKept(keepPts.size(), grid.dimension());
      model.method = "modal_alignment";
      model.dt = ds.dt;
      fullUsed.clear();
      for (std::size_t q = 0; q < keepPts.size(); ++q) {
        const Eigen::Index k = keepPts[q];
        rhoKept.row(q) = grid.points().row(k);
        const StateSpace& s = al.aligned[k];
        LocalModel lm;
        lm.F.resize(nz, nz);
        lm.G.resize(nz, s.nu());
        lm.H.resize(s.ny(), nz);
        for (Eigen::Index i = 0; i < nz; ++i) {
          for (Eigen::Index j = 0; j < nz; ++j) lm.F(i, j) = s.A(states[i], states[j]);
          lm.G.row(i) = s.B.row(states[i]);
          lm.H.col(i) = s.C.col(states[i]);
        }
        lm.D = s.D;
        lm.zbar = Eigen::VectorXd::Zero(nz);
        lm.ubar = Eigen::VectorXd::Zero(s.nu());
        lm.ybar = Eigen::VectorXd::Zero(s.ny());
        model.points.push_back(lm);
        fullUsed.push_back(full[k]);
      }
      gridUsed = Grid(rhoKept, grid.parameterNames());
      model.grid = gridUsed;
      std::vector<std::string> keptIds;
      for (auto k : keepPts) keptIds.push_back(ids[k]);
      ids = keptIds;
      info["order"] = nz;
      info["kept_modes"] = modes;
    }
    model.point_ids = ids;
    model.options_json = info.dump();
    model.validate();
    std::optional<RateStabilityResult> stability;
    if (!a->stability_rate.empty()) {
      RateStabilityOptions so;
      so.rate = parseList(a->stability_rate, "stability-rate");
      so.degree = a->stability_degree;
      so.max_condition = a->stability_max_condition;
      stability = rateBoundedStability(model, so);
      for (const auto& w : stability->warnings) ctx.warn(w.message);
      summary += "\n" + stability->summary();
      nlohmann::json sj = {{"status", toString(stability->status)},
                           {"message", stability->message},
                           {"rate", parseList(a->stability_rate, "stability-rate")},
                           {"degree", a->stability_degree},
                           {"basis", stability->basis_names},
                           {"exact_in_rate", stability->exact_in_rate}};
      if (std::isfinite(stability->margin)) sj["margin"] = stability->margin;
      if (std::isfinite(stability->solver_objective)) sj["sdp_objective"] = stability->solver_objective;
      if (stability->midpoints_checked) sj["midpoint_max_eig_L"] = stability->midpoint_max_eig_L;
      info["rate_stability"] = sj;
      if (stability->status == RateStabilityStatus::solver_failure)
        ctx.warn("stability test: " + stability->message);
    }
    ModelWriteOptions wo;
    wo.inputs = {a->input};
    ModelFileContent mc;
    mc.lpv = model;
    {  // channel names, units and the training outputs' range of the data set (issue 19)
      const Channels& ch = ds.channels;
      const auto fits = [](const std::vector<std::string>& v, Eigen::Index n) {
        return static_cast<Eigen::Index>(v.size()) == n;
      };
      if (fits(ch.inputs, model.nu())) mc.channels.inputs = ch.inputs;
      if (fits(ch.input_units, model.nu())) mc.channels.input_units = ch.input_units;
      if (fits(ch.outputs, model.ny())) mc.channels.outputs = ch.outputs;
      if (fits(ch.output_units, model.ny())) mc.channels.output_units = ch.output_units;
      if (fits(ch.parameter_units, model.grid.dimension())) mc.channels.parameter_units = ch.parameter_units;
      const Eigen::VectorXd range = trainingOutputRange(ds);
      if (range.size() == model.ny() && range.maxCoeff() > 0) mc.channels.output_range = range;
    }
    writeModelFile(mc, a->output, wo);
    ctx.info("wrote " + a->output + " (n_z = " + std::to_string(model.nz()) + ")");
    if (!a->report.empty()) {
      ReduceReportInput ri;
      ri.method = a->method;
      ri.dataset = a->input;
      ri.summary = summary;
      ri.ids = ids;
      ri.grid = gridUsed;
      ri.full = fullUsed;
      ri.model = model;
      ReduceReportOptions ro;
      ro.wmin = a->wmin;
      ro.wmax = a->wmax;
      if (stability) ri.stability = &*stability;
      if (!a->bode_points.empty()) {
        std::stringstream ss(a->bode_points);
        for (std::string t; std::getline(ss, t, ',');) ro.bode_points.push_back(t);
      }
      if (polesFull.size() == fullUsed.size()) ri.poles_full = polesFull;
      ri.refined_grid = a->refine_grid > 0;
      const nlohmann::json rj = writeReduceReport(ri, ro, a->report, stages.stage("report")).toJson();
      stages.done();
      for (const auto& [k, v] : rj.items()) info[k] = v;
      ctx.info("report written to " + a->report);
    }
    info["n_z"] = model.nz();
    info["output"] = a->output;
    if (ctx.json) {
      printJson(info);
    } else {
      std::cout << summary << "\n";
    }
    return 0;
  };
}

Registrar reg("reduce",
              "model-based reduction of the dataset's gridded linear models (oblique, modal, align)", setup);

}  // namespace
}  // namespace snaprom::cli
