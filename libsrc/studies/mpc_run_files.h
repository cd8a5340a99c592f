#pragma once
// The record of one `snaprom mpc` run (studies/mpc_scenario.h: one model in the closed loop of a
// case, the exact-operator MPC as reference): its summary (J_CL, RMS, step times, the tuning) and its
// files <base>.csv (time series), <base>.h5 (the loops' y, u, reference, step times),
// <base>.svg (tracked output), <base>_input.svg (F_s) and <base>_summary.json.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>

#include "mpc/closed_loop.h"
#include "studies/mpc_scenario.h"

namespace snaprom {

struct MpcRunRecord {
  std::string model_file;  // the model's file (recorded; never overwritten)
  std::string method;      // its method ("bmd", "admdc", …)
  Eigen::Index order = 0;  // n_z
  int bank_members = 0;    // 0 for LPV models
  double estimate_ms = 0.0;
};

// The run summary: loopJson of `model` plus the case, model, normalisation and tuning, and the
// exact loop's J_CL and the factor J_CL(model) / J_CL(exact) when `exact` is given.
nlohmann::json mpcRunSummary(const MpcCase& c, const ClosedLoopResult& model, const ClosedLoopResult* exact,
                             const MpcRunRecord& record);

// Writes the five files (atomically each) with the path prefix `base` (folder / case name).
void writeMpcRunFiles(const std::string& base, const MpcCase& c, const ClosedLoopResult& model,
                      const ClosedLoopResult* exact, const MpcRunRecord& record);

}  // namespace snaprom
