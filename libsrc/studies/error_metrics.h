#pragma once
// Prediction-error metric of the comparison studies and of `snaprom simulate` (seed 003 Sec. 4.2,
// docs/design.md §8), per output channel i over the M compared samples:
//   e_i = ‖y_i − ŷ_i‖₂ / max(‖y_i − ȳ_i‖₂, f · R_i · √M) · 100 %,
// ȳ the output trim at the current parameter (for data stored as deviations ȳ = 0: the paper's
// ‖y − ŷ‖/‖y‖). The floor f · R_i · √M keeps the scale away from 0 for an output the run does not
// excite (C_l on a symmetric manoeuvre is 0 to round-off, and the paper's ratio gave 1e16 %, issue 19):
// R_i is output i's range over the training data (largest peak-to-peak over the grid points), f = 1 %.
// Wherever the run's rms response is at least f R_i the value is the paper's metric unchanged; where
// the floor applies the error reads "rms error in % of f R_i" and is flagged.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/dataset.h"

namespace snaprom {

struct ErrorNormalisation {
  // R_i per output channel (n_y); empty: no floor (the paper's ratio; NaN for a reference response
  // that is identically 0).
  Eigen::VectorXd output_range;
  // f: the floor as a fraction of R_i. 1 % keeps the paper's metric for every output a manoeuvre
  // excites (their rms responses are ≥ 10 % of R_i on the standard set) and caps outputs that are
  // 0 by symmetry at "error relative to 1 % of the training range".
  double floor_fraction = 0.01;
  // One sentence stating the rule, for reports and JSON.
  std::string rule() const;
};

struct RelativeError {
  Eigen::VectorXd percent;    // n_y
  std::vector<bool> floored;  // channel measured against the floor f R_i √M
};

// y, yhat, ybar: n_y × M (ybar may be n_y × 1, broadcast). Throws InputError on mismatched sizes or an
// output_range of the wrong length.
RelativeError relativeError(const Eigen::Ref<const Eigen::MatrixXd>& y,
                            const Eigen::Ref<const Eigen::MatrixXd>& yhat,
                            const Eigen::Ref<const Eigen::MatrixXd>& ybar, const ErrorNormalisation& scale);
// The paper's ratio without a floor; NaN for a channel whose reference response is identically zero.
Eigen::VectorXd relativeErrorPercent(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                     const Eigen::Ref<const Eigen::MatrixXd>& yhat,
                                     const Eigen::Ref<const Eigen::MatrixXd>& ybar);

// R_i: the largest peak-to-peak range (max_k y_ik − min_k y_ik) of output i over the runs of one grid
// point with the given role, over all points (trim-independent). Zero entries where no run has outputs.
Eigen::VectorXd trainingOutputRange(const Dataset& dataset, RunRole role = RunRole::training);
// Accumulates the same over runs given one at a time: `range` (n_y, start with an empty vector) is
// raised to the peak-to-peak of the point's runs `ys` (each n_y × N).
void raiseToPeakToPeak(Eigen::VectorXd& range, const std::vector<Eigen::MatrixXd>& ys);

// Median of the finite entries (NaN when there are none): summaries over cases / grid points.
double medianOfFinite(std::vector<double> values);

}  // namespace snaprom
