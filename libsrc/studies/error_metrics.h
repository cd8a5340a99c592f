#pragma once
// Prediction-error metric of the comparison studies (seed 003 Sec. 4.2, SPEC §8):
//   e = ‖y − ŷ‖₂ / ‖y − ȳ‖₂ · 100 %  per output channel,
// where ȳ is the output trim at the current parameter (the studies compare responses about trim;
// for data stored as deviations ȳ = 0 and this is the paper's ‖y − ŷ‖/‖y‖).
#include <Eigen/Dense>
#include <vector>

namespace snaprom {

// y, yhat, ybar: n_y × N (ybar may be n_y × 1, broadcast). Returns n_y percentages; NaN for a
// channel whose reference response is identically zero.
Eigen::VectorXd relativeErrorPercent(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                     const Eigen::Ref<const Eigen::MatrixXd>& yhat,
                                     const Eigen::Ref<const Eigen::MatrixXd>& ybar);

// Median of the finite entries (NaN when there are none): summaries over cases / grid points.
double medianOfFinite(std::vector<double> values);

}  // namespace snaprom
