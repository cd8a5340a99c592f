// `snaprom simulate M.h5 --input D.h5 --run <points/<id>/runs/<name> | sweeps/<name>> -o P.h5`:
// runs a model file on the inputs (and parameter trajectory) of one recorded run: LPV models by
// seed 003 eq. (20) (lpv/lpv_simulator.h), dmdc/admdc banks by running every member and
// interpolating (rom/admdc.h). Writes the predicted outputs (and lifted states when the model has a
// basis) time-major like a dataset run; --json prints the per-output error
//   e_i = ‖y_i − ŷ_i‖₂ / ‖y_i − ȳ_i(ρ)‖₂ · 100 %
//   e_i = ‖y_i − ŷ_i‖₂ / max(‖y_i − ȳ_i(ρ)‖₂, f R_i √M) · 100 %   (studies/error_metrics.h)
// against the run's recorded outputs (deviations from the model's output trim; with the dataset's
// output lag ℓ, ŷ_k is compared with y_{k+ℓ}); R_i the training outputs' range stored in the model
// (older model files: that of the --input dataset's training runs), f = 1 %, so an output the run does
// not excite (0 by symmetry) gives a finite number (error_floored marks it). error_percent_absolute
// uses ‖y_i‖₂ instead of ‖y_i − ȳ_i‖₂ (same floor).
#include <chrono>
#include <cmath>
#include <iostream>

#include "command.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset_reader.h"
#include "io/snapshot_conventions.h"
#include "lpv/interpolation.h"
#include "lpv/lpv_simulator.h"
#include "lpv/model_file.h"
#include "lpv/prediction_file.h"
#include "rom/admdc_bank_file.h"
#include "studies/error_metrics.h"
#include "studies/fit_dataset.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string model, input, run, output, out_of_grid, initial_state = "auto", bank_interpolation = "linear";
  bool no_states = false;
};

// Splits "points/P003/runs/val" or "sweeps/ramp".
const RunInfo& findRun(const DatasetReader& r, const std::string& path, const PointInfo** point) {
  *point = nullptr;
  std::string p = path;
  while (!p.empty() && p.front() == '/') p.erase(p.begin());
  for (const auto& s : r.info().sweeps)
    if (s.path == p || "sweeps/" + s.name == p) return s;
  for (const auto& pt : r.info().points)
    for (const auto& run : pt.runs)
      if (run.path == p) {
        *point = &pt;
        return run;
      }
  std::string avail;
  int n = 0;
  for (const auto& s : r.info().sweeps)
    if (n++ < 6) avail += " " + s.path;
  for (const auto& pt : r.info().points)
    for (const auto& run : pt.runs)
      if (n++ < 6) avail += " " + run.path;
  throw FileError(r.file(), p, "no such run or sweep (available:" + avail + (n > 6 ? " ..." : "") + ")");
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("model", a->model, "model file (.h5) from snaprom fit")->required();
  sub.add_option("--input", a->input, "dataset file holding the run")->required();
  sub.add_option("--run", a->run, "run path: points/<id>/runs/<name> or sweeps/<name>")->required();
  sub.add_option("-o,--output", a->output, "prediction file (.h5)");
  sub.add_option("--out-of-grid", a->out_of_grid, "override the model's policy: error, clamp, extrapolate")
      ->check(CLI::IsMember({"error", "clamp", "extrapolate"}));
  sub.add_option("--initial-state", a->initial_state,
                 "auto (z0 from the run's x0 when it has states and the model W or V), zero")
      ->check(CLI::IsMember({"auto", "zero"}));
  sub.add_option("--bank-interpolation", a->bank_interpolation, "dmdc/admdc banks: linear, spline")
      ->check(CLI::IsMember({"linear", "spline"}));
  sub.add_flag("--no-states", a->no_states, "do not write lifted states");
  return [a, &ctx]() {
    if (!a->output.empty()) checkOutputPath(a->output, {a->model, a->input});
    const ModelFileContent content = readModelFileContent(a->model);
    const DatasetReader reader(a->input);
    const PointInfo* point = nullptr;
    const RunInfo& run = findRun(reader, a->run, &point);
    if (!run.has_u) throw FileError(a->input, run.path, "run has no inputs u");
    const Eigen::MatrixXd u = reader.readSamples(run, 'u', 0, run.samples);
    const Eigen::Index N = u.cols();
    Eigen::MatrixXd rho;
    if (point) {
      rho = point->rho.replicate(1, N);
    } else {
      if (!run.has_rho) throw FileError(a->input, run.path, "sweep has no rho");
      rho = reader.readSamples(run, 'r', 0, N);
    }
    const LpvModel& m = content.lpv;
    if (u.rows() != m.nu())
      throw FileError(a->input, run.path + "/u",
                      std::to_string(u.rows()) + " columns, expected " + std::to_string(m.nu()) +
                          " (n_u of " + a->model + ")");
    if (rho.rows() != m.grid.dimension())
      throw FileError(a->input, run.path,
                      "rho has " + std::to_string(rho.rows()) +
                          " entries, model n_rho = " + std::to_string(m.grid.dimension()));
    checkSameSampleTime(m.dt, a->model, reader.info().dt, a->input);
    const OutOfGrid policy = a->out_of_grid.empty() ? m.out_of_grid : outOfGridFromString(a->out_of_grid);
    const bool bank = isBankMethod(m.method) && !content.bank.empty();
    Eigen::MatrixXd y, x, z;
    Warnings warnings;
    Eigen::Index outside = 0;
    double secs = 0.0;  // the time loop only
    if (bank) {
      const AdmdcBank b = bankFromContent(content, a->model);
      BankSimulationOptions bo;
      bo.interpolation = bankInterpolationFromString(a->bank_interpolation);
      bo.out_of_grid = policy;
      bo.lift_states = !a->no_states && b.nx() > 0;
      const auto t0 = std::chrono::steady_clock::now();
      const BankSimulationResult r = simulateBank(b, rho, u, bo);
      secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      y = r.y;
      x = r.x;
      warnings = r.warnings;
      outside = r.outside_samples;
    } else {
      LpvModel mm = m;
      mm.out_of_grid = policy;
      Eigen::VectorXd z0 = Eigen::VectorXd::Zero(mm.nz());
      const bool has_w = mm.points.front().W.size() > 0;
      if (a->initial_state == "auto" && run.has_x && (has_w || mm.hasBasis())) {
        const Eigen::MatrixXd x0 = reader.readSamples(run, 'x', 0, 1);
        z0 = initialReducedState(mm, rho.col(0), x0.col(0));
      }
      LpvSimulationOptions so;
      so.lift_states = !a->no_states && mm.hasBasis();
      const LpvSimulationResult r = simulate(mm, rho, u, z0, so);
      secs = r.seconds_per_step * static_cast<double>(N);
      y = r.y;
      x = r.x;
      z = r.z;
      warnings = r.warnings;
      outside = r.outside_samples;
    }
    checkFinitePrediction(y, rho, a->model, run.path);  // before the warnings: one error line
    for (const auto& w : warnings) ctx.warn(w.message);

    // Errors against the recorded outputs.
    nlohmann::json err = nullptr, err_abs = nullptr, floored = nullptr;
    ErrorNormalisation scale;
    scale.output_range = content.channels.output_range;
    if (run.has_y) {
      const Eigen::MatrixXd yr = reader.readSamples(run, 'y', 0, N);
      const SnapshotOptions so =
          snapshotOptionsFromAttributes(reader.info().attributes, point ? &point->attributes : nullptr);
      const Eigen::Index lag = so.output_lag, n = N - lag;
      LpvModel lin = m;  // ȳ(ρ_k): the model's output trims, linearly interpolated
      lin.interpolation = Interpolation::linear;
      lin.out_of_grid = OutOfGrid::clamp;
      const LpvInterpolator interp(lin);
      LocalModel loc;
      Eigen::MatrixXd ybar(m.ny(), n);
      for (Eigen::Index k = 0; k < n; ++k) {
        interp.evaluate(rho.col(k), loc, OutOfGrid::clamp);
        ybar.col(k) = loc.ybar;
      }
      if (scale.output_range.size() != m.ny()) scale.output_range = modelChannels(reader).output_range;
      if (scale.output_range.size() != m.ny()) scale.output_range.resize(0);  // no training runs either
      const Eigen::MatrixXd rec = yr.middleCols(lag, n), pred = y.leftCols(n);
      const RelativeError rel = relativeError(rec, pred, ybar, scale);
      const RelativeError abs = relativeError(rec, pred, Eigen::MatrixXd::Zero(m.ny(), 1), scale);
      err = nlohmann::json::array();
      err_abs = nlohmann::json::array();
      floored = nlohmann::json::array();
      for (Eigen::Index i = 0; i < m.ny(); ++i) {
        const double num = (rec.row(i) - pred.row(i)).norm();
        const double e = rel.percent(i), ea = abs.percent(i);
        err.push_back(std::isfinite(e) ? e : (num > 0 ? INFINITY : 0.0));
        err_abs.push_back(std::isfinite(ea) ? ea : (num > 0 ? INFINITY : 0.0));
        floored.push_back(static_cast<bool>(rel.floored[static_cast<std::size_t>(i)]));
      }
    }
    if (!a->output.empty()) {
      PredictionFileContent pf;
      pf.model = a->model;
      pf.input = a->input;
      pf.run = run.path;
      pf.method = m.method;
      pf.dt = m.dt;
      pf.created_by = std::string("snaprom ") + SNAPROM_VERSION + " simulate";
      pf.y = y;
      pf.u = u;
      pf.rho = rho;
      pf.z = z;
      pf.x = x;
      if (err.is_array()) {
        pf.error_percent.emplace();
        pf.error_percent_absolute.emplace();
        for (const auto& v : err) pf.error_percent->push_back(v.get<double>());
        for (const auto& v : err_abs) pf.error_percent_absolute->push_back(v.get<double>());
      }
      writePredictionFile(pf, a->output, {a->model, a->input});
    }
    nlohmann::json j = {{"model", a->model},
                        {"method", m.method},
                        {"order", content.effectiveOrder()},
                        {"run", run.path},
                        {"samples", N},
                        {"outside_samples", outside},
                        {"seconds", secs},
                        {"seconds_per_step", secs / static_cast<double>(N)},
                        {"error_percent", err},
                        {"error_percent_absolute", err_abs},
                        {"error_floored", floored},
                        {"error_rule", scale.rule()}};
    if (scale.output_range.size() > 0)
      j["training_output_range"] = std::vector<double>(scale.output_range.data(),
                                                       scale.output_range.data() + scale.output_range.size());
    if (!reader.info().channels.outputs.empty()) j["outputs"] = reader.info().channels.outputs;
    if (!reader.info().channels.output_units.empty()) j["output_units"] = reader.info().channels.output_units;
    if (!a->output.empty()) j["output"] = a->output;
    if (ctx.json) {
      printJson(j);
    } else {
      std::cout << a->model << " (" << m.method << ", n_z = " << content.effectiveOrder() << ") on "
                << run.path << ": " << N << " samples, " << secs * 1e6 / static_cast<double>(N)
                << " us/step\n";
      if (err.is_array()) {
        std::cout << "  error % (||y - yhat|| / max(||y - ybar||, 1 % of the training range)):";
        bool any_floor = false;
        for (std::size_t i = 0; i < err.size(); ++i) {
          const auto& names = reader.info().channels.outputs;
          const bool f = floored[i].get<bool>();
          any_floor = any_floor || f;
          std::cout << " " << (i < names.size() ? names[i] : "y" + std::to_string(i)) << " "
                    << err[i].get<double>() << (f ? "*" : "");
        }
        std::cout << "\n";
        if (any_floor)
          std::cout << "  * the run hardly excites this output (rms response < 1 % of its training range): "
                       "measured against 1 % of that range\n";
      }
    }
    return 0;
  };
}

Registrar reg("simulate", "simulate a model file on a recorded run or sweep and compare with its outputs",
              setup);

}  // namespace
}  // namespace snaprom::cli
