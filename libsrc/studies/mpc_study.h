#pragma once
// The closed-loop study of seed 003 Fig. 9 (`snaprom mpc --study`): every method fitted at every
// order on one dataset of the built-in wing, each model used as the MPC prediction model in the
// closed loop of studies/mpc_scenario.h for the lift and the bending case, J_CL normalised per case
// by J_CL of BMD at n_z = 40 (the seed's normalisation; when BMD 40 is not available, by the
// highest BMD order fitted, else the highest order of the first method, and the report says so).
// The MPC with the plant's exact operators gives the factor J_CL(model) / J_CL(exact); every loop
// is repeated over turbulence seeds, and a model is said to beat the exact operators only beyond
// the seed spread of that factor, with the likely cause (limit cycle, constraint activity). The
// N_c-step prediction error of each model along its loop stands beside J_CL. Orders a method
// cannot fit are skipped and listed.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/diagnostics.h"
#include "core/progress.h"
#include "report/report_writer.h"
#include "studies/method_sweep.h"
#include "studies/mpc_scenario.h"

namespace snaprom {

struct MpcStudyOptions {
  std::vector<Method> methods = {Method::admdc, Method::iorom, Method::bmd};
  std::vector<int> orders = {6, 8, 10, 14, 20, 30, 40};
  std::vector<std::string> cases = {"lift", "bending"};
  MpcScenarioOptions scenario;  // case_name and seed are set per run; preset: the tuning
  // Turbulence seeds: every closed loop is repeated per seed (paired: every controller sees the same
  // turbulence); J_CL is the mean, and a model is said to beat the exact-operator MPC only when the
  // one-sided 95 % upper confidence bound of its mean paired factor J_CL(model)/J_CL(exact) (Student t
  // over the seeds) lies below 1 − band (judgeCase).
  std::vector<unsigned long> seeds = {1, 2, 3};
  // Practical-equivalence band: the exact-operator MPC is also run with the horizon
  // round(equivalence_horizon_factor · N_c) on every seed, and band = mean over the seeds of
  // |J_CL(longer)/J_CL(N_c) − 1|: a measured part of its own sub-optimality (finite horizon), below which
  // a cost difference says little about the prediction model. ≤ 1: no such run, band 0. Reported; the
  // verdict uses it only with band_in_verdict (default: the strict paired test, band 0 — a wide band,
  // e.g. where the horizon is not converged, would hide real differences).
  double equivalence_horizon_factor = 1.5;
  bool band_in_verdict = false;
  bool exact = true;         // also run the MPC with the plant's exact operators
  int reference_order = 40;  // normalisation: BMD at this order
  // Also run every model and the exact operators with the seed-003 tuning (preset "seed", first
  // turbulence seed only) and show it beside the chosen tuning; ignored when the preset is "seed".
  bool beside_seed_preset = true;
  // N_c-step prediction error along the loop from every prediction_stride-th step (first seed);
  // 0: not evaluated.
  int prediction_stride = 10;
  void validate() const;
};

// One closed-loop configuration (a model, or the exact operators: method "exact", order n_x) in one
// case, over the turbulence seeds.
struct MpcStudyEntry {
  std::string case_name, method;
  int order = 0;
  ClosedLoopResult loop;             // the first seed's run (histories, parts of J_CL)
  std::vector<double> J_seeds;       // J_CL per seed
  std::vector<double> factor_seeds;  // J_CL / J_CL(exact) per seed (empty without the exact run)
  double J_CL = 0.0;                 // mean over the seeds
  double ratio = 0.0;                // J_CL / J_CL(reference)
  double factor_exact = 0.0;         // J_CL / J_CL(exact) (means), 0 without the exact run
  double factor_spread = 0.0;        // max − min over the seeds of J_CL / J_CL(exact)
  double factor_sd = 0.0;            // sample standard deviation over the seeds of J_CL / J_CL(exact)
  double factor_upper = 0.0;         // one-sided 95 % upper confidence bound of the mean factor
  double bound_fraction = 0.0;       // mean over seeds: share of steps with the input on a bound
  double reversals_per_s = 0.0;      // first seed: bound-to-opposite-bound moves per second
  double estimate_ms = 0.0;          // median state-estimator time per step
  PredictionErrorResult prediction;  // N_c-step prediction error (first seed, output units)
  bool limitCycle() const;           // bound_fraction > 0.2 and ≥ 2 reversals per second
};

// One-sided 95 % Student-t quantile t_{0.95}(dof) (table for dof ≤ 30, Cornish–Fisher beyond); dof ≥ 1.
double studentT95(int dof);
// Mean + t_{0.95}(n−1)·sd/√n of the paired factors (n ≥ 2); the single value for n = 1.
double pairedUpperBound(const std::vector<double>& factors);

// Per case: is the exact-operator MPC the lowest J_CL, and if not, why.
struct MpcCaseVerdict {
  bool exact_lowest = true;             // no model significantly below the exact operators beyond the band
  double band = 0.0;                    // practical-equivalence band used
  const MpcStudyEntry* best = nullptr;  // lowest J_CL among the models
  std::vector<std::string> beaten_by;   // models below the exact operators beyond the spread
  std::string cause;                    // likely cause when beaten (limit cycle, constraint activity)
};

// The verdict of one case from its entries (factor_exact, factor_seeds and bound_fraction set) and
// the exact-operator entry: a model beats the exact operators when the one-sided 95 % upper confidence
// bound of its mean paired factor (pairedUpperBound of factor_seeds) is below 1 − band (a paired
// t-test against the practical-equivalence band; with one seed, the factor itself); the cause named
// is a limit cycle of the exact-operator MPC (limitCycle()), else its constraint activity (5 points
// more steps on the bound than the best such model), else detuning by the model's error.
MpcCaseVerdict judgeCase(const std::vector<MpcStudyEntry>& entries, const MpcStudyEntry& exact,
                         double band = 0.0);

struct MpcStudyResult {
  std::string dataset;
  Eigen::Index nx = 0;
  std::vector<MpcStudyEntry> entries;
  std::map<std::string, MpcStudyEntry> exact;     // per case
  std::map<std::string, std::string> reference;   // per case: "bmd 40"
  std::map<std::string, double> reference_J;      // per case
  std::map<std::string, MpcCaseVerdict> verdict;  // per case
  // Per case: the exact-operator MPC with the longer horizon (equivalence_horizon_factor) and the band.
  std::map<std::string, MpcStudyEntry> exact_long;
  std::map<std::string, double> equivalence_band;
  // The seed-003 tuning beside it (beside_seed_preset): one seed, same models.
  std::vector<MpcStudyEntry> seed_entries;
  std::map<std::string, MpcStudyEntry> seed_exact;
  MpcTuning tuning, seed_tuning;
  std::map<std::string, std::vector<int>> fitted;             // method → orders fitted
  std::map<std::string, double> fit_seconds;                  // method → sweep time
  std::map<std::string, std::pair<double, double>> ys_scale;  // case → (s_F, y_s)
  std::map<std::string, int> tracked;                         // case → tracked plant output
  double dt = 0.0;                                            // plant sample time (s)
  std::vector<std::string> skipped;                           // methods / orders / runs not done, why
  std::string gramian_source;
  MpcStudyOptions options;
  Warnings warnings;
  Timings timings;

  const MpcStudyEntry* find(const std::string& case_name, const std::string& method, int order) const;
  const MpcStudyEntry* best(const std::string& case_name) const;  // lowest J_CL of the case
  const MpcStudyEntry* findSeedPreset(const std::string& case_name, const std::string& method,
                                      int order) const;
};

// `dataset` must come from the wing `plant` was built for (same n_x, inputs, outputs).
MpcStudyResult runMpcStudy(const Dataset& dataset, InterpolatedWing& plant, const MpcStudyOptions& options,
                           const Progress& progress = {}, const std::string& dataset_name = "dataset");

report::Report mpcStudyReport(const MpcStudyResult& result);
// study.json: dataset, reference, per-case exact run and verdict, every entry (J_CL: mean over seeds).
nlohmann::json mpcStudyJson(const MpcStudyResult& result);

}  // namespace snaprom
