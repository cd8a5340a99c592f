#include "rom/lpv_stability.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "gramian/detail/dense_numerics.h"
#include "linalg/regression.h"

namespace snaprom {

void LpvStabilityOptions::validate() const {
  if (!(max_radius > 0 && max_radius < 1))
    throw OptionError("max_radius", std::to_string(max_radius), "must be in (0, 1)");
  if (sweep_steps < 1) throw OptionError("sweep_steps", std::to_string(sweep_steps), "must be >= 1");
  if (max_rounds < 0) throw OptionError("max_rounds", std::to_string(max_rounds), "must be >= 0");
}

std::string LpvStabilityReport::summary() const {
  std::ostringstream os;
  os << "stability: max ρ(F_j) " << max_point_radius_before;
  if (!corrected_points.empty())
    os << " → " << max_point_radius << " (" << corrected_points.size() << " corrected)";
  os << ", max ρ(F(ρ)) on the sweep " << max_sweep_radius << (stable ? " (stable)" : " (UNSTABLE)");
  if (!stable) os << " at ρ = " << worst_rho;
  return os.str();
}

double lpvSpectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& F) {
  return internal::spectralRadius(F);
}

namespace internal {

Eigen::MatrixXd clipSpectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& F, double radius) {
  Eigen::RealSchur<Eigen::MatrixXd> rs(F);
  Eigen::MatrixXd T = rs.matrixT();
  const Eigen::MatrixXd& U = rs.matrixU();
  const Eigen::Index n = T.rows();
  for (Eigen::Index i = 0; i < n;) {
    const bool pair = i + 1 < n && T(i + 1, i) != 0.0;
    const Eigen::Index b = pair ? 2 : 1;
    double mod;
    if (pair) {
      const double det = T(i, i) * T(i + 1, i + 1) - T(i, i + 1) * T(i + 1, i);
      mod = std::sqrt(std::abs(det));  // |λ|² = det for a complex pair
    } else {
      mod = std::abs(T(i, i));
    }
    if (mod > radius) {
      const double s = radius / mod;
      // Scaling the diagonal block (and its row to the right keeps T upper quasi-triangular) moves
      // the block's eigenvalues to s λ; the rest of T is untouched.
      T.block(i, i, b, b) *= s;
    }
    i += b;
  }
  return U * T * U.transpose();
}

}  // namespace internal

namespace {

double radiusOf(const Eigen::MatrixXd& F) {
  return internal::spectralRadius(F);
}

// Sweep of interval j: max ρ and where.
std::pair<double, double> intervalSweep(const LpvModel& m, Eigen::Index j, int steps) {
  const double a = m.grid.value(j), b = m.grid.value(j + 1);
  std::pair<double, double> w{0.0, a};
  for (int k = 1; k < steps; ++k) {
    const double r = a + (b - a) * k / steps;
    const double rad = radiusOf(m.at(r).F);
    if (rad > w.first) w = {rad, r};
  }
  return w;
}

void sweep(const LpvModel& m, const LpvStabilityOptions& o, LpvStabilityReport& rep,
           std::vector<Eigen::Index>* bad) {
  rep.max_sweep_radius = 0;
  for (Eigen::Index j = 0; j < m.grid.size(); ++j) {
    const double r = radiusOf(m.points[static_cast<std::size_t>(j)].F);
    if (r > rep.max_sweep_radius) rep.max_sweep_radius = r, rep.worst_rho = m.grid.point(j)(0);
  }
  if (m.grid.dimension() == 1)
    for (Eigen::Index j = 0; j + 1 < m.grid.size(); ++j) {
      const auto [r, where] = intervalSweep(m, j, o.sweep_steps);
      if (r > rep.max_sweep_radius) rep.max_sweep_radius = r, rep.worst_rho = where;
      if (bad && r >= 1.0) bad->push_back(j);
    }
  rep.stable = rep.max_sweep_radius < 1.0;
}

// Refit G (and L) of point j with F fixed.
void refitInputTerms(LocalModel& lm, const Eigen::MatrixXd& Psi, const SnapshotSet& s) {
  const Eigen::MatrixXd Z0 = Psi.transpose() * s.X0, Z1 = Psi.transpose() * s.X1;
  const bool alg = lm.algebraic();
  Eigen::MatrixXd Phi(s.nu() * (alg ? 2 : 1), s.pairs());
  Phi.topRows(s.nu()) = s.U0;
  if (alg) Phi.bottomRows(s.nu()) = s.U1;
  const RegressionResult ls = leastSquares(Z1 - lm.F * Z0, Phi);
  lm.G = ls.X.leftCols(s.nu());
  if (alg) lm.L = ls.X.rightCols(s.nu());
}

}  // namespace

LpvStabilityReport checkLpvStability(const LpvModel& model, const LpvStabilityOptions& options) {
  options.validate();
  model.validate();
  LpvStabilityReport rep;
  for (const auto& p : model.points)
    rep.max_point_radius_before = std::max(rep.max_point_radius_before, radiusOf(p.F));
  rep.max_point_radius = rep.max_point_radius_before;
  sweep(model, options, rep, nullptr);
  if (!rep.stable) {
    std::ostringstream os;
    os << "interpolated model unstable: max spectral radius " << rep.max_sweep_radius
       << " at rho = " << rep.worst_rho;
    rep.warnings.push_back(
        {rep.max_point_radius >= 1.0 ? "unstable_local_model" : "interpolated_unstable", os.str()});
  }
  return rep;
}

LpvStabilityReport enforceLpvStability(LpvModel& model, const RomData& data,
                                       const LpvStabilityOptions& options) {
  if (!options.enforce) return checkLpvStability(model, options);
  options.validate();
  model.validate();
  if (data.points.size() != model.points.size())
    throw InputError("stability: " + std::to_string(data.points.size()) + " snapshot sets for " +
                     std::to_string(model.points.size()) + " grid points");
  LpvStabilityReport rep;
  const std::size_t ng = model.points.size();
  std::vector<double> bound(ng, options.max_radius);
  std::vector<bool> corrected(ng, false);
  for (const auto& p : model.points)
    rep.max_point_radius_before = std::max(rep.max_point_radius_before, radiusOf(p.F));
  auto correct = [&](std::size_t j) {
    LocalModel& lm = model.points[j];
    if (radiusOf(lm.F) <= bound[j]) return;
    lm.F = internal::clipSpectralRadius(lm.F, bound[j]);
    const Eigen::MatrixXd& Psi = lm.W.size() ? lm.W : model.V;
    if (Psi.rows() == data.nx() && Psi.cols() == lm.nz()) refitInputTerms(lm, Psi, data.points[j]);
    corrected[j] = true;
  };
  for (std::size_t j = 0; j < ng; ++j)
    if (radiusOf(model.points[j].F) >= 1.0) correct(j);  // only unstable local models are changed
  for (int round = 0;; ++round) {
    std::vector<Eigen::Index> bad;
    sweep(model, options, rep, &bad);
    if (bad.empty() || round == options.max_rounds) break;
    for (Eigen::Index j : bad) {
      const double excess = intervalSweep(model, j, options.sweep_steps).first - options.max_radius;
      for (Eigen::Index e : {j, j + 1}) {
        const auto i = static_cast<std::size_t>(e);
        bound[i] = std::min(bound[i], radiusOf(model.points[i].F) * (1.0 - std::clamp(excess, 1e-3, 0.5)));
        correct(i);
      }
    }
  }
  rep.max_point_radius = 0;
  for (std::size_t j = 0; j < ng; ++j) {
    rep.max_point_radius = std::max(rep.max_point_radius, radiusOf(model.points[j].F));
    if (corrected[j]) {
      rep.corrected_points.push_back(static_cast<int>(j));
      model.points[j].diagnostics["stability_corrected"] = 1.0;
    }
  }
  if (!rep.corrected_points.empty()) {
    std::ostringstream os;
    os << "stability: " << rep.corrected_points.size()
       << " local model(s) corrected (eigenvalues moved into the disc, "
       << "G/L refitted), max spectral radius " << rep.max_point_radius_before << " -> "
       << rep.max_point_radius;
    rep.warnings.push_back({"stability_corrected", os.str()});
  }
  if (!rep.stable) {
    std::ostringstream os;
    os << "interpolated model unstable after the correction: max spectral radius " << rep.max_sweep_radius
       << " at rho = " << rep.worst_rho;
    rep.warnings.push_back({"interpolated_unstable", os.str()});
  }
  return rep;
}

}  // namespace snaprom
