#include "gramian/initial_state_gramian.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

void InitialStateGramianOptions::validate() const {
  if (!(sample_weight > 0)) throw OptionError("sample_weight", std::to_string(sample_weight), "must be > 0");
  check.validate();
}

GramianFactorPart observabilityFromInitialStateRuns(const std::vector<const Trajectory*>& runs,
                                                    const Eigen::Ref<const Eigen::MatrixXd>& directions,
                                                    const Eigen::Ref<const Eigen::VectorXd>& ybar,
                                                    const InitialStateGramianOptions& options,
                                                    const std::string& what) {
  options.validate();
  GramianFactorPart part;
  ScopedTimer timer(part.timings, "initial_state_factor");
  const Eigen::Index p = directions.cols(), nx = directions.rows();
  if (p == 0) throw InputError(what + ": no perturbation directions");
  if (runs.empty()) throw InputError(what + ": no runs");
  if (!directions.allFinite()) throw InputError(what + ": directions contain NaN or Inf");
  for (Eigen::Index l = 0; l < p; ++l) {
    const double n = directions.col(l).norm();
    if (std::abs(n - 1.0) > 1e-8)
      throw InputError(what + ": direction " + std::to_string(l) + " has norm " + std::to_string(n) +
                       ", expected 1");
  }
  const Eigen::Index ny = runs.front()->y.rows(), T = runs.front()->y.cols();
  if (ybar.size() != 0 && ybar.size() != ny)
    throw InputError(what + ": trim y has " + std::to_string(ybar.size()) + " entries, expected " +
                     std::to_string(ny));
  std::vector<const Trajectory*> plus(p, nullptr), minus(p, nullptr);
  for (const auto* r : runs) {
    const std::string rn = what + "/" + r->name;
    if (r->channel < 0 || r->channel >= p)
      throw InputError(rn + ": direction index (channel) = " + std::to_string(r->channel) + ", expected 0.." +
                       std::to_string(p - 1));
    if (r->y.rows() != ny || r->y.cols() != T)
      throw InputError(rn + "/y: " + std::to_string(r->y.rows()) + " x " + std::to_string(r->y.cols()) +
                       ", expected " + std::to_string(ny) + " x " + std::to_string(T) +
                       " like the first run");
    if (!(std::abs(r->amplitude) > 0) || !std::isfinite(r->amplitude))
      throw InputError(rn + ": amplitude = " + std::to_string(r->amplitude) + ", must be finite and nonzero");
    if (!r->y.allFinite()) throw InputError(rn + "/y: contains NaN or Inf");
    auto& slot = r->amplitude > 0 ? plus[r->channel] : minus[r->channel];
    if (slot)
      throw InputError(rn + ": a second run with the same sign for direction " + std::to_string(r->channel));
    slot = r;
  }
  // Ψᵀ row l = vec(Y_l)ᵀ / c_l  (n_y(T) entries, time-major: sample k occupies k·n_y..).
  Eigen::MatrixXd PsiT(p, ny * T);
  const double sw = std::sqrt(options.sample_weight);
  for (Eigen::Index l = 0; l < p; ++l) {
    if (!plus[l] && !minus[l]) throw InputError(what + ": no run for direction " + std::to_string(l));
    Eigen::MatrixXd Yl = Eigen::MatrixXd::Zero(ny, T);
    int count = 0;
    for (const auto* r : {plus[l], minus[l]}) {
      if (!r) continue;
      Eigen::MatrixXd dev = ybar.size() ? Eigen::MatrixXd(r->y.colwise() - ybar) : r->y;
      Yl += dev / r->amplitude;  // signed amplitude: (Y⁺/c − Y⁻/c)…
      ++count;
      const Eigen::VectorXd norms = dev.colwise().norm().transpose();
      const double peak = norms.maxCoeff();
      const double decay = peak > 0 ? norms(T - 1) / peak : 0.0;
      part.run_decay.push_back(decay);
      part.worst_decay = std::max(part.worst_decay, decay);
      if (decay > options.check.decay_tolerance) {
        std::ostringstream os;
        os << what << "/" << r->name << " (direction " << l
           << "): free response has not decayed, last/peak = " << decay << " > "
           << options.check.decay_tolerance << " after " << T << " samples";
        part.warnings.push_back({"not_decayed", os.str()});
      }
    }
    Yl *= sw / count;  // … / 2 for ± pairs
    PsiT.row(l) = Eigen::Map<const Eigen::RowVectorXd>(Yl.data(), ny * T);
  }
  part.L = directions * PsiT;  // L_o = T_d Ψᵀ / c
  (void)nx;
  return part;
}

Eigen::MatrixXd podDirections(const Eigen::Ref<const Eigen::MatrixXd>& X0, Eigen::Index p) {
  if (p <= 0 || p > std::min(X0.rows(), X0.cols()))
    throw InputError("POD directions: p = " + std::to_string(p) + ", must be in 1.." +
                     std::to_string(std::min(X0.rows(), X0.cols())));
  return exactSvd(X0, internal::leadingSvdOptions(p)).U;
}

}  // namespace snaprom
