// `snaprom info FILE.h5`: what a dataset file holds (grid, sizes, runs, trims, models, sweeps,
// snapshot conventions), a NaN/Inf scan, and on request the leading singular values of each point's X0
// (seed 003 eq. (3), trims per the file's conventions; Eigen BDCSVD). For a model file: method, order,
// grid, sizes, per-point poles and spectral radius, HSVs, diagnostics and warnings (lpv/model_summary.h).
#include <Eigen/SVD>
#include <algorithm>
#include <iostream>
#include <sstream>

#include "command.h"
#include "core/error.h"
#include "core/snapshot_set.h"
#include "io/dataset_reader.h"
#include "io/snapshot_conventions.h"
#include "lpv/model_file.h"
#include "lpv/model_summary.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string file;
  int singular_values = 0;
  bool no_nan_check = false;
};

nlohmann::json runJson(const RunInfo& r) {
  nlohmann::json arrays = nlohmann::json::array();
  if (r.has_x) arrays.push_back("x");
  if (r.has_u) arrays.push_back("u");
  if (r.has_y) arrays.push_back("y");
  if (r.has_rho) arrays.push_back("rho");
  nlohmann::json j = {
      {"name", r.name}, {"role", toString(r.role)}, {"samples", r.samples}, {"arrays", arrays}};
  if (r.channel >= 0) j["channel"] = r.channel;
  if (r.amplitude != 0.0) j["amplitude"] = r.amplitude;
  return j;
}

std::string vec(const Eigen::VectorXd& v) {
  std::ostringstream os;
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
  return os.str();
}

nlohmann::json complexList(const Eigen::VectorXcd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back({v(i).real(), v(i).imag()});
  return a;
}

int describeModel(const std::string& file, const Context& ctx) {
  const ModelSummary s = summarizeModel(readModelFileContent(file));
  const bool discrete = s.dt > 0.0;
  nlohmann::json j = {{"file", file},
                      {"format", "snaprom-model"},
                      {"kind", s.kind},
                      {"method", s.method},
                      {"order", s.order},
                      {"dt", s.dt},
                      {"algebraic", s.algebraic},
                      {"interpolation", s.interpolation},
                      {"out_of_grid", s.out_of_grid},
                      {"n_x", s.nx},
                      {"n_u", s.nu},
                      {"n_y", s.ny},
                      {"basis", s.has_basis},
                      {"test_spaces", s.has_test_spaces},
                      {"parameter_names", s.parameter_names},
                      {"created_by", s.created_by},
                      {"stability_measure", discrete ? "spectral_radius" : "spectral_abscissa"}};
  // Channels: the stored names (u<i>/y<i> where none) with their units ("" when unknown).
  auto channelList = [](Eigen::Index n, const std::vector<std::string>& units, auto name) {
    nlohmann::json a = nlohmann::json::array();
    for (Eigen::Index i = 0; i < n; ++i)
      a.push_back({{"name", name(static_cast<std::size_t>(i))},
                   {"unit", ModelChannels::at(units, static_cast<std::size_t>(i))}});
    return a;
  };
  const ModelChannels& ch = s.channels;
  j["inputs"] = channelList(std::max<Eigen::Index>(s.nu, static_cast<Eigen::Index>(ch.inputs.size())),
                            ch.input_units, [&](std::size_t i) { return ch.input(i); });
  j["outputs"] = channelList(std::max<Eigen::Index>(s.ny, static_cast<Eigen::Index>(ch.outputs.size())),
                             ch.output_units, [&](std::size_t i) { return ch.output(i); });
  j["parameters"] = channelList(static_cast<Eigen::Index>(s.parameter_names.size()), ch.parameter_units,
                                [&](std::size_t i) { return s.parameter_names[i]; });
  if (ch.output_range.size() > 0)
    j["output_range"] =
        std::vector<double>(ch.output_range.data(), ch.output_range.data() + ch.output_range.size());
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : s.points) {
    nlohmann::json pj = {{"id", p.id},
                         {"rho", std::vector<double>(p.rho.data(), p.rho.data() + p.rho.size())},
                         {"stability", p.stability},
                         {"stable", p.stable},
                         {"poles", complexList(p.poles)},
                         {"hsv", std::vector<double>(p.hsv.data(), p.hsv.data() + p.hsv.size())}};
    if (!p.diagnostics.empty()) pj["diagnostics"] = p.diagnostics;
    pts.push_back(pj);
  }
  j["points"] = pts;
  nlohmann::json w = nlohmann::json::array();
  for (const auto& x : s.warnings) w.push_back({{"code", x.code}, {"message", x.message}});
  j["warnings"] = w;
  if (!s.options_json.empty()) j["options"] = nlohmann::json::parse(s.options_json, nullptr, false);
  if (ctx.json) {
    printJson(j);
    return 0;
  }
  std::cout << file << ": snaprom model, " << s.method << " (" << s.kind
            << (s.kind == "bank" ? ": local models without a common state, simulated as a bank" : "")
            << "), n_z = " << s.order << ", dt = " << s.dt << " s" << (s.algebraic ? ", algebraic L, P" : "")
            << "\n";
  std::cout << "  sizes: n_u = " << s.nu << ", n_y = " << s.ny;
  if (s.has_basis) std::cout << ", basis V " << s.nx << " x " << s.order;
  if (s.has_test_spaces) std::cout << ", test spaces W";
  std::cout << "\n  grid: " << s.points.size() << " points";
  if (!s.parameter_names.empty()) {
    std::cout << " of (";
    for (std::size_t i = 0; i < s.parameter_names.size(); ++i) {
      const std::string u = ModelChannels::at(ch.parameter_units, i);
      std::cout << (i ? ", " : "") << s.parameter_names[i] << (u.empty() ? "" : " [" + u + "]");
    }
    std::cout << ")";
  }
  std::cout << ", interpolation " << s.interpolation << ", outside the grid: " << s.out_of_grid << "\n";
  auto printChannels = [](const char* what, const nlohmann::json& list) {
    std::cout << "  " << what << ":";
    for (const auto& c : list) {
      std::cout << " " << c["name"].get<std::string>();
      if (!c["unit"].get<std::string>().empty()) std::cout << " [" << c["unit"].get<std::string>() << "]";
    }
    std::cout << "\n";
  };
  printChannels("inputs", j["inputs"]);
  printChannels("outputs", j["outputs"]);
  std::cout << "  " << (discrete ? "spectral radius |z|max" : "spectral abscissa Re(s)max")
            << " per point:\n";
  for (const auto& p : s.points) {
    std::cout << "    " << p.id << "  rho = [" << vec(p.rho) << "]  " << p.stability
              << (p.stable ? "" : "  UNSTABLE");
    if (p.hsv.size() > 0) {
      std::cout << "  hsv:";
      for (Eigen::Index i = 0; i < std::min<Eigen::Index>(p.hsv.size(), 5); ++i) std::cout << " " << p.hsv(i);
      if (p.hsv.size() > 5) std::cout << " ... (" << p.hsv.size() << ")";
    }
    std::cout << "\n";
  }
  std::cout << "  poles: --json lists every pole of every point\n";
  for (const auto& x : s.warnings) std::cout << "  warning: " << x.message << "\n";
  return 0;
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("file", a->file, "dataset or model file (.h5)")->required();
  sub.add_option("--singular-values", a->singular_values,
                 "print the N leading singular values of each point's X0")
      ->check(kNonNegative);
  sub.add_flag("--no-nan-check", a->no_nan_check, "skip the NaN/Inf scan of every array");
  return [a, &ctx]() {
    if (fileFormat(a->file) == "snaprom-model") return describeModel(a->file, ctx);
    const DatasetReader reader(a->file);
    const DatasetInfo& info = reader.info();
    if (!a->no_nan_check) reader.checkFinite(std::size_t(8) << 20, ctx.progress());
    nlohmann::json j;
    j["file"] = a->file;
    j["format"] = "snaprom-dataset";
    j["version"] = info.version;
    j["dt"] = info.dt;
    j["parameter_names"] = info.parameter_names;
    j["n_points"] = info.points.size();
    j["n_x"] = info.nx;
    j["n_u"] = info.nu;
    j["n_y"] = info.ny;
    j["n_rho"] = info.nrho;
    j["channels"] = {{"states", info.channels.states.size()},
                     {"inputs", info.channels.inputs},
                     {"outputs", info.channels.outputs}};
    j["attributes"] = info.attributes;
    const SnapshotOptions so = snapshotOptionsFromAttributes(info.attributes, nullptr);
    j["snapshot"] = {{"state_trim", toString(so.state_trim)},
                     {"input_trim", toString(so.input_trim)},
                     {"output_trim", toString(so.output_trim)},
                     {"output_lag", so.output_lag},
                     {"skip", so.skip}};
    j["nan_check"] = a->no_nan_check ? "skipped" : "passed";
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : info.points) {
      nlohmann::json pj = {{"id", p.id},
                           {"rho", std::vector<double>(p.rho.data(), p.rho.data() + p.rho.size())}};
      nlohmann::json runs = nlohmann::json::array();
      for (const auto& r : p.runs) runs.push_back(runJson(r));
      pj["runs"] = runs;
      nlohmann::json trim = nlohmann::json::array();
      if (p.trim) {
        if (p.trim->x.size()) trim.push_back("x");
        if (p.trim->u.size()) trim.push_back("u");
        if (p.trim->y.size()) trim.push_back("y");
      }
      pj["trim"] = trim;
      pj["model"] = p.has_model;
      if (!p.attributes.empty()) pj["attributes"] = p.attributes;
      pts.push_back(pj);
    }
    nlohmann::json sweeps = nlohmann::json::array();
    for (const auto& s : info.sweeps) sweeps.push_back(runJson(s));
    j["sweeps"] = sweeps;
    // Leading singular values of X0 per point (training runs; all runs with states if none).
    if (a->singular_values > 0) {
      nlohmann::json sv = nlohmann::json::object();
      std::size_t done = 0;
      const auto progress = ctx.progress();
      for (std::size_t i = 0; i < info.points.size(); ++i) {
        const PointInfo& p = info.points[i];
        std::vector<Trajectory> runs;
        for (const auto& r : p.runs)
          if (r.has_x && r.role == RunRole::training) runs.push_back(reader.readRun(r));
        if (runs.empty())
          for (const auto& r : p.runs)
            if (r.has_x) runs.push_back(reader.readRun(r));
        if (runs.empty()) continue;
        SnapshotOptions o = snapshotOptionsFromAttributes(info.attributes, &p.attributes);
        if (o.state_trim == TrimSource::file && (!p.trim || p.trim->x.size() == 0))
          o.state_trim = TrimSource::mean;
        if (o.input_trim == TrimSource::file && (!p.trim || p.trim->u.size() == 0))
          o.input_trim = TrimSource::zero;
        if (o.output_trim == TrimSource::file && (!p.trim || p.trim->y.size() == 0))
          o.output_trim = TrimSource::zero;
        const SnapshotSet s = SnapshotSet::build(runs, p.trim ? &*p.trim : nullptr, o, "points/" + p.id);
        const Eigen::VectorXd sigma = Eigen::BDCSVD<Eigen::MatrixXd>(s.X0).singularValues();
        const Eigen::Index n = std::min<Eigen::Index>(a->singular_values, sigma.size());
        sv[p.id] = {{"state_trim", toString(o.state_trim)},
                    {"pairs", s.pairs()},
                    {"values", std::vector<double>(sigma.data(), sigma.data() + n)}};
        pts[i]["singular_values"] = sv[p.id]["values"];
        reportProgress(progress, "singular values", ++done, info.points.size());
      }
      j["singular_values"] = sv;
    }
    j["points"] = pts;
    if (ctx.json) {
      printJson(j);
      return 0;
    }
    std::cout << a->file << ": snaprom dataset v" << info.version << ", dt = " << info.dt << " s\n";
    std::cout << "  grid: " << info.points.size() << " points";
    if (!info.parameter_names.empty()) {
      std::cout << " of (";
      for (std::size_t i = 0; i < info.parameter_names.size(); ++i)
        std::cout << (i ? ", " : "") << info.parameter_names[i];
      std::cout << ")";
    }
    std::cout << "\n  sizes: n_x = " << info.nx << ", n_u = " << info.nu << ", n_y = " << info.ny << "\n";
    if (!info.channels.inputs.empty()) {
      std::cout << "  inputs:";
      for (const auto& n : info.channels.inputs) std::cout << " " << n;
      std::cout << "\n";
    }
    if (!info.channels.outputs.empty()) {
      std::cout << "  outputs:";
      for (const auto& n : info.channels.outputs) std::cout << " " << n;
      std::cout << "\n";
    }
    std::cout << "  snapshot conventions: state trim " << toString(so.state_trim) << ", input trim "
              << toString(so.input_trim) << ", output trim " << toString(so.output_trim) << ", output lag "
              << so.output_lag << "\n";
    for (std::size_t i = 0; i < info.points.size(); ++i) {
      const auto& p = info.points[i];
      std::cout << "  " << p.id << "  rho = [" << vec(p.rho) << "]";
      for (const auto& r : p.runs)
        std::cout << "  " << r.name << " (" << toString(r.role) << ", " << r.samples << ")";
      if (p.trim) std::cout << "  trim";
      if (p.has_model) std::cout << "  model";
      std::cout << "\n";
      if (pts[i].contains("singular_values")) {
        std::cout << "      sigma(X0):";
        for (double s : pts[i]["singular_values"]) std::cout << " " << s;
        std::cout << "\n";
      }
    }
    for (const auto& s : info.sweeps)
      std::cout << "  sweep " << s.name << " (" << toString(s.role) << ", " << s.samples << ")\n";
    std::cout << "  NaN/Inf check: " << (a->no_nan_check ? "skipped" : "passed") << "\n";
    return 0;
  };
}

Registrar reg("info",
              "describe a dataset file (grid, sizes, runs, trims, NaN check, singular values) or a model "
              "file (method, order, grid, poles, spectral radius, HSVs, warnings)",
              setup);

}  // namespace
}  // namespace snaprom::cli
