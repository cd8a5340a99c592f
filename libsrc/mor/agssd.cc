#include "mor/agssd.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "mor/norms.h"

namespace snaprom {

void AgssdOptions::validate() const {
  if (!(delta > 0)) throw OptionError("agssd.delta", std::to_string(delta), "must be > 0");
  if (!(feedthrough_band >= 0) || !std::isfinite(feedthrough_band))
    throw OptionError("agssd.feedthrough_band", std::to_string(feedthrough_band), "must be finite and ≥ 0");
}

std::string AgssdResult::summary() const {
  std::ostringstream s;
  s << "AGSSD: kept " << kept.size() << " of " << kept.size() + dropped.size() << " grid points (";
  for (std::size_t i = 0; i < kept.size(); ++i) s << (i ? " " : "") << kept[i];
  s << "), max interpolation error at dropped points " << max_interpolation_error << ", "
    << distance_evaluations << " distance evaluations";
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

double gridModelDistance(const StateSpace& a, const StateSpace& b, ModalDistance d, double sigma,
                         bool ignore_feedthrough, double feedthrough_band) {
  StateSpace e = shifted(difference(a, b), sigma);
  if (feedthrough_band > 0 && e.continuous() && d == ModalDistance::h2)
    return h2NormBandLimited(e, feedthrough_band);
  if (ignore_feedthrough && e.continuous() && d == ModalDistance::h2) e.D.setZero();
  if (d == ModalDistance::h2) return h2Norm(e);
  return hinfNorm(e).value;
}

AgssdResult agssd(const ModalAlignmentResult& al, const Grid& grid, const AgssdOptions& opt) {
  return agssd(al.aligned, grid, al.sigma, opt);
}

AgssdResult agssd(const std::vector<StateSpace>& G, const Grid& grid, double sigma, const AgssdOptions& opt) {
  opt.validate();
  AgssdResult r;
  const Eigen::Index p = static_cast<Eigen::Index>(G.size());
  if (p == 0) throw InputError("AGSSD: empty grid");
  if (grid.size() != p || grid.dimension() != 1)
    throw InputError("AGSSD: needs a 1-D grid with one point per model (" + std::to_string(grid.size()) +
                     " points, " + std::to_string(p) + " models)");
  for (Eigen::Index i = 1; i < p; ++i)
    if (G[i].nx() != G[0].nx() || G[i].nu() != G[0].nu() || G[i].ny() != G[0].ny() || G[i].dt != G[0].dt)
      throw InputError("AGSSD: model " + std::to_string(i) + " has n_x/n_u/n_y/dt " +
                       std::to_string(G[i].nx()) + "/" + std::to_string(G[i].nu()) + "/" +
                       std::to_string(G[i].ny()) + "/" + std::to_string(G[i].dt) + ", model 0 has " +
                       std::to_string(G[0].nx()) + "/" + std::to_string(G[0].nu()) + "/" +
                       std::to_string(G[0].ny()) + "/" + std::to_string(G[0].dt));
  const bool cont = G[0].continuous();
  if (cont && opt.distance == ModalDistance::h2 && opt.ignore_feedthrough && !(opt.feedthrough_band > 0)) {
    for (Eigen::Index i = 1; i < p; ++i)
      if ((G[i].D - G[0].D).norm() > 0) {
        r.warnings.push_back({"feedthrough_ignored",
                              "D varies over the grid; H2 distances use strictly proper parts "
                              "(feedthrough_band > 0, reduce --h2-band, includes D over a band)"});
        break;
      }
  }
  auto dist = [&](const StateSpace& a, const StateSpace& b) {
    ++r.distance_evaluations;
    return gridModelDistance(a, b, opt.distance, sigma, opt.ignore_feedthrough, opt.feedthrough_band);
  };
  auto interp = [&](Eigen::Index a, Eigen::Index b, Eigen::Index j) {
    const double t = (grid.value(j) - grid.value(a)) / (grid.value(b) - grid.value(a));
    StateSpace s;
    s.dt = G[a].dt;
    s.A = (1 - t) * G[a].A + t * G[b].A;
    s.B = (1 - t) * G[a].B + t * G[b].B;
    s.C = (1 - t) * G[a].C + t * G[b].C;
    s.D = (1 - t) * G[a].D + t * G[b].D;
    return s;
  };
  auto interpOk = [&](Eigen::Index a, Eigen::Index b) {
    for (Eigen::Index j = a + 1; j < b; ++j)
      if (!(dist(G[j], interp(a, b, j)) <= opt.delta)) return false;
    return true;
  };
  Eigen::Index i = 0;
  r.kept.push_back(0);
  while (i < p - 1) {
    Eigen::Index k = 1;
    // Largest k with the criterion satisfied for i → i+k (eq. 14); k = 1 is always accepted.
    while (i + k + 1 <= p - 1) {
      const bool ok = opt.criterion == AgssdCriterion::endpoint ? dist(G[i], G[i + k + 1]) <= opt.delta
                                                                : interpOk(i, i + k + 1);
      if (!ok) break;
      ++k;
    }
    i += k;
    r.kept.push_back(i);
  }
  for (std::size_t q = 0; q + 1 < r.kept.size(); ++q)
    for (Eigen::Index j = r.kept[q] + 1; j < r.kept[q + 1]; ++j) {
      r.dropped.push_back(j);
      const double e = dist(G[j], interp(r.kept[q], r.kept[q + 1], j));
      r.interpolation_error.push_back(e);
      r.max_interpolation_error = std::max(r.max_interpolation_error, e);
    }
  return r;
}

}  // namespace snaprom
