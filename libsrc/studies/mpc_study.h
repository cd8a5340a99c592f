#pragma once
// The closed-loop study of seed 003 Fig. 9 (`snaprom mpc --study`): every method fitted at every
// order on one dataset of the built-in wing, each model used as the MPC prediction model in the
// closed loop of studies/mpc_scenario.h for the lift and the bending case, J_CL normalised per case
// by J_CL of BMD at n_z = 40 (the seed's normalisation; when BMD 40 is not available, by the
// highest BMD order fitted, else the highest order of the first method, and the report says so).
// The MPC with the plant's exact operators gives the factor J_CL(model) / J_CL(exact) (issue 6:
// "the best model within a small factor"). Orders a method cannot fit are skipped and listed.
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
  MpcScenarioOptions scenario;  // case_name is set per case
  bool exact = true;            // also run the MPC with the plant's exact operators
  int reference_order = 40;     // normalisation: BMD at this order
  void validate() const;
};

struct MpcStudyEntry {
  std::string case_name, method;
  int order = 0;
  ClosedLoopResult loop;
  double ratio = 0.0;         // J_CL / J_CL(reference)
  double factor_exact = 0.0;  // J_CL / J_CL(exact), 0 without the exact run
  double estimate_ms = 0.0;   // median state-estimator time per step
};

struct MpcStudyResult {
  std::string dataset;
  Eigen::Index nx = 0;
  std::vector<MpcStudyEntry> entries;
  std::map<std::string, ClosedLoopResult> exact;              // per case
  std::map<std::string, std::string> reference;               // per case: "bmd 40"
  std::map<std::string, double> reference_J;                  // per case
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
};

// `dataset` must come from the wing `plant` was built for (same n_x, inputs, outputs).
MpcStudyResult runMpcStudy(const Dataset& dataset, InterpolatedWing& plant, const MpcStudyOptions& options,
                           const Progress& progress = {}, const std::string& dataset_name = "dataset");

report::Report mpcStudyReport(const MpcStudyResult& result);
// study.json: dataset, normalisation, exact-operator runs, every entry, skipped runs, fit and stage
// times (seconds).
nlohmann::json mpcStudyJson(const MpcStudyResult& result);

}  // namespace snaprom
