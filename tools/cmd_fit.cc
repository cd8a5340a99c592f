// `snaprom fit`: regress an LPV reduced model (BMD, IOROM) or a bank of local models (DMDc, aDMDc)
// from a dataset's training runs (docs/design.md §5, §11) and write model files (docs/design.md §2.3).
// With --orders A:B the factorizations are shared and one file per order is written:
// M.h5 → M_nz01.h5 … M_nz30.h5 (each a complete model file), plus a summary table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.h"
#include "core/communicator.h"
#include "core/error.h"
#include "core/memory_budget.h"
#include "core/order_spec.h"
#include "dmdc_cli_options.h"
#include "io/atomic_file.h"
#include "io/dataset_reader.h"
#include "io/memory_usage.h"
#include "lpv/lpv_diagnostics.h"
#include "lpv/model_file.h"
#include "studies/fit_dataset.h"
#include "rom/admdc_bank_file.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string method, orders, gramian = "automatic", interpolation = "linear", out_of_grid = "error";
  std::string input, output;
  int order = 0;
  bool algebraic = false, no_algebraic = false, no_basis = false, hsv_weighting = false;
  double hsv_threshold = 0.0;
  std::string role = "training";
  std::string memory_limit;
  bool out_of_core = false;
  long chunk_columns = 0;
  // Not "auto" by default: on FlexWing the data-chosen order is not better than 40
  // (docs/bmd_gramian_order.md).
  std::string gramian_order = "40";
  std::string stability = "check";
  double svd_tolerance = 1e-10;
  std::string svd_route = "automatic";
  std::string truncation_rule = "order_plus_offset";
  int truncation = 0, truncation_offset = 10;
};

std::string orderPath(const std::string& out, int nz, int width) {
  const std::filesystem::path p(out);
  char buf[32];
  std::snprintf(buf, sizeof buf, "_nz%0*d", width, nz);
  return (p.parent_path() / (p.stem().string() + buf + p.extension().string())).string();
}

struct Row {
  int nz = 0;
  double residual = 0, radius = 0;
  int unstable = 0;
  std::size_t warnings = 0;
  std::string file;
  double jump = 0;
  double sweep_radius = 0;
  int corrected = 0;
};

// --gramian-order: "auto" (-1) or an order >= 0.
int parseGramianOrder(const std::string& s) {
  if (s == "auto") return -1;
  std::size_t pos = 0;
  int v = -1;
  try {
    v = std::stoi(s, &pos);
  } catch (const std::exception&) {
    pos = 0;
  }
  if (pos != s.size() || v < 0) throw OptionError("gramian-order", s, "expected auto or an integer >= 0");
  return v;
}

Runner setup(CLI::App& sub, Context& ctx) {
  auto a = std::make_shared<Args>();
  sub.add_option("--method", a->method, "regressor: dmdc, admdc, iorom, bmd")
      ->check(CLI::IsMember({"dmdc", "admdc", "iorom", "bmd"}));
  sub.add_option("--order", a->order,
                 "reduced order n_z (bmd: 0 = from --hsv-threshold; admdc: 0 = Gavish-Donoho)")
      ->check(kNonNegative);
  sub.add_option("--orders", a->orders,
                 std::string("sweep of orders, one file per order (M_nzNN.h5): ") + orderSpecHelp());
  sub.add_option(
         "--gramian", a->gramian,
         "bmd Gramian source: automatic, runs, identified, model, impulse_identified (L_c from the "
         "impulse runs, L_o from the identified model; automatic takes it when there are impulse runs "
         "but no adjoint/initial-state runs)")
      ->check(CLI::IsMember({"automatic", "runs", "identified", "model", "impulse_identified"}));
  sub.add_flag("--algebraic", a->algebraic, "with the algebraic L, P terms (default for admdc, iorom, bmd)");
  sub.add_flag("--no-algebraic", a->no_algebraic, "without L, P (default for dmdc)");
  sub.add_flag("--no-basis", a->no_basis,
               "do not store the basis V / Uhat (smaller files; no lifted states)");
  sub.add_flag("--hsv-weighting", a->hsv_weighting,
               "bmd: weight the basis blocks by their HSVs (seed 002 eq. 25)");
  sub.add_option("--hsv-threshold", a->hsv_threshold,
                 "bmd with --order 0: keep HSVs above this fraction of the largest");
  sub.add_option("--interpolation", a->interpolation,
                 "interpolation stored in the model: linear, monotone_cubic")
      ->check(CLI::IsMember({"linear", "monotone_cubic", "pchip"}));
  sub.add_option("--out-of-grid", a->out_of_grid,
                 "out-of-grid policy stored in the model: error, clamp, extrapolate")
      ->check(CLI::IsMember({"error", "clamp", "extrapolate"}));
  sub.add_option("--role", a->role, "runs used for training (role)");
  sub.add_option("--memory-limit", a->memory_limit,
                 "peak memory target (e.g. 200M, 2G): iorom/bmd stream the runs from the file in chunks "
                 "(randomized SVD) when the in-memory fit would exceed it; peak RSS is reported");
  sub.add_flag("--out-of-core", a->out_of_core,
               "iorom/bmd: always stream the runs from the file (same Gramian source rule as in memory)");
  sub.add_option(
         "--svd-tolerance", a->svd_tolerance,
         "out of core, iterated POD route: stop when the a-posteriori subspace-angle estimate "
         "|[A v_i - s_i u_i]|_F / (s_k - s_k+1) is below this (default 1e-10: predictions within 1e-8 "
         "of the exact POD's)")
      ->check(CLI::Range(1e-15, 0.5));
  sub.add_option("--svd-route", a->svd_route,
                 "out of core POD: automatic (exact streamed TSQR when it fits under the limit, else "
                 "iterated), exact, iterated")
      ->check(CLI::IsMember({"automatic", "exact", "iterated"}));
  sub.add_option(
      "--gramian-order", a->gramian_order,
      "bmd with identified-model Gramians: order r_g of the IOROM identified at each point (default "
      "40, the seed authors' route); auto = chosen among 30:10:80 by leave-one-point-out prediction "
      "error of the fit (needs 3 grid points; else 40); 0 = max(n_z + 10, 40)");
  sub.add_option("--stability", a->stability,
                 "iorom/bmd: check (default: the frozen and the interpolated models on a fine sweep, "
                 "warnings where unstable), enforce (in memory: unstable local models get their "
                 "eigenvalues moved into the unit disc and G, L refitted), off")
      ->check(CLI::IsMember({"enforce", "check", "off"}));
  sub.add_option("--chunk-columns", a->chunk_columns,
                 "out of core: snapshot columns per chunk (0 = from --memory-limit)")
      ->check(kNonNegative);
  addTruncationOptions(sub, a->truncation_rule, a->truncation, a->truncation_offset);
  sub.add_option("input", a->input, "dataset file (.h5)")->required();
  sub.add_option("-o,--output", a->output, "model file (.h5)")->required();
  return [a, &ctx]() {
    if (a->method.empty()) throw OptionError("method", "\"\"", "--method dmdc|admdc|iorom|bmd is required");
    if (a->algebraic && a->no_algebraic)
      throw OptionError("algebraic", "both", "give --algebraic or --no-algebraic");
    if (a->order > 0 && !a->orders.empty())
      throw OptionError("orders", a->orders, "give --order or --orders, not both");
    // The library's rule (FitDatasetOptions::validate) in the CLI's words.
    if (a->order == 0 && a->orders.empty() && (a->method == "iorom" || a->method == "dmdc"))
      throw OptionError("order", "0", "--order N (N >= 1) or --orders A:B is required for " + a->method);
    if (a->order == 0 && a->orders.empty() && a->method == "bmd" && a->hsv_threshold <= 0.0)
      throw OptionError("order", "0", "bmd needs --order N, --orders A:B or --hsv-threshold F");
    FitDatasetOptions fo;
    fo.method = methodFromString(a->method);
    fo.order = a->order;
    if (!a->orders.empty()) fo.orders = parseOrderSpec(a->orders);
    if (a->algebraic || a->no_algebraic) fo.algebraic = a->algebraic;
    fo.bmd.hsv_weighting = a->hsv_weighting;
    fo.bmd.hsv_threshold = a->hsv_threshold;
    fo.dmdc.truncation_rule = dmdcTruncationFromString(a->truncation_rule);
    fo.dmdc.truncation = a->truncation;
    fo.dmdc.truncation_offset = a->truncation_offset;
    fo.gramians.source = gramianSourceFromString(a->gramian);
    if (fo.method == Method::bmd) {
      const int rg = parseGramianOrder(a->gramian_order);
      fo.gramians.identified.order = rg < 0 ? 40 : rg;
      fo.choose_gramian_order = rg < 0;
    }
    fo.role = runRoleFromString(a->role);
    fo.out_of_core = a->out_of_core;
    fo.memory_limit = a->memory_limit.empty() ? 0 : parseByteSize(a->memory_limit, "memory-limit");
    fo.streaming.chunk_columns = a->chunk_columns;
    fo.streaming.svd_tolerance = a->svd_tolerance;
    fo.streaming.svd_route = outOfCoreSvdRouteFromString(a->svd_route);
    fo.interpolation = interpolationFromString(a->interpolation);
    fo.out_of_grid = outOfGridFromString(a->out_of_grid);
    fo.stability = fitStabilityFromString(a->stability);
    fo.bank_basis = !a->no_basis;
    fo.dataset_name = a->input;
    fo.communicator = &worldCommunicator();  // under mpirun: distributed by state rows
    fo.validate();
    const std::vector<int>& orders = fo.orders;
    checkOutputPath(a->output, {a->input});
    const DatasetReader reader(a->input);
    checkOrdersWithinStates(orders.empty() ? std::vector<int>{a->order} : orders, reader.info().nx, a->input,
                            orders.empty() ? "order" : "orders");
    if (fo.memory_limit == 0 && !fo.out_of_core) ctx.info("reading " + a->input);
    FitDatasetResult fit = fitDataset(a->input, fo, ctx.progress());
    if (fit.idle_rank) return 0;  // mpirun: rank 0 writes the files and prints
    for (const auto& n : fit.notes) ctx.info(n);
    for (const auto& w : fit.warnings) ctx.warn(w.message);
    const bool stream = fit.out_of_core;
    const std::size_t limit = fo.memory_limit;
    const nlohmann::json& opts = fit.options;
    OutOfCoreReport& ooc_report = fit.streaming;

    const int width = orders.empty() ? 0 : static_cast<int>(std::to_string(orders.back()).size());
    const std::string created = std::string("snaprom ") + SNAPROM_VERSION + " fit";
    const ModelChannels channels = modelChannels(reader, fo.role);
    std::vector<Row> rows;
    ModelWriteOptions wo;
    wo.write_basis = !a->no_basis;
    wo.inputs = {a->input};
    OutputTransaction sweep;  // the model files appear together or not at all
    for (auto& f : fit.models) {
      const LpvModel& m = f.content.lpv;
      const RomResult& r = f.result;
      const bool bank = !f.content.bank.empty() || isBankMethod(m.method);
      Row row;
      row.nz = r.order;
      row.file = orders.empty() ? a->output : orderPath(a->output, r.order, width);
      for (double v : r.regression_residual)
        row.residual = (std::isnan(v) || v > row.residual) ? v : row.residual;  // a NaN stays visible
      const Warnings stab = f.stability ? f.stability->warnings : Warnings{};
      if (f.stability) {
        row.sweep_radius = f.stability->max_sweep_radius;
        row.corrected = static_cast<int>(f.stability->corrected_points.size());
      }
      if (!bank && !m.points.empty()) {
        for (const auto& p : m.points) {
          const double v = lpvSpectralRadius(p.F);
          row.radius = std::max(row.radius, v);
          row.unstable += v > 1.0 + 1e-9;
        }
      } else {
        for (double v : r.spectral_radius) {
          row.radius = std::max(row.radius, v);
          row.unstable += v > 1.0 + 1e-9;
        }
      }
      row.warnings = r.warnings.size() + stab.size();
      for (const auto& w : stab) ctx.warn("n_z = " + std::to_string(r.order) + ": " + w.message);
      if (!bank) row.jump = diagnose(m).max_relative_jump;
      f.content.channels = channels;
      f.content.created_by = created;
      writeModelFile(f.content, row.file, wo);
      for (const auto& w : r.warnings)
        if (w.code != "not_lpv" || rows.empty())
          ctx.warn("n_z = " + std::to_string(r.order) + ": " + w.message);
      rows.push_back(row);
    }
    sweep.commit();

    ooc_report.peak_rss_bytes = peakRssBytes();  // after the model files are written
    if (ctx.json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& r : rows)
        j.push_back({{"order", r.nz},
                     {"file", r.file},
                     {"max_regression_residual", r.residual},
                     {"max_spectral_radius", r.radius},
                     {"unstable_points", r.unstable},
                     {"max_neighbour_jump", r.jump},
                     {"max_sweep_spectral_radius", r.sweep_radius},
                     {"stability_corrected_points", r.corrected},
                     {"warnings", r.warnings}});
      nlohmann::json mem = {{"path", fit.distributed ? "distributed"
                                     : stream        ? "out_of_core"
                                                     : "in_memory"},
                            {"memory_limit_bytes", limit},
                            {"peak_rss_bytes", ooc_report.peak_rss_bytes}};
      if (opts.contains("gramian")) {
        mem["gramian_source"] = opts["gramian"];
        mem["gramian_reason"] = opts["gramian_reason"];
        if (opts.contains("gramian_order")) mem["gramian_order"] = opts["gramian_order"];
        if (opts.contains("gramian_order_choice")) mem["gramian_order_choice"] = opts["gramian_order_choice"];
      }
      if (fit.distributed) {
        mem["ranks"] = fit.distribution.ranks;
        mem["rank0_rows"] = fit.distribution.row_count;
        mem["rank0_collectives"] = fit.distribution.reductions;
        mem["rank0_reduced_doubles"] = fit.distribution.reduced_doubles;
      }
      if (stream) {
        mem["pod_route"] = ooc_report.svd_route;
        if (!ooc_report.svd_route.empty()) {
          mem["pod_passes"] = ooc_report.svd_passes;
          mem["pod_converged"] = ooc_report.svd_converged;
          if (ooc_report.svd_route == "iterated") {
            mem["pod_residual_estimate"] = ooc_report.svd_residual;
            mem["svd_tolerance"] = a->svd_tolerance;
          }
        }
        if (!ooc_report.gramian_source.empty()) {
          mem["gramian_run_passes"] = ooc_report.gramian_run_passes;
          mem["factor_passes"] = ooc_report.factor_passes;
          mem["row_block_rows"] = ooc_report.row_block_rows;
        }
        mem["chunk_columns"] = ooc_report.chunk_columns;
        mem["dataset_state_bytes"] = ooc_report.dataset_bytes;
        mem["passes"] = ooc_report.passes;
        mem["baseline_rss_bytes"] = ooc_report.baseline_bytes;
      }
      printJson({{"method", a->method}, {"algebraic", opts["algebraic"]}, {"models", j}, {"memory", mem}});
    } else {
      std::printf("%-5s %-14s %-14s %-9s %-12s %-12s %-9s %-8s %s\n", "n_z", "residual(max)", "spec.radius",
                  "unstable", "sweep.radius", "jump(max)", "corrected", "warnings", "file");
      for (const auto& r : rows)
        std::printf("%-5d %-14.4e %-14.6f %-9d %-12.6f %-12.4g %-9d %-8zu %s\n", r.nz, r.residual, r.radius,
                    r.unstable, r.sweep_radius, r.jump, r.corrected, r.warnings, r.file.c_str());
      if (opts.contains("gramian"))
        std::printf("Gramians: %s (%s)\n", opts["gramian"].get<std::string>().c_str(),
                    opts["gramian_reason"].get<std::string>().c_str());
      if (opts.contains("gramian_order_choice"))
        std::printf("Gramian order: %s\n", opts["gramian_order_choice"].get<std::string>().c_str());
      if (fit.distributed)
        std::printf("route: distributed; %s\n", fit.distribution.summary().c_str());
      else if (stream)
        std::printf("route: out of core; %s\n", ooc_report.summary().c_str());
      else
        std::printf("route: in memory; peak RSS %s%s\n", formatBytes(ooc_report.peak_rss_bytes).c_str(),
                    limit > 0 ? (" (limit " + formatBytes(limit) + ")").c_str() : "");
    }
    return 0;
  };
}

Registrar reg("fit", "fit a reduced model (dmdc, admdc, iorom, bmd) to a dataset and write model file(s)",
              setup);

}  // namespace
}  // namespace snaprom::cli
