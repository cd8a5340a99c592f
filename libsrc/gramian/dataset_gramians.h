#pragma once
// Gramian factors for every grid point of a dataset, choosing the source the way a user expects
// (issue 4, docs/design.md §4): the dataset's own impulse runs (controllability) and adjoint or
// initial-state runs (observability) when every point has them; otherwise an IOROM model
// identified at each point with the seed authors' settings (order 40, POD of that point's X0, L left
// out of the Gramians), so that BMD on their files reproduces their method; or the stored exact
// operators (points/<id>/model).
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/snapshot_set.h"
#include "gramian/gramian_factors.h"
#include "gramian/impulse_gramian.h"
#include "gramian/initial_state_gramian.h"
#include "gramian/model_gramian.h"

namespace snaprom {

// impulse_identified: L_c from the impulse runs, L_o from the identified model (issue 16: a data set
// with impulse runs but no adjoint or initial-state runs).
enum class GramianSource { automatic, runs, identified, model, impulse_identified };
const char* toString(GramianSource s);
GramianSource gramianSourceFromString(
    const std::string& s);  // automatic|runs|identified|model|impulse_identified

struct DatasetGramianOptions {
  GramianSource source = GramianSource::automatic;
  ImpulseGramianOptions impulse;             // L_c from impulse runs (and L_o from adjoint runs)
  InitialStateGramianOptions initial_state;  // L_o from initial-state runs (Lall et al.)
  IdentifiedGramianOptions identified;       // the authors' route (order 40)
  ModelGramianOptions model;                 // exact operators
  void validate() const;
};

struct DatasetGramians {
  std::vector<GramianFactors> points;             // in dataset point order
  GramianSource used = GramianSource::automatic;  // the source actually used
  std::string reason;                             // why that source (for reports)
  Warnings warnings;                              // per-point warnings, prefixed with the point id
};

// `snapshots[j]` are the training snapshot sets of dataset.points[j] (their trims are used as x̄
// and ȳ of the perturbation runs when the file stores none). Throws InputError when an explicit
// source is unavailable (naming the point and the missing runs / model), NumericalError when an
// identified model is unstable.
DatasetGramians gramiansForDataset(const Dataset& dataset, const std::vector<SnapshotSet>& snapshots,
                                   const DatasetGramianOptions& options = {});

// True when every point has impulse runs and adjoint or initial-state runs with states.
bool datasetHasGramianRuns(const Dataset& dataset);
// True when every point has impulse runs with states.
bool datasetHasImpulseRuns(const Dataset& dataset);

// chooseGramianSource applied to `dataset` (what gramiansForDataset will use).
struct GramianChoice;
GramianChoice gramianSourceForDataset(const Dataset& dataset, const DatasetGramianOptions& options);

// L_c of every point from its impulse runs (compressed to at most n_x columns), as the runs and
// impulse_identified sources take it. Throws InputError naming a point without impulse runs.
std::vector<Eigen::MatrixXd> impulseFactorsForDataset(const Dataset& dataset,
                                                      const std::vector<SnapshotSet>& snapshots,
                                                      const DatasetGramianOptions& options = {});

// The Gramian source rule (the one place deciding it, for the in-memory fit and the out-of-core
// fit of rom/out_of_core.h alike): an explicit request is kept; `automatic` takes the runs when
// every point has impulse runs and adjoint or initial-state runs with states
// (`every_point_has_runs`), else impulse_identified when every point has impulse runs
// (`every_point_has_impulse_runs`), else the identified model of order `identified_order`
// (0: chosen from the data, rom/bmd_gramian_choice.h).
struct GramianChoice {
  GramianSource used = GramianSource::identified;
  std::string reason;
};
GramianChoice chooseGramianSource(GramianSource requested, bool every_point_has_runs, int identified_order,
                                  bool every_point_has_impulse_runs = false);

// Which runs give a point's observability factor under --gramian runs: adjoint runs when it has
// adjoint runs and all of them have states, else initial-state runs (same rule in and out of core).
enum class ObservabilityRuns { adjoint, initial_state, none };
// `roles_with_states`: (role, has states) of every run of the point.
ObservabilityRuns observabilityRunsOf(const std::vector<std::pair<RunRole, bool>>& roles_with_states);
// Impulse runs with states and adjoint / initial-state runs with states (the rule above).
bool pointHasGramianRuns(const std::vector<std::pair<RunRole, bool>>& roles_with_states);

}  // namespace snaprom
