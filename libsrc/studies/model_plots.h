#pragma once
// The plots a person expects of a fitted model (`snaprom plot MODEL.h5 -o DIR`, issue 19): the poles of
// every local model in the z-plane (s-plane for dt = 0) coloured by the scheduling parameter, the decay
// of the stored Hankel singular values, and σ_max(G(e^{jωΔt})) of the local models at chosen grid
// points against the data set's exact linear models where it has them. The transfer function of a
// local model with algebraic terms is H(zI − F)⁻¹(G + zL) + D + zP (the state ξ = z − Lu removes L).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/linear_model.h"
#include "lpv/model_file.h"
#include "lpv/model_summary.h"
#include "report/report_writer.h"

namespace snaprom {

struct ModelPlotOptions {
  // Grid-point ids (e.g. "P003") of the σ_max plot; empty: the first, middle and last point.
  std::vector<std::string> points;
  int frequencies = 200;  // log-spaced frequencies of the σ_max plot
  // Lowest frequency in Hz; 0: 1e-3 of the Nyquist frequency (dt > 0) or of 10 × the largest pole
  // modulus (dt = 0). The highest is the Nyquist frequency 1/(2Δt) (dt > 0).
  double fmin_hz = 0.0;
  // Throws InputError naming the field, its value and the rule.
  void validate() const;
};

// A linear model of the data (the solver's exact operators at one grid point) to compare against.
struct ReferenceModel {
  std::string id;  // the data set's point id
  Eigen::VectorXd rho;
  LinearModel model;
};

// Axis label of scheduling parameter 0: "V (m/s)", "V", or "scheduling parameter".
std::string parameterLabel(const ModelSummary& s, const ModelChannels& channels);

// Pole map: one marker colour per grid point (sequential colours from the smallest to the largest value
// of the first parameter), the unit circle for dt > 0. `name` is the figure's file stem.
report::Figure poleMapFigure(const ModelSummary& s, const ModelChannels& channels, const std::string& name,
                             const std::string& title_prefix = "");
// HSV decay σ_i/σ_1 per grid point (log axis); false when no point stores Hankel singular values.
bool hsvFigure(const ModelSummary& s, const ModelChannels& channels, const std::string& name,
               report::Figure* out, const std::string& title_prefix = "");

// σ_max of one local model (algebraic terms included) at the angular frequencies ω [rad/s].
Eigen::VectorXd localSigmaMax(const LocalModel& m, double dt, const Eigen::VectorXd& omega);

struct SigmaMaxPlot {
  report::Figure figure;
  std::vector<std::string> points;  // the ids plotted
  Eigen::VectorXd frequency_hz;
  std::vector<Eigen::VectorXd> model_sigma, reference_sigma;  // per point; reference empty when none
  Warnings warnings;  // points without a reference model, references that could not be evaluated
};
// References are matched to the grid points by their parameter values (relative distance 1e-9).
// Throws InputError for an unknown point id or a model without local state-space points.
SigmaMaxPlot sigmaMaxPlot(const ModelFileContent& content, const std::vector<ReferenceModel>& references,
                          const ModelPlotOptions& options, const std::string& name);

// The report of `snaprom plot`: a table of the grid points, the three figures, warnings.
report::Report modelPlotReport(const std::string& file, const ModelFileContent& content,
                               const std::vector<ReferenceModel>& references, const ModelPlotOptions& options,
                               Warnings* warnings = nullptr);

}  // namespace snaprom
