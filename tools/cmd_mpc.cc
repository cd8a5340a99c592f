// `snaprom mpc --model M.h5 --case {lift,bending} -o OUT_DIR`: closed-loop MPC with the full-order
// built-in wing (seed 003 Sec. 4.4, docs/design.md §9); the scenario is documented in studies/mpc_scenario.h
// and written to <case>_summary.json. M.h5 is an LPV model (IOROM, BMD: seed 003 eq. (20)) or an aDMDc / DMDc
// bank (parallel members, interpolated outputs: mpc/bank_prediction.h). Writes OUT_DIR/<case>.csv, <case>.h5,
// <case>.svg (tracked output), <case>_input.svg and <case>_summary.json; prints J_CL and the factor
// J_CL(model) / J_CL(exact). `snaprom mpc --study [--dataset D.h5] -o OUT_DIR`: the Fig. 9 study
// (studies/mpc_study.h) on the given dataset or on the standard plant set generated in-process; report folder
// as `compare`.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "core/error.h"
#include "core/order_spec.h"
#include "io/atomic_file.h"
#include "io/dataset_file.h"
#include "lpv/model_file.h"
#include "rom/admdc_bank_file.h"
#include "report/report_writer.h"
#include "solvers/dataset_generator.h"
#include "stage_progress.h"
#include "studies/compare.h"
#include "studies/mpc_run_files.h"
#include "studies/mpc_scenario.h"
#include "studies/mpc_study.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string model, output, plant_config;
  MpcScenarioOptions scenario;
  // Tuning overrides as parsed (moved into scenario's optionals when given).
  int horizon = 0;
  double output_weight = 0.0, input_weight = 0.0, rate_weight = 0.0, disturbance_gain = 0.0,
         equivalence_horizon_factor = 1.5;
  bool no_exact = false, seeds_given = false, known_schedule = false, band_in_verdict = false;
  std::string disturbance = "", disturbance_residual = "";
  // --study
  bool study = false;
  std::string dataset, generator_config, methods = "admdc,iorom,bmd", orders = "6,8,10,14,20,30,40",
                                         cases = "lift,bending", seeds = "1,2,3";
};

nlohmann::json readJsonFile(const std::string& path) {
  nlohmann::json j = nlohmann::json::object();
  if (path.empty()) return j;
  std::ifstream in(path);
  if (!in) throw FileError(path, "", "cannot read");
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw FileError(path, "", std::string("not valid JSON: ") + e.what());
  }
  return j;
}

// One model in the closed loop (the original `snaprom mpc`).
int runSingle(const Args& a, Context& ctx) {
  if (a.model.empty()) throw OptionError("model", "\"\"", "--model M.h5 is required (or --study)");
  const ModelFileContent content = readModelFileContent(a.model);
  const bool bank = isBankMethod(content.lpv.method) && !content.bank.empty();
  const std::string method = content.lpv.method;
  AdmdcBank b;
  LpvModel model;
  if (bank) {
    b = bankFromContent(content, a.model);
  } else {
    model = readModelFile(a.model);
    if (!model.hasBasis())
      throw FileError(a.model, "basis/V", "the MPC needs the model basis to project the plant state");
  }
  const Eigen::Index nz = bank ? b.members.front().model.nz() : model.nz();
  ctx.info("assembling the wing at 16 speeds");
  InterpolatedWing plant(readJsonFile(a.plant_config));
  const Eigen::Index rows = bank ? b.members.front().Uhat.rows() : model.V.rows();
  const Eigen::Index nu = bank ? b.members.front().model.nu() : model.nu();
  if (rows != plant.nx() || nu != plant.nu())
    throw FileError(a.model, bank ? "bank/Uhat" : "basis/V",
                    std::to_string(rows) + " states / " + std::to_string(nu) +
                        " inputs, the wing has n_x = " + std::to_string(plant.nx()) +
                        ", n_u = " + std::to_string(plant.nu()) +
                        (bank && rows == 0 ? " (bank stored without bases: refit without --no-basis)" : ""));
  checkMpcSize(a.scenario.tuning().horizon, a.scenario.duration, plant.dt(), plant.nx(), plant.nu(),
               plant.ny());
  const MpcCase c = makeMpcCase(a.scenario, plant);
  ctx.info("closed loop with " + method + " (n_z = " + std::to_string(nz) +
           (bank ? ", bank of " + std::to_string(b.members.size()) + " members" : "") + ")");
  MpcRunExtras extras;
  const ClosedLoopResult res =
      bank ? runBankLoop(plant, b, c, &extras) : runLpvLoop(plant, model, c, &extras);
  ClosedLoopResult ref;
  if (!a.no_exact) {
    ctx.info("closed loop with the exact operators (n_z = " + std::to_string(plant.nx()) + ")");
    ref = runExactLoop(plant, plant.exactModel(), c);
  }
  std::filesystem::create_directories(a.output);
  const std::string base = (std::filesystem::path(a.output) / a.scenario.case_name).string();
  MpcRunRecord record;
  record.model_file = a.model;
  record.method = method;
  record.order = nz;
  record.bank_members = bank ? static_cast<int>(b.members.size()) : 0;
  record.estimate_ms = extras.estimate_ms;
  const ClosedLoopResult* exact = a.no_exact ? nullptr : &ref;
  writeMpcRunFiles(base, c, res, exact, record);
  const nlohmann::json j = mpcRunSummary(c, res, exact, record);
  if (ctx.json) {
    printJson(j);
  } else {
    std::cout << res.summary() << "\n";
    if (!a.no_exact)
      std::cout << "exact operators: " << ref.summary() << "\nJ_CL(" << method
                << ") / J_CL(exact) = " << res.J_CL / ref.J_CL << "\n";
  }
  return 0;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// The Fig. 9 study.
int runStudy(const Args& a, Context& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  MpcStudyOptions o;
  o.methods = methodsFromList(a.methods);
  o.orders = parseOrderSpec(a.orders);
  o.cases = splitList(a.cases);
  o.scenario = a.scenario;
  o.seeds.clear();
  for (const auto& sd : splitList(a.seeds)) {
    try {
      std::size_t used = 0;
      o.seeds.push_back(std::stoul(sd, &used));
      if (used != sd.size()) throw std::invalid_argument(sd);
    } catch (const std::exception&) {
      throw OptionError("seeds", sd, "expected comma-separated non-negative integers");
    }
  }
  if (o.scenario.preset == "seed" && !a.seeds_given) o.seeds = {a.scenario.seed};  // one run, as published
  o.exact = !a.no_exact;
  o.equivalence_horizon_factor = a.equivalence_horizon_factor;
  o.band_in_verdict = a.band_in_verdict;
  o.validate();
  const std::filesystem::path out(a.output);
  report::checkFolderPath(out);
  if (!a.dataset.empty() && !a.generator_config.empty())
    throw OptionError("generator-config", a.generator_config,
                      "give --dataset or --generator-config, not both");
  StageProgress stages(ctx.progress(), "mpc study", 3);
  Dataset d;
  std::string name;
  nlohmann::json wing = readJsonFile(a.plant_config);
  if (!a.dataset.empty()) {
    ReadOptions ro;
    ro.sweeps = false;
    ro.models = false;
    reportProgress(stages.stage("reading"), a.dataset, 0, 1);
    d = readDataset(a.dataset, ro);
    name = std::filesystem::path(a.dataset).filename().string();
    const auto it = d.attributes.find("generator_options");
    if (it != d.attributes.end() && a.plant_config.empty()) {
      const DatasetGeneratorOptions g = DatasetGeneratorOptions::fromJson(nlohmann::json::parse(it->second));
      if (g.plant != "wing")
        throw FileError(a.dataset, "generator_options",
                        "plant '" + g.plant + "': the MPC study needs the wing");
      wing = g.wing;
    } else if (it == d.attributes.end() && a.plant_config.empty()) {
      ctx.warn(a.dataset + ": no generator_options attribute; closing the loop with the REF wing");
    }
  } else {
    DatasetGeneratorOptions g;
    if (!a.generator_config.empty()) g = DatasetGeneratorOptions::fromJson(readJsonFile(a.generator_config));
    g.validation = false;  // the study needs training and Gramian runs only
    g.sweeps = false;
    if (g.plant != "wing") throw OptionError("generator-config", a.generator_config, "plant must be wing");
    if (!a.plant_config.empty() && !a.generator_config.empty())
      throw OptionError("plant-config", a.plant_config,
                        "the wing comes from --generator-config; give one of them");
    if (!a.plant_config.empty()) g.wing = wing;
    wing = g.wing;
    DatasetGeneratorResult gen = generateDataset(g, stages.stage("plant set"));
    for (const auto& w : gen.warnings) ctx.warn(w.message);
    d = std::move(gen.dataset);
    name = "built-in wing plant set (generated in-process)";
  }
  stages.next();
  reportProgress(stages.stage("wing"), "assembling the closed-loop plant", 0, 1);
  InterpolatedWing plant(wing);
  checkMpcSize(a.scenario.tuning().horizon, a.scenario.duration, plant.dt(), plant.nx(), plant.nu(),
               plant.ny());
  const MpcStudyResult r = runMpcStudy(d, plant, o, stages.stage("fits and closed loops"), name);
  stages.next();
  reportProgress(stages.stage("report"), "writing", 0, 1);
  report::Report rep = mpcStudyReport(r);
  rep.write(out);
  nlohmann::json j = mpcStudyJson(r);
  nlohmann::json& tm = j["seconds"];
  tm["total"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["report"] = (out / "report.html").string();
  report::writeFileAtomic(out / "study.json", j.dump(2) + "\n");
  stages.done();
  if (ctx.json) {
    printJson(j);
    return 0;
  }
  const report::Table& t = rep.tables().front();
  for (std::size_t c = 0; c < t.header.size(); ++c) std::cout << (c ? " | " : "") << t.header[c];
  std::cout << "\n";
  for (const auto& row : t.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) std::cout << (c ? " | " : "") << row[c];
    std::cout << "\n";
  }
  for (const auto& cn : o.cases) {
    std::cout << cn << ": normalised by " << (r.reference.count(cn) ? r.reference.at(cn) : "-");
    if (r.exact.count(cn) && r.best(cn))
      std::cout << "; best " << r.best(cn)->method << " " << r.best(cn)->order
                << " J_CL / J_CL(exact) = " << r.best(cn)->factor_exact << " (seed spread "
                << r.best(cn)->factor_spread << ")";
    if (const auto* b = r.find(cn, "bmd", 14); b && r.exact.count(cn))
      std::cout << "; bmd 14 J_CL / J_CL(exact) = " << b->factor_exact;
    if (r.exact.count(cn))
      std::cout << "; exact: input on the bound in " << 100.0 * r.exact.at(cn).bound_fraction
                << " % of steps";
    if (const auto v = r.verdict.find(cn); v != r.verdict.end())
      std::cout << (v->second.exact_lowest ? "; exact-operator MPC lowest J_CL"
                                           : "; WARNING exact-operator MPC not lowest: " + v->second.cause);
    std::cout << "\n";
  }
  for (const auto& s : r.skipped) std::cout << "skipped: " << s << "\n";
  std::cout << "report: " << (out / "report.html").string() << "  (" << std::fixed << std::setprecision(1)
            << tm["total"].get<double>() << " s)\n";
  return 0;
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("--model", a->model,
                 "model file (.h5) from snaprom fit (LPV or aDMDc bank), trained on the built-in wing");
  sub.add_option("--case", a->scenario.case_name, "lift or bending")
      ->check(CLI::IsMember({"lift", "bending"}));
  sub.add_option("-o,--output", a->output, "output folder (study: the report folder)")->required();
  sub.add_option("--backend", a->scenario.backend, "QP solver: own (default) or ceres")
      ->check(CLI::IsMember({"own", "ceres"}));
  sub.add_option("--preset", a->scenario.preset,
                 "MPC tuning: default (well-posed on the built-in wing) or seed (seed 003: N_c = 10, M = 10)")
      ->check(CLI::IsMember({"default", "seed"}));
  auto* horizon = sub.add_option("--horizon", a->horizon, "N_c (default preset 100, seed 003: 10)");
  sub.add_option("--duration", a->scenario.duration, "scenario length in s (default 6)");
  sub.add_option("--turbulence-sigma", a->scenario.turbulence_sigma,
                 "Dryden RMS gust velocity in m/s (default 0.1)");
  sub.add_option("--seed", a->scenario.seed, "turbulence seed")->check(kNonNegative);
  sub.add_option("--plant-config", a->plant_config, "wing configuration JSON (default: REF)");
  sub.add_flag("--no-exact", a->no_exact, "skip the reference MPC with the plant's exact operators");
  auto* known = sub.add_flag("--known-schedule", a->known_schedule,
                             "predict along the known speed schedule (default: frozen ρ)");
  auto* output_weight =
      sub.add_option("--output-weight", a->output_weight,
                     "N on the normalised tracked output (both presets: lift 1300, bending 13000)");
  auto* input_weight = sub.add_option("--input-weight", a->input_weight,
                                      "M on the normalised input (default preset 0, seed 10)");
  auto* rate_weight = sub.add_option("--rate-weight", a->rate_weight,
                                     "MΔ on the normalised input increments (default preset 100, seed 0.1)");
  auto* disturbance_gain =
      sub.add_option("--disturbance-gain", a->disturbance_gain,
                     "gain of the output-disturbance state, 0: off (default preset 0.1, seed 0)");
  sub.add_flag("--study", a->study,
               "the Fig. 9 study: fit every method at every order, both cases, J_CL normalised by BMD 40");
  sub.add_option("--dataset", a->dataset, "study: dataset of the wing (default: generate the standard set)");
  sub.add_option("--generator-config", a->generator_config,
                 "study: DatasetGeneratorOptions JSON for the in-process plant set (default: standard)");
  sub.add_option("--methods", a->methods, "study: comma-separated methods (default admdc,iorom,bmd)");
  sub.add_option("--orders", a->orders, "study: model orders (default 6,8,10,14,20,30,40)");
  sub.add_option("--cases", a->cases, "study: comma-separated cases (default lift,bending)");
  sub.add_option(
         "--disturbance", a->disturbance,
         "what the controller assumes for gust + turbulence over the horizon: hold (last value), dryden "
         "(conditional mean of the Dryden model) or preview (the true future)")
      ->check(CLI::IsMember({"preview", "hold", "dryden"}));
  sub.add_option(
         "--disturbance-residual", a->disturbance_residual,
         "innovation of the output-disturbance state: applied (the model driven by the applied inputs; "
         "zero for the exact operators) or prediction (the controller's own one-step prediction)")
      ->check(CLI::IsMember({"applied", "prediction"}));
  sub.add_option(
      "--equivalence-horizon-factor", a->equivalence_horizon_factor,
      "study: the exact-operator MPC also runs with this times N_c; its relative J_CL change is the "
      "practical-equivalence band (default 1.5; <= 1: no extra run)");
  sub.add_flag("--band-in-verdict", a->band_in_verdict,
               "study: a model beats the exact operators only beyond the measured band (default: the strict "
               "paired one-sided 95 % test, band 0)");
  auto* seeds =
      sub.add_option("--seeds", a->seeds,
                     "study: comma-separated turbulence seeds (default 1,2,3; preset seed: --seed only)");
  return [a, &ctx, horizon, output_weight, input_weight, rate_weight, disturbance_gain, seeds, known]() {
    if (known->count()) a->scenario.known_schedule = true;
    a->seeds_given = seeds->count() > 0;
    if (horizon->count()) a->scenario.horizon = a->horizon;
    if (output_weight->count()) a->scenario.output_weight = a->output_weight;
    if (input_weight->count()) a->scenario.input_weight = a->input_weight;
    if (rate_weight->count()) a->scenario.rate_weight = a->rate_weight;
    if (disturbance_gain->count()) a->scenario.disturbance_gain = a->disturbance_gain;
    if (!a->disturbance.empty()) a->scenario.disturbance = disturbanceModelFromString(a->disturbance);
    if (!a->disturbance_residual.empty()) a->scenario.applied_residual = a->disturbance_residual == "applied";
    a->scenario.validate();
    checkOutputFolder(a->output);
    checkMpcSize(a->scenario.tuning().horizon, a->scenario.duration, 0.0, 0, 1, 0);
    return a->study ? runStudy(*a, ctx) : runSingle(*a, ctx);
  };
}

Registrar reg(
    "mpc", "closed-loop MPC of the built-in wing with a reduced model (seed 003 Sec. 4.4); --study: Fig. 9",
    setup);

}  // namespace
}  // namespace snaprom::cli
