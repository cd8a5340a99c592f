#include "gramian/impulse_gramian.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"

namespace snaprom {

void ImpulseGramianOptions::validate() const {
  if (expected_channels < 0)
    throw OptionError("expected_channels", std::to_string(expected_channels), "must be >= 0");
  if (!(sample_weight > 0)) throw OptionError("sample_weight", std::to_string(sample_weight), "must be > 0");
  check.validate();
}

std::vector<double> impulseRunScales(const std::vector<const Trajectory*>& runs,
                                     const ImpulseGramianOptions& options, const std::string& what) {
  options.validate();
  if (runs.empty()) throw InputError(what + ": no runs");
  std::map<int, int> per_channel;
  for (const auto* r : runs) {
    const std::string rn = what + "/" + r->name;
    if (r->channel < 0)
      throw InputError(rn + ": channel = " + std::to_string(r->channel) +
                       ", expected the impulse channel >= 0");
    if (options.expected_channels > 0 && r->channel >= options.expected_channels)
      throw InputError(rn + ": channel = " + std::to_string(r->channel) + " but only " +
                       std::to_string(options.expected_channels) + " channels exist");
    if (!(std::abs(r->amplitude) > 0) || !std::isfinite(r->amplitude))
      throw InputError(rn + ": amplitude = " + std::to_string(r->amplitude) + ", must be finite and nonzero");
    ++per_channel[r->channel];
  }
  for (int c = 0; c < options.expected_channels; ++c)
    if (!per_channel.count(c)) throw InputError(what + ": no run for channel " + std::to_string(c));
  std::vector<double> scales;
  const double sw = std::sqrt(options.sample_weight);
  for (const auto* r : runs)
    scales.push_back(sw / (r->amplitude * std::sqrt(static_cast<double>(per_channel[r->channel]))));
  return scales;
}

void recordImpulseRunDecay(const Eigen::Ref<const Eigen::VectorXd>& norms, const Trajectory& r,
                           const ImpulseGramianOptions& options, const std::string& what,
                           GramianFactorPart& part) {
  const double peak = norms.size() ? norms.maxCoeff() : 0.0;
  const double decay = peak > 0 ? norms(norms.size() - 1) / peak : 0.0;
  part.run_decay.push_back(decay);
  part.worst_decay = std::max(part.worst_decay, decay);
  if (decay > options.check.decay_tolerance) {
    std::ostringstream os;
    os << what << "/" << r.name << " (channel " << r.channel
       << "): response has not decayed, last/peak = " << decay << " > " << options.check.decay_tolerance
       << " after " << norms.size() << " samples; the finite-time Gramian truncates it";
    part.warnings.push_back({"not_decayed", os.str()});
  }
}

GramianFactorPart factorFromImpulseRuns(const std::vector<const Trajectory*>& runs,
                                        const Eigen::Ref<const Eigen::VectorXd>& xbar,
                                        const ImpulseGramianOptions& options, const std::string& what) {
  options.validate();
  GramianFactorPart part;
  ScopedTimer timer(part.timings, "impulse_factor");
  if (runs.empty()) throw InputError(what + ": no runs");
  const Eigen::Index nx = runs.front()->x.rows();
  if (xbar.size() != 0 && xbar.size() != nx)
    throw InputError(what + ": trim x has " + std::to_string(xbar.size()) +
                     " entries, expected n_x = " + std::to_string(nx));
  Eigen::Index cols = 0;
  for (const auto* r : runs) {
    const std::string rn = what + "/" + r->name;
    if (!r->hasStates()) throw InputError(rn + ": run has no states x (needed for a Gramian factor)");
    if (r->x.rows() != nx)
      throw InputError(rn + "/x: " + std::to_string(r->x.rows()) + " states, expected " + std::to_string(nx));
    if (!r->x.allFinite()) throw InputError(rn + "/x: contains NaN or Inf");
    cols += r->x.cols();
  }
  const std::vector<double> scales = impulseRunScales(runs, options, what);
  part.L.resize(nx, cols);
  Eigen::Index col = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Trajectory* r = runs[i];
    const double s = scales[i];
    auto block = part.L.middleCols(col, r->x.cols());
    if (xbar.size())
      block = (r->x.colwise() - xbar) * s;
    else
      block = r->x * s;
    recordImpulseRunDecay(block.colwise().norm().transpose(), *r, options, what, part);
    col += r->x.cols();
  }
  return part;
}

}  // namespace snaprom
