#pragma once
// The comparison studies of seed 003 Sec. 4 (docs/design.md §8) on any dataset that has the runs they need:
//   S1 fixed-parameter error vs n_z with sine inputs at (up to) three grid points (Fig. 2);
//   S2 parameter-varying manoeuvres (the dataset's sweeps: sine / chirp / PRBS-9 ramps, Fig. 4);
//   S3 grid density: refit on n_g-point subsets of the grid, validated on the PRBS sweep (Fig. 5);
//   S4 other outputs (C_L, C_m, C_D) over the manoeuvres at one order (Figs. 6–7);
//   LOSO leave-one-point-out when the dataset has no sweep (fit without point j, predict its runs).
// Metric: relative output error in percent per output (studies/error_metrics.h). What a dataset
// cannot support is skipped and listed. Findings of the paper are checked and stated with numbers.
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/diagnostics.h"
#include "core/progress.h"
#include "gramian/dataset_gramians.h"
#include "report/report_writer.h"
#include "studies/error_metrics.h"
#include "studies/method_sweep.h"
#include "studies/model_diagnostics.h"
#include "studies/model_plots.h"

namespace snaprom {

struct CompareOptions {
  std::vector<Method> methods = {Method::admdc, Method::iorom, Method::bmd};
  std::vector<int> orders = defaultOrders(30);
  // Studies to run: "S1", "S2", "S3", "S4", "LOSO" (LOSO runs automatically when the dataset has no
  // sweep and "S2" was asked for).
  std::vector<std::string> studies = {"S1", "S2", "S3", "S4"};
  int detail_order = 14;       // n_z of the time histories, S4 and the pole-migration plots
  std::string primary_output;  // name or index of the output of Figs. 2–5; "" = bending/eta, else 0
  std::vector<int> grid_sizes = {4, 8, 16};  // S3 (sizes ≥ the dataset's n_g mean the full grid)
  MethodOptions method_options;
  DatasetGramianOptions gramians;
  void validate() const;

  static std::vector<int> defaultOrders(int n);
};

// The orders of the summary table and of the diagnostics: 1, 2, 4, 6, 8, 10, 14, 20, 30, 40 where
// available, plus `extra` (e.g. the detail order) and the largest available order.
std::vector<int> summaryOrders(const std::vector<int>& available, int extra = 0);

// Error of one method on one validation case, per order and output.
struct ErrorCurve {
  std::string study;      // S1, S2, S3, LOSO
  std::string case_name;  // e.g. "sweeps/ramp_sine", "P005/val_sine", "ramp_prbs n_g=4"
  std::string method;
  std::vector<int> orders;
  std::vector<Eigen::VectorXd> errors;     // per order: n_y percentages
  std::vector<std::vector<bool>> floored;  // per order and output: measured against the floor
  std::vector<double> seconds_per_step;    // simulation wall time per sample
};

struct TimeHistory {
  std::string case_name;
  int order = 0;
  Eigen::VectorXd t;                                 // seconds
  Eigen::VectorXd rho;                               // first parameter along the run
  Eigen::MatrixXd truth;                             // n_y × N (aligned with the predictions)
  std::map<std::string, Eigen::MatrixXd> predicted;  // method → n_y × N
};

struct PoleSet {
  std::string method;
  int order = 0;
  std::vector<double> rho;              // per grid point
  std::vector<Eigen::VectorXcd> poles;  // continuous-equivalent s = log(λ)/dt (or λ if dt = 0)
};

// A fitted model at the detail order as `snaprom plot` shows it: its summary (poles, HSVs, stability),
// channels, and σ_max at the first, middle and last grid point against the data's linear models.
struct ModelPlotSet {
  std::string method;
  ModelSummary summary;
  ModelChannels channels;
  SigmaMaxPlot sigma;
};

struct CompareResult {
  std::string dataset;
  std::vector<std::string> output_names;
  std::vector<std::string> output_units;  // the dataset's, "" where it has none
  std::string parameter_name, parameter_unit;
  std::vector<ModelPlotSet> model_plots;  // per method at the detail order
  ErrorNormalisation error_scale;  // the metric's scale (studies/error_metrics.h), stated in the report
  int primary_output = 0;
  std::vector<int> other_outputs;  // S4: C_L, C_m, C_D by name, else every non-primary output
  std::vector<double> grid;        // first parameter of every point
  std::vector<ErrorCurve> curves;
  std::vector<TimeHistory> histories;
  std::vector<PoleSet> poles;
  std::map<std::string, double> fit_seconds;           // method → full-grid sweep time
  std::map<std::string, double> sim_seconds_per_step;  // method → mean over S2 at detail_order
  std::string gramian_source;
  std::vector<std::string> ran, skipped;  // studies run / skipped with the reason
  std::vector<std::string> findings;      // paper findings checked, with numbers (studies/findings.h)
  // Basis / regression / exact-operator diagnostics at the summary orders on the S2 manoeuvres
  // (studies/model_diagnostics.h); empty without sweeps.
  std::vector<ModelDiagnostic> diagnostics;
  Warnings warnings;
  Timings timings;

  // Curves of one study (and case, if given).
  std::vector<const ErrorCurve*> curvesOf(const std::string& study, const std::string& case_name = "") const;
  // The summary table (S2 primary-output errors, or LOSO/S1 when there is no S2) as text.
  std::string summaryTable(const std::vector<int>& orders = {}) const;
};

CompareResult runComparison(const Dataset& dataset, const CompareOptions& options,
                            const Progress& progress = {}, const std::string& dataset_name = "dataset");

// Builds the report (tables, plots, findings); write it with Report::write(dir).
report::Report comparisonReport(const CompareResult& result);

}  // namespace snaprom
