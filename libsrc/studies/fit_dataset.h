#pragma once
// One regressor (DMDc, aDMDc, IOROM, BMD) fitted to a dataset's runs, as `snaprom fit` and
// snaprom.fit do it: the method dispatch, the Gramian source of BMD (and the choice of the identified
// order r_g), the in-memory or out-of-core route (rom/out_of_core.h) under a memory limit, and the
// finishing of each model (dt, interpolation and out-of-grid policy, options record, per-point
// diagnostics, the LPV stability check). The caller writes or wraps the models.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/communicator.h"
#include "core/diagnostics.h"
#include "core/progress.h"
#include "gramian/dataset_gramians.h"
#include "io/dataset_reader.h"
#include "lpv/model_file.h"
#include "rom/admdc.h"
#include "rom/bmd.h"
#include "rom/distributed_fit.h"
#include "rom/dmdc.h"
#include "rom/iorom.h"
#include "rom/lpv_stability.h"
#include "rom/out_of_core.h"
#include "studies/method_sweep.h"

namespace snaprom {

enum class FitStability {
  off,
  check,    // the frozen and interpolated models on a fine sweep; warnings where unstable
  enforce,  // in memory: unstable local models moved into the unit disc, G, L refitted (else check)
};
const char* toString(FitStability s);
FitStability fitStabilityFromString(const std::string& s);  // off|check|enforce

struct FitDatasetOptions {
  Method method = Method::bmd;
  // One fit of `order`, or (non-empty `orders`) a sweep sharing the factorizations. Order 0 means
  // bmd: from bmd.hsv_threshold; admdc: Gavish-Donoho; it is refused for iorom and dmdc.
  int order = 0;
  std::vector<int> orders;
  // The algebraic L, P terms; unset: on except for dmdc.
  std::optional<bool> algebraic;
  // Per-method options; their `order` and `algebraic` are set from the fields above.
  DmdcOptions dmdc;
  IoromOptions iorom;
  BmdOptions bmd;
  // BMD Gramian source; identified.nz_hint is set from the largest order.
  DatasetGramianOptions gramians;
  // BMD with identified-model Gramians, in memory: choose r_g among the candidates by the
  // leave-one-point-out prediction error of the fit (rom/bmd_gramian_choice.h) instead of
  // gramians.identified.order. Not done out of core or with order 0 (notes say so).
  bool choose_gramian_order = false;
  RunRole role = RunRole::training;
  // IOROM, BMD: stream the runs from the file; memory_limit > 0 also streams when the in-memory fit
  // would need more (and refuses the methods without an out-of-core path).
  bool out_of_core = false;
  std::size_t memory_limit = 0;
  OutOfCoreOptions streaming;  // snapshot, role and memory_limit are set by fitDataset
  // Stored in the models.
  Interpolation interpolation = Interpolation::linear;
  OutOfGrid out_of_grid = OutOfGrid::error;
  FitStability stability = FitStability::off;
  bool bank_basis = true;    // banks: keep the members' bases Uhat (lifted states)
  std::string dataset_name;  // recorded in each model's options record
  // Under mpirun (core/communicator.h; null or a serial communicator: one process): IOROM and BMD
  // are fitted distributed by state rows (rom/distributed_fit.h), every rank reading its own rows;
  // the models are returned on rank 0 only. DMDc/aDMDc run on rank 0 alone. Not with out_of_core.
  const Communicator* communicator = nullptr;
  void validate() const;
};

struct FittedModel {
  ModelFileContent content;  // lpv (and for banks the members); channels and created_by left empty
  RomResult result;
  std::optional<LpvStabilityReport> stability;  // LPV models with stability != off
};

struct FitDatasetResult {
  std::vector<FittedModel> models;  // one per order, ascending
  bool sweep = false;               // `orders` was given
  bool out_of_core = false;         // the route taken
  double dt = 0.0;
  // The options record shared by the models (each model's adds its "order"): method, algebraic,
  // dataset, role, snapshot conventions, and for BMD gramian, gramian_reason, gramian_order and
  // gramian_order_choice when they apply.
  nlohmann::json options;
  OutOfCoreReport streaming;       // filled on the out-of-core route
  bool distributed = false;        // the distributed route (FitDatasetOptions::communicator)
  DistributedReport distribution;  // filled on the distributed route
  bool idle_rank = false;          // a rank other than 0 of a distributed run: no models here
  Warnings warnings;               // of the Gramians, the r_g choice and the sweep (not per model)
  std::vector<std::string> notes;  // route and Gramian decisions, for the caller to show
};

// Fits from the dataset file `path` (read into memory or streamed).
FitDatasetResult fitDataset(const std::string& path, const FitDatasetOptions& options,
                            const Progress& progress = {});
// Channel names, units and the outputs' range of a dataset file's runs with `role`, as stored in the
// model files `snaprom fit` writes and used as the error scale by `simulate`
// (studies/error_metrics.h). Reads only the outputs y of those runs.
ModelChannels modelChannels(const DatasetReader& reader, RunRole role = RunRole::training);

// Fits in memory from a loaded dataset (out_of_core and memory_limit need the file: OptionError).
FitDatasetResult fitDataset(const Dataset& dataset, const FitDatasetOptions& options,
                            const Progress& progress = {});

}  // namespace snaprom
