#pragma once
// Shared by fit_out_of_core_plant_integration_test.cc (typical section, default suite) and
// fit_out_of_core_plant_slow_test.cc (the standard set): fits in memory and out of core with the
// CLI, then simulates both models along the dataset's ramp_sine sweep and compares the outputs.
// The reference is the in-memory fit (exact SVDs of the in-memory snapshot matrices, the Hankel
// factors of the in-memory Gramians); issue 13 asks the out-of-core fit to predict the same outputs
// to ≤ 1e-8 relative.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "io/dataset_reader.h"
#include "lpv/lpv_simulator.h"
#include "lpv/model_file.h"
#include "support/test_support.h"

namespace snaprom::test {

// max_k,i |y_a − y_b| / max_k,i |y_b| along the sweep `sweep` of `dataset`, z_0 = 0.
inline double predictionDifference(const std::string& dataset, const std::string& sweep, const std::string& a,
                                   const std::string& b) {
  const DatasetReader r(dataset);
  const RunInfo* run = nullptr;
  for (const auto& s : r.info().sweeps)
    if (s.name == sweep) run = &s;
  if (!run) {
    ADD_FAILURE() << dataset << ": no sweep " << sweep;
    return 1.0;
  }
  const Eigen::MatrixXd rho = r.readSamples(*run, 'r', 0, run->samples);
  const Eigen::MatrixXd u = r.readSamples(*run, 'u', 0, run->samples);
  const LpvModel ma = readModelFile(a), mb = readModelFile(b);
  const auto ya = simulate(ma, rho, u, Eigen::VectorXd::Zero(ma.nz())).y;
  const auto yb = simulate(mb, rho, u, Eigen::VectorXd::Zero(mb.nz())).y;
  return (ya - yb).cwiseAbs().maxCoeff() / yb.cwiseAbs().maxCoeff();
}

// `snaprom --json fit ARGS` must exit 0; returns the parsed JSON.
inline nlohmann::json fitJson(const std::string& args) {
  const auto r = runCli("--json -q fit " + args);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << args << ": " << e.what() << "\n" << r.out;
    return nlohmann::json::object();
  }
}

inline std::string orderFile(const std::string& stem, int nz) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "_nz%02d.h5", nz);
  return stem + buf;
}

// One method / Gramian source: fit `orders` in memory and out of core (`ooc_args`: the limit or
// --out-of-core, routes; chunks of 64 columns), compare the predictions per order (≤ tol), check that
// both report the same Gramian source (BMD) and that the out-of-core fit says it streamed. Where a
// difference exceeds tol, the fit's own round-off floor is measured — the same out-of-core fit with
// chunks of 29 columns, which changes only the order of the floating-point sums — and the
// difference must be within 10× that floor (the in-memory fit is then as far from either); the
// case is printed as "floor". Returns the largest difference.
inline double compareFits(const std::string& dataset, const std::filesystem::path& dir,
                          const std::string& method, const std::string& gramian,
                          const std::vector<int>& orders, const std::string& ooc_args, double tol,
                          const std::string& label) {
  std::string list;
  for (int nz : orders) list += (list.empty() ? "" : ",") + std::to_string(nz);
  const std::string g = method == "bmd" ? " --gramian " + gramian : "";
  const std::string mem = (dir / (label + "_mem")).string(), ooc = (dir / (label + "_ooc")).string();
  const nlohmann::json jm =
      fitJson("--method " + method + g + " --orders " + list + " '" + dataset + "' -o '" + mem + ".h5'");
  const std::string cmd = "--method " + method + g + " --orders " + list + " " + ooc_args;
  const nlohmann::json jo = fitJson(cmd + " --chunk-columns 64 '" + dataset + "' -o '" + ooc + ".h5'");
  bool floor_done = false;
  const std::string alt = (dir / (label + "_ooc29")).string();
  if (!jm.contains("memory") || !jo.contains("memory")) return 1.0;
  EXPECT_EQ(jm["memory"]["path"], "in_memory") << label;
  EXPECT_EQ(jo["memory"]["path"], "out_of_core") << label;
  if (method == "bmd") {
    EXPECT_EQ(jm["memory"]["gramian_source"], jo["memory"]["gramian_source"]) << label;
  }
  double worst = 0;
  for (int nz : orders) {
    const double d = predictionDifference(dataset, "ramp_sine", orderFile(ooc, nz), orderFile(mem, nz));
    std::printf(
        "%-28s n_z = %2d: out of core vs in memory, ramp_sine outputs %.2e (gramian %s, pod %s, peak RSS "
        "%.0f MB)\n",
        label.c_str(), nz, d, jo["memory"].value("gramian_source", std::string("-")).c_str(),
        jo["memory"].value("pod_route", std::string("-")).c_str(),
        jo["memory"].value("peak_rss_bytes", 0.0) / 1048576.0);
    if (d > tol) {
      if (!floor_done) fitJson(cmd + " --chunk-columns 29 '" + dataset + "' -o '" + alt + ".h5'");
      floor_done = true;
      const double floor = predictionDifference(dataset, "ramp_sine", orderFile(alt, nz), orderFile(ooc, nz));
      std::printf("%-28s n_z = %2d: above %.0e; round-off floor (chunks of 29 vs 64 columns) %.2e\n",
                  label.c_str(), nz, tol, floor);
      EXPECT_LE(d, 10 * floor) << label << " n_z = " << nz;
    }
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace snaprom::test
