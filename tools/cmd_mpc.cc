// `snaprom mpc --model M.h5 --case {lift,bending} -o OUT_DIR`: closed-loop MPC with the full-order
// built-in wing (seed 003 Sec. 4.4, SPEC §9). Scenario (documented here, written to summary.json):
//  * speed schedule: 27 m/s for 1 s, 1 − cos ramp to 50 m/s over [1, 4] s, 50 m/s to the end (6 s);
//    the plant is the linear interpolation in V of the exact plants at 20, 22, …, 50 m/s;
//  * disturbances on α: a 1 − cos gust of 0.5 s and 1° peak starting at 4.5 s (at the top speed) plus
//    Dryden vertical turbulence (σ = 0.1 m/s, L = 10 m, at 50 m/s, seeded) divided by V; unmeasured;
//  * only the symmetric morphing input F_s is controlled; normalised input F_s,n = F_s / s_F with
//    s_F = 3 mm / (c (1 − ξ_h)) rad (1 unit = 3 mm trailing-edge displacement, the seed's ±3 ↔ ±9 mm),
//    |F_s,n| ≤ 3; the weights M, MΔ act on the normalised input;
//  * tracked output: δC_L (lift) or η1 (first bending amplitude), normalised by y_s = |static gain of
//    the exact plant at 27 m/s from F_s| · 3 s_F (1 = the output change of F_s,n = 3), so that the
//    seed's weights act on O(1) quantities; reference: smooth (1 − cos, 0.3 s) steps to +0.5, −0.5,
//    +0.25 (normalised) at 0.5, 2.5 and 4 s (times scale with --duration);
//  * N_c = 10, weights: lift N = 1300, M = 10, MΔ = 0.1; bending N = 13000, M = 10, MΔ = 0.1.
// The ROM state is the projection of the plant state (lpv initialReducedState: W(ρ)ᵀ(x − x̄) or
// V⁺(x − x̄)); the reference MPC uses the plant's exact operators (n_z = n_x, z = x).
// Writes OUT_DIR/<case>.csv, <case>.h5, <case>.svg and <case>_summary.json; prints J_CL and the
// factor J_CL(model) / J_CL(exact).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/h5.h"
#include "lpv/lpv_simulator.h"
#include "lpv/model_file.h"
#include "mpc/closed_loop.h"
#include "signals/dryden.h"
#include "signals/gust.h"
#include "solvers/frozen_plant.h"
#include "solvers/wing_config.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string model, case_name = "lift", output, backend = "own", plant_config;
  double duration = 6.0, turbulence_sigma = 0.1;
  int horizon = 10;
  unsigned long seed = 1;
  bool no_exact = false, known_schedule = false;
};

// The V-interpolated full-order plant: Σ_j w_j(V) step_j (all plants are linear, same state layout).
class InterpolatedWing final : public ClosedLoopPlant {
 public:
  InterpolatedWing(const nlohmann::json& cfg, const std::vector<double>& speeds) : speeds_(speeds) {
    for (double v : speeds) plants_.push_back(makeWingPlant(cfg, v));
    xa_.setZero(nx());
  }
  Eigen::Index nx() const override { return plants_[0]->nx(); }
  Eigen::Index nu() const override { return plants_[0]->nu(); }
  Eigen::Index ny() const override { return plants_[0]->ny(); }
  void step(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
            Eigen::Ref<Eigen::VectorXd> xn) override {
    const auto [i, t] = bracket(rho);
    plants_[i]->step(x, uk, uk1, xn);
    if (t > 0.0) {
      plants_[i + 1]->step(x, uk, uk1, xa_);
      xn = (1.0 - t) * xn + t * xa_;
    }
  }
  void output(double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
              const Eigen::Ref<const Eigen::VectorXd>& uk, const Eigen::Ref<const Eigen::VectorXd>& uk1,
              Eigen::Ref<Eigen::VectorXd> y) override {
    const auto [i, t] = bracket(rho);
    y = plants_[i]->output(x, uk, uk1);
    if (t > 0.0) y = (1.0 - t) * y + t * plants_[i + 1]->output(x, uk, uk1);
  }
  const std::vector<std::unique_ptr<FrozenPlant>>& plants() const { return plants_; }

 private:
  std::pair<std::size_t, double> bracket(double v) const {
    v = std::clamp(v, speeds_.front(), speeds_.back());
    std::size_t i = 0;
    while (i + 2 < speeds_.size() && v > speeds_[i + 1]) ++i;
    return {i, (v - speeds_[i]) / (speeds_[i + 1] - speeds_[i])};
  }
  std::vector<double> speeds_;
  std::vector<std::unique_ptr<FrozenPlant>> plants_;
  Eigen::VectorXd xa_;
};

double smoothStep(double t, double t0, double width) {
  if (t <= t0) return 0.0;
  if (t >= t0 + width) return 1.0;
  return 0.5 - 0.5 * std::cos(M_PI * (t - t0) / width);
}

// Exact operators at every plant speed as an LpvModel (n_z = n_x, zero trims).
LpvModel exactModel(const InterpolatedWing& plant, const std::vector<double>& speeds) {
  LpvModel m;
  m.method = "exact";
  m.dt = plant.plants()[0]->dt();
  m.grid = Grid::fromValues(speeds, "V");
  m.out_of_grid = OutOfGrid::clamp;
  for (const auto& p : plant.plants()) {
    const PlantMatrices op = p->explicitOperators();
    LocalModel lm;
    lm.F = op.A;
    lm.G = op.B;
    lm.L = op.R;
    lm.H = op.C;
    lm.D = op.D;
    lm.P = op.P.size() ? op.P : Eigen::MatrixXd::Zero(op.C.rows(), op.B.cols());
    lm.zbar = Eigen::VectorXd::Zero(op.A.rows());
    lm.ubar = Eigen::VectorXd::Zero(op.B.cols());
    lm.ybar = Eigen::VectorXd::Zero(op.C.rows());
    m.points.push_back(lm);
  }
  return m;
}

// Minimal SVG: one panel per series group, polylines, axis labels and min/max ticks.
void writeSvg(
    const std::string& path, const Eigen::RowVectorXd& t,
    const std::vector<std::pair<std::string, std::vector<std::pair<std::string, Eigen::RowVectorXd>>>>&
        panels) {
  const double W = 820, H = 260, L = 70, R = 160, T = 25, B = 35;
  const char* colors[] = {"#000000", "#d62728", "#1f77b4", "#2ca02c", "#9467bd"};
  std::ofstream o(path);
  if (!o) throw FileError(path, "", "cannot write the plot");
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H * panels.size()
    << "' font-family='sans-serif' font-size='12'>\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const double y0 = p * H;
    double lo = 1e300, hi = -1e300;
    for (const auto& s : panels[p].second)
      lo = std::min(lo, s.second.minCoeff()), hi = std::max(hi, s.second.maxCoeff());
    if (hi - lo < 1e-300) hi = lo + 1.0;
    const double tx = (W - L - R) / (t(t.size() - 1) - t(0)), ty = (H - T - B) / (hi - lo);
    o << "<rect x='" << L << "' y='" << y0 + T << "' width='" << W - L - R << "' height='" << H - T - B
      << "' fill='none' stroke='#888'/>\n";
    o << "<text x='" << L << "' y='" << y0 + 16 << "'>" << panels[p].first << "</text>\n";
    o << "<text x='" << 4 << "' y='" << y0 + T + 10 << "'>" << std::setprecision(4) << hi << "</text>\n";
    o << "<text x='" << 4 << "' y='" << y0 + H - B << "'>" << lo << "</text>\n";
    o << "<text x='" << (W - R) / 2 << "' y='" << y0 + H - 8 << "'>t (s)</text>\n";
    for (std::size_t s = 0; s < panels[p].second.size(); ++s) {
      const auto& [name, v] = panels[p].second[s];
      o << "<polyline fill='none' stroke-width='1.2' stroke='" << colors[s % 5] << "' points='";
      const Eigen::Index stride = std::max<Eigen::Index>(1, t.size() / 1500);
      for (Eigen::Index k = 0; k < t.size(); k += stride)
        o << L + (t(k) - t(0)) * tx << "," << y0 + H - B - (v(k) - lo) * ty << " ";
      o << "'/>\n<text x='" << W - R + 8 << "' y='" << y0 + T + 14 + 16 * s << "' fill='" << colors[s % 5]
        << "'>" << name << "</text>\n";
    }
  }
  o << "</svg>\n";
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("--model", a->model, "LPV model file (.h5) from snaprom fit, trained on the built-in wing")
      ->required();
  sub.add_option("--case", a->case_name, "lift or bending")->check(CLI::IsMember({"lift", "bending"}));
  sub.add_option("-o,--output", a->output, "output folder")->required();
  sub.add_option("--backend", a->backend, "QP solver: own (default) or ceres")
      ->check(CLI::IsMember({"own", "ceres"}));
  sub.add_option("--horizon", a->horizon, "N_c (seed 003: 10)");
  sub.add_option("--duration", a->duration, "scenario length in s (default 6)");
  sub.add_option("--turbulence-sigma", a->turbulence_sigma, "Dryden RMS gust velocity in m/s (default 0.1)");
  sub.add_option("--seed", a->seed, "turbulence seed");
  sub.add_option("--plant-config", a->plant_config, "wing configuration JSON (default: REF)");
  sub.add_flag("--no-exact", a->no_exact, "skip the reference MPC with the plant's exact operators");
  sub.add_flag("--known-schedule", a->known_schedule,
               "predict along the known speed schedule (default: frozen ρ)");
  return [a, &ctx]() {
    const bool lift = a->case_name == "lift";
    if (a->duration < 1.0) throw OptionError("duration", std::to_string(a->duration), "must be at least 1 s");
    const LpvModel model = readModelFile(a->model);
    if (!model.hasBasis())
      throw FileError(a->model, "basis/V", "the MPC needs the model basis to project the plant state");
    nlohmann::json wcfg = nlohmann::json::object();
    if (!a->plant_config.empty()) {
      std::ifstream in(a->plant_config);
      if (!in) throw FileError(a->plant_config, "", "cannot read");
      in >> wcfg;
    }
    const WingConfig wc = WingConfig::fromJson(wcfg);
    std::vector<double> speeds;
    for (int j = 0; j < 16; ++j) speeds.push_back(20.0 + 2.0 * j);
    ctx.info("assembling the wing at 16 speeds");
    InterpolatedWing plant(wcfg, speeds);
    if (model.V.rows() != plant.nx() || model.nu() != plant.nu())
      throw FileError(a->model, "basis/V",
                      std::to_string(model.V.rows()) + " states / " + std::to_string(model.nu()) +
                          " inputs, the wing has n_x = " + std::to_string(plant.nx()) +
                          ", n_u = " + std::to_string(plant.nu()));
    const double dt = plant.plants()[0]->dt();
    const Eigen::Index T = static_cast<Eigen::Index>(std::round(a->duration / dt));
    const int fs = 4, tracked = lift ? 1 : 0;
    const double s_F = 0.003 / (wc.chord * (1.0 - wc.hinge));
    // Scenario.
    ClosedLoopScenario sc;
    sc.rho.resize(T + 1);
    sc.inputs.setZero(plant.nu(), T + 1);
    sc.reference.resize(1, T + 1);
    signals::OneMinusCosineGustOptions go;
    go.samples = static_cast<int>(T + 1);
    go.dt = dt;
    go.amplitude = M_PI / 180.0;
    go.start = 4.5 * a->duration / 6.0;
    go.duration = 0.5;
    const Eigen::RowVectorXd gust = signals::oneMinusCosineGust(go);
    signals::DrydenOptions dry;
    dry.samples = static_cast<int>(T + 1);
    dry.dt = dt;
    dry.speed = 50.0;
    dry.sigma = a->turbulence_sigma;
    dry.seed = a->seed;
    const Eigen::RowVectorXd turb =
        a->turbulence_sigma > 0 ? signals::dryden(dry) : Eigen::RowVectorXd::Zero(T + 1);
    LpvModel exact;
    double gain = 0.0;
    {
      // Static gain of the tracked output to F_s at 27 m/s from the exact operators (reference size).
      const PlantMatrices op = makeWingPlant(wcfg, 27.0)->explicitOperators();
      const Eigen::Index n = op.A.rows();
      const Eigen::VectorXd xs =
          (Eigen::MatrixXd::Identity(n, n) - op.A).partialPivLu().solve(op.B.col(fs) + op.R.col(fs));
      gain = (op.C.row(tracked) * xs)(0) + op.D(tracked, fs);
    }
    const double amp = 3.0 * s_F * std::abs(gain);
    const double sc6 = a->duration / 6.0;
    for (Eigen::Index k = 0; k <= T; ++k) {
      const double t = k * dt;
      sc.rho(k) = 27.0 + 23.0 * smoothStep(t, 1.0 * sc6, 3.0 * sc6);
      sc.inputs(0, k) = gust(k) + turb(k) / sc.rho(k);
      sc.reference(0, k) = amp * (0.5 * smoothStep(t, 0.5 * sc6, 0.3) - 1.0 * smoothStep(t, 2.5 * sc6, 0.3) +
                                  0.75 * smoothStep(t, 4.0 * sc6, 0.3));
    }
    // Controller options (model units: rad; weights on the normalised input).
    MpcControllerOptions opt;
    opt.prediction.horizon = a->horizon;
    opt.prediction.controlled = {fs};
    const double Nw = lift ? 1300.0 : 13000.0;
    // Weights on normalised output (÷ y_s = amp) and input (÷ s_F), applied in model units.
    opt.weights =
        MpcWeights::scalar({tracked}, Nw / (amp * amp), 10.0 / (s_F * s_F), 0.1 / (s_F * s_F), 1, 1);
    opt.u_min = Eigen::VectorXd::Constant(1, -3.0 * s_F);
    opt.u_max = Eigen::VectorXd::Constant(1, 3.0 * s_F);
    opt.backend = qpBackendFromString(a->backend);
    ClosedLoopOptions clo;
    clo.known_schedule = a->known_schedule;
    LpvModel m = model;
    m.out_of_grid = OutOfGrid::clamp;
    MpcController mpc(m, opt);
    const StateEstimator project = [&m](double rho, const Eigen::Ref<const Eigen::VectorXd>& x,
                                        Eigen::Ref<Eigen::VectorXd> z) {
      z = initialReducedState(m, Eigen::VectorXd::Constant(1, rho), x);
    };
    ctx.info("closed loop with " + model.method + " (n_z = " + std::to_string(model.nz()) + ")");
    const ClosedLoopResult res = runClosedLoop(plant, mpc, project, sc, opt, clo);
    ClosedLoopResult ref;
    if (!a->no_exact) {
      ctx.info("closed loop with the exact operators (n_z = " + std::to_string(plant.nx()) + ")");
      exact = exactModel(plant, speeds);
      MpcController mx(exact, opt);
      const StateEstimator identity = [](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                         Eigen::Ref<Eigen::VectorXd> z) { z = x; };
      ref = runClosedLoop(plant, mx, identity, sc, opt, clo);
    }
    // Outputs.
    std::filesystem::create_directories(a->output);
    const std::string base = (std::filesystem::path(a->output) / a->case_name).string();
    Eigen::RowVectorXd t = Eigen::RowVectorXd::LinSpaced(T + 1, 0.0, T * dt);
    {
      std::ofstream csv(base + ".csv");
      csv << "t,V,alpha_disturbance,Fs_norm,y,reference,y_predicted,step_ms";
      if (!a->no_exact) csv << ",Fs_norm_exact,y_exact,step_ms_exact";
      csv << "\n" << std::setprecision(10);
      for (Eigen::Index k = 0; k <= T; ++k) {
        csv << t(k) << "," << sc.rho(k) << "," << sc.inputs(0, k) << "," << res.u(fs, k) / s_F << ","
            << res.y(tracked, k) << "," << sc.reference(0, k) << "," << res.predicted(0, k) << ","
            << res.step_ms(k);
        if (!a->no_exact)
          csv << "," << ref.u(fs, k) / s_F << "," << ref.y(tracked, k) << "," << ref.step_ms(k);
        csv << "\n";
      }
    }
    {
      AtomicFile out(base + ".h5", {a->model});
      h5::File f = h5::File::create(out.tempPath());
      auto root = f.root();
      root.setAttribute("format", "snaprom-mpc");
      root.setAttribute("case", a->case_name);
      root.setAttribute("model", a->model);
      auto write = [&](const std::string& g, const ClosedLoopResult& r) {
        auto grp = root.createGroup(g);
        grp.writeMatrix("y", r.y, h5::Layout::time_major);
        grp.writeMatrix("u", r.u, h5::Layout::time_major);
        grp.writeMatrix("reference", r.reference, h5::Layout::time_major);
        grp.writeMatrix("step_ms", r.step_ms, h5::Layout::time_major);
        grp.setAttribute("J_CL", r.J_CL);
      };
      root.writeMatrix("t", t, h5::Layout::time_major);
      root.writeMatrix("rho", sc.rho, h5::Layout::time_major);
      write("model", res);
      if (!a->no_exact) write("exact", ref);
      f.close();
      out.commit();
    }
    std::vector<std::pair<std::string, Eigen::RowVectorXd>> yp = {{"reference", sc.reference.row(0)},
                                                                  {model.method, res.y.row(tracked)}};
    std::vector<std::pair<std::string, Eigen::RowVectorXd>> up = {{model.method, res.u.row(fs) / s_F}};
    if (!a->no_exact) {
      yp.push_back({"exact", ref.y.row(tracked)});
      up.push_back({"exact", ref.u.row(fs) / s_F});
    }
    writeSvg(base + ".svg", t,
             {{lift ? "delta C_L" : "eta_1", yp},
              {"F_s (normalised, |F_s| <= 3)", up},
              {"V (m/s)", {{"V", sc.rho}}}});
    nlohmann::json j = {
        {"case", a->case_name},
        {"model", a->model},
        {"method", model.method},
        {"order", model.nz()},
        {"J_CL", res.J_CL},
        {"J_tracking", res.J_tracking},
        {"J_effort", res.J_effort},
        {"J_rate", res.J_rate},
        {"tracking_rms", res.tracking_rms(0)},
        {"prediction_rms", res.prediction_rms(0)},
        {"median_step_ms", res.median_step_ms},
        {"max_step_ms", res.max_step_ms},
        {"max_bound_violation", res.max_bound_violation},
        {"qp_not_solved", res.qp_not_solved},
        {"input_scale_rad_per_unit", s_F},
        {"output_scale", amp},
        {"J_CL_note", "normalised output (÷ output_scale) and input (÷ input_scale) units"},
        {"backend", a->backend},
        {"horizon", a->horizon},
        {"weights", {{"N", Nw}, {"M", 10.0}, {"M_delta", 0.1}}},
    };
    if (!a->no_exact) {
      j["J_CL_exact"] = ref.J_CL;
      j["factor_vs_exact"] = res.J_CL / ref.J_CL;
      j["median_step_ms_exact"] = ref.median_step_ms;
      j["tracking_rms_exact"] = ref.tracking_rms(0);
    }
    std::ofstream(base + "_summary.json") << j.dump(2) << "\n";
    if (ctx.json) {
      printJson(j);
    } else {
      std::cout << res.summary() << "\n";
      if (!a->no_exact)
        std::cout << "exact operators: " << ref.summary() << "\nJ_CL(" << model.method
                  << ") / J_CL(exact) = " << res.J_CL / ref.J_CL << "\n";
    }
    return 0;
  };
}

Registrar reg("mpc", "closed-loop MPC of the built-in wing with a reduced LPV model (seed 003 Sec. 4.4)",
              setup);

}  // namespace
}  // namespace snaprom::cli
