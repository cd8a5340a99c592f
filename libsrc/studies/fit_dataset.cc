#include "studies/fit_dataset.h"

#include <algorithm>
#include <memory>

#include "core/error.h"
#include "io/dataset_file.h"
#include "io/dataset_reader.h"
#include "io/memory_usage.h"
#include "io/snapshot_conventions.h"
#include "rom/admdc_bank_file.h"
#include "rom/bmd_gramian_choice.h"
#include "studies/error_metrics.h"

namespace snaprom {

const char* toString(FitStability s) {
  switch (s) {
    case FitStability::off:
      return "off";
    case FitStability::check:
      return "check";
    case FitStability::enforce:
      return "enforce";
  }
  return "off";
}

FitStability fitStabilityFromString(const std::string& s) {
  if (s == "off") return FitStability::off;
  if (s == "check") return FitStability::check;
  if (s == "enforce") return FitStability::enforce;
  throw OptionError("stability", s, "expected off, check or enforce");
}

void FitDatasetOptions::validate() const {
  const std::string m = toString(method);
  if (order < 0) throw OptionError("order", std::to_string(order), "must be >= 0");
  if (orders.empty() && order == 0 && (method == Method::iorom || method == Method::dmdc))
    throw OptionError("order", "0", m + " needs an order N >= 1 or a sweep of orders");
  if (orders.empty() && order == 0 && method == Method::bmd && !(bmd.hsv_threshold > 0))
    throw OptionError("order", "0", "bmd needs an order, a sweep of orders or an HSV threshold");
  const bool can_stream = method == Method::iorom || method == Method::bmd;
  if (out_of_core && !can_stream) throw OptionError("out-of-core", m, "only iorom and bmd have an out-of-core path");
}

namespace {

struct Fits {
  std::vector<std::pair<LpvModel, RomResult>> lpv;
  std::vector<AdmdcFit> banks;
};

template <typename Sweep>
void take(Sweep& s, Fits& fits, Warnings& shared) {
  shared.insert(shared.end(), s.warnings.begin(), s.warnings.end());
  for (auto& f : s.fits) fits.lpv.emplace_back(std::move(f.model), std::move(f.result));
}

// `reader` is set when the runs are streamed or a memory limit must be checked; `loaded` is the
// dataset in memory (read from `path` here when null and the fit runs in memory).
FitDatasetResult fitImpl(const std::string& path, const Dataset* loaded, const FitDatasetOptions& options,
                         const Progress& progress) {
  options.validate();
  const FitDatasetOptions& a = options;
  const std::string method = toString(a.method);
  const bool algebraic = a.algebraic.value_or(a.method != Method::dmdc);
  const bool can_stream = a.method == Method::iorom || a.method == Method::bmd;
  FitDatasetResult out;
  out.sweep = !a.orders.empty();
  std::vector<int> want = a.orders;
  if (out.sweep) {
    std::sort(want.begin(), want.end());
    want.erase(std::unique(want.begin(), want.end()), want.end());
  } else {
    want = {a.order};
  }

  // Under mpirun: iorom and bmd by state rows on every rank; the other methods on rank 0 alone.
  const Communicator* comm = a.communicator;
  const bool distributed = comm && comm->distributed() && can_stream;
  if (distributed && a.out_of_core)
    throw CollectiveError("fit --out-of-core: under mpirun the fit is distributed by state rows (each rank "
                          "holds its rows in memory); leave out --out-of-core");
  if (comm && comm->distributed() && !can_stream && comm->rank() != 0) {
    out.idle_rank = true;
    return out;
  }
  out.distributed = distributed;

  std::unique_ptr<DatasetReader> reader;
  bool stream = a.out_of_core;
  if ((stream || a.memory_limit > 0) && path.empty())
    throw OptionError("out_of_core", stream ? "true" : "memory_limit",
                      "streaming fits read the dataset file: pass its path instead of a dataset");
  if (stream || a.memory_limit > 0 || distributed) {
    reader = std::make_unique<DatasetReader>(path);
    if (a.memory_limit > 0 && !stream && !distributed) {
      const std::size_t need = currentRssBytes() + inMemoryFitBytes(*reader, a.role);
      if (need > a.memory_limit) {
        if (!can_stream)
          throw InputError("fit " + method + ": the in-memory fit needs ~" + formatBytes(need) +
                           " > the memory limit " + formatBytes(a.memory_limit) +
                           " and only iorom and bmd have an out-of-core path");
        stream = true;
        out.notes.push_back("in-memory fit would need ~" + formatBytes(need) + " > " +
                            formatBytes(a.memory_limit) + ": fitting out of core");
      }
    }
  }
  if (stream && a.method == Method::bmd && !out.sweep && a.order == 0)
    throw OptionError("order", "0", "the out-of-core bmd fit needs an order or a sweep of orders");
  out.out_of_core = stream;

  Dataset read;
  const Dataset* ds = loaded;
  if (!stream && !distributed && !ds) {
    ReadOptions ro;
    ro.sweeps = false;
    ro.models = a.method == Method::bmd;
    read = readDataset(path, ro);
    ds = &read;
  }
  const bool from_reader = stream || distributed;
  const SnapshotOptions so = from_reader ? snapshotOptionsFromAttributes(reader->info().attributes, nullptr)
                                         : snapshotOptionsFromAttributes(ds->attributes, nullptr);
  out.dt = from_reader ? reader->info().dt : ds->dt;
  RomData data;
  if (!from_reader) data = RomData::fromDataset(*ds, so, a.role);
  DistributedFitOptions dopt;
  dopt.snapshot = so;
  dopt.role = a.role;
  OutOfCoreOptions ooc = a.streaming;
  ooc.memory_limit = a.memory_limit;
  ooc.snapshot = so;
  ooc.role = a.role;

  nlohmann::json& opts = out.options;
  opts = {{"method", method},
          {"algebraic", algebraic},
          {"dataset", a.dataset_name.empty() ? path : a.dataset_name},
          {"role", toString(a.role)},
          {"snapshot",
           {{"state_trim", toString(so.state_trim)},
            {"input_trim", toString(so.input_trim)},
            {"output_trim", toString(so.output_trim)},
            {"output_lag", so.output_lag},
            {"skip", so.skip}}}};
  Fits fits;
  Warnings& shared = out.warnings;
  const std::string stage = "fit " + method;
  reportProgress(progress, stage, 0, 2);
  if (a.method == Method::iorom) {
    IoromOptions o = a.iorom;
    o.order = want.front();
    o.algebraic = algebraic;
    reportProgress(progress, stage, 1, 2);
    if (distributed) {
      RomSweep s = fitIoromDistributed(*comm, path, o, want, dopt, &out.distribution);
      take(s, fits, shared);
    } else if (stream) {
      RomSweep s = fitIoromOutOfCore(*reader, o, want, ooc, &out.streaming);
      take(s, fits, shared);
    } else if (!out.sweep) {
      RomFit f = fitIorom(data, o);
      fits.lpv.emplace_back(std::move(f.model), std::move(f.result));
    } else {
      RomSweep s = fitIoromSweep(data, o, want);
      take(s, fits, shared);
    }
  } else if (a.method == Method::bmd) {
    BmdOptions o = a.bmd;
    o.order = want.front();
    o.algebraic = algebraic;
    opts["hsv_weighting"] = o.hsv_weighting;
    DatasetGramianOptions go = a.gramians;
    go.identified.nz_hint = *std::max_element(want.begin(), want.end());
    if (distributed) {
      reportProgress(progress, stage, 1, 2);
      RomSweep s = fitBmdDistributed(*comm, path, o, go, want, dopt, &out.distribution);
      out.notes.push_back("gramians: " + out.distribution.gramian_source + " (" +
                          out.distribution.gramian_reason + "; distributed)");
      opts["gramian"] = out.distribution.gramian_source;
      opts["gramian_reason"] = out.distribution.gramian_reason;
      take(s, fits, shared);
    } else if (stream) {
      if (a.choose_gramian_order)
        opts["gramian_order_choice"] = "out of core: r_g = " + std::to_string(go.identified.order) +
                                       " (not chosen from the data out of core)";
      reportProgress(progress, stage, 1, 2);
      RomSweep s = fitBmdOutOfCore(*reader, o, go, want, ooc, &out.streaming);
      out.notes.push_back("gramians: " + out.streaming.gramian_source + " (" + out.streaming.gramian_reason +
                          "; out of core)");
      opts["gramian"] = out.streaming.gramian_source;
      opts["gramian_reason"] = out.streaming.gramian_reason;
      take(s, fits, shared);
    } else {
      const GramianChoice src = gramianSourceForDataset(*ds, go);
      const bool identified =
          src.used == GramianSource::identified || src.used == GramianSource::impulse_identified;
      if (a.choose_gramian_order && identified) {
        if (want.front() == 0) {
          opts["gramian_order_choice"] = "r_g = " + std::to_string(go.identified.order) +
                                         ": not chosen with order 0 (HSV threshold)";
        } else {
          std::vector<Eigen::MatrixXd> lc;
          if (src.used == GramianSource::impulse_identified) lc = impulseFactorsForDataset(*ds, data.points, go);
          BmdOptions ob = a.bmd;  // the orders come from `want`
          ob.algebraic = algebraic;
          reportProgress(progress, "choosing the Gramian order", 0, 1);
          const GramianOrderChoice c =
              chooseIdentifiedGramianOrder(data, want, ob, go.identified, {}, lc.empty() ? nullptr : &lc);
          go.identified.order = c.order;
          shared.insert(shared.end(), c.warnings.begin(), c.warnings.end());
          out.notes.push_back(c.summary());
          opts["gramian_order_choice"] = c.summary();
        }
      }
      if (identified) opts["gramian_order"] = go.identified.order;
      const DatasetGramians g = gramiansForDataset(*ds, data.points, go);
      out.notes.push_back("gramians: " + std::string(toString(g.used)) + " (" + g.reason + ")");
      shared.insert(shared.end(), g.warnings.begin(), g.warnings.end());
      opts["gramian"] = toString(g.used);
      opts["gramian_reason"] = g.reason;
      reportProgress(progress, stage, 1, 2);
      if (!out.sweep) {
        RomFit f = fitBmd(data, g.points, o);
        fits.lpv.emplace_back(std::move(f.model), std::move(f.result));
      } else {
        RomSweep s = fitBmdSweep(data, g.points, o, want);
        take(s, fits, shared);
      }
    }
  } else {
    DmdcOptions o = a.dmdc;
    o.order = want.front();
    o.algebraic = algebraic;
    reportProgress(progress, stage, 1, 2);
    if (!out.sweep) {
      fits.banks.push_back(fitAdmdc(data, o));
    } else {
      AdmdcSweep s = fitAdmdcSweep(data, o, want);
      shared.insert(shared.end(), s.warnings.begin(), s.warnings.end());
      for (auto& f : s.fits) fits.banks.push_back(std::move(f));
    }
  }
  reportProgress(progress, stage, 2, 2);
  if (distributed && comm->rank() != 0) {  // rank 0 holds the gathered models
    out.idle_rank = true;
    out.models.clear();
    return out;
  }

  auto finish = [&](LpvModel& m, RomResult& r, ModelFileContent content, bool bank) {
    if (m.dt == 0.0) m.dt = out.dt;
    m.interpolation = a.interpolation;
    m.out_of_grid = a.out_of_grid;
    nlohmann::json oj = opts;
    oj["order"] = r.order;
    m.options_json = oj.dump();
    annotatePointDiagnostics(m, r);
    FittedModel fm;
    if (!bank && a.stability != FitStability::off) {
      LpvStabilityOptions so_stab;
      so_stab.enforce =  // out of core and distributed: the runs are not in memory
          a.stability == FitStability::enforce && !stream && !distributed;
      fm.stability = so_stab.enforce ? enforceLpvStability(m, data, so_stab) : checkLpvStability(m, so_stab);
      for (auto& p : m.points) p.diagnostics["spectral_radius"] = lpvSpectralRadius(p.F);
    }
    content.lpv = std::move(m);
    fm.content = std::move(content);
    fm.result = std::move(r);
    out.models.push_back(std::move(fm));
  };
  for (auto& [m, r] : fits.lpv) finish(m, r, {}, false);
  for (auto& f : fits.banks) {
    ModelFileContent c = bankContent(f, a.bank_basis);
    finish(f.model, f.result, std::move(c), true);
  }
  return out;
}

}  // namespace

ModelChannels modelChannels(const DatasetReader& r, RunRole role) {
  ModelChannels c;
  const Channels& ch = r.info().channels;
  c.inputs = ch.inputs;
  c.outputs = ch.outputs;
  c.input_units = ch.input_units;
  c.output_units = ch.output_units;
  c.parameter_units = ch.parameter_units;
  for (const auto& p : r.info().points) {
    std::vector<Eigen::MatrixXd> ys;
    for (const auto& run : p.runs)
      if (run.role == role && run.has_y) ys.push_back(r.readSamples(run, 'y', 0, run.samples));
    raiseToPeakToPeak(c.output_range, ys);
  }
  return c;
}

FitDatasetResult fitDataset(const std::string& path, const FitDatasetOptions& options, const Progress& progress) {
  return fitImpl(path, nullptr, options, progress);
}

FitDatasetResult fitDataset(const Dataset& dataset, const FitDatasetOptions& options, const Progress& progress) {
  return fitImpl({}, &dataset, options, progress);
}

}  // namespace snaprom
