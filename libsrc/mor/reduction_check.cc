#include "mor/reduction_check.h"

#include <mutex>
#include <sstream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "mor/norms.h"

namespace snaprom {

std::string ReductionCheck::summary() const {
  std::ostringstream s;
  s << "reduction check over " << max_nu_gap_grid.size() << " grid points: max ν-gap at grid points "
    << (max_nu_gap_grid.size() ? max_nu_gap_grid.maxCoeff() : 0.0);
  if (max_nu_gap_mid.size()) s << ", at midpoints " << max_nu_gap_mid.maxCoeff();
  if (entry_jump.size()) s << "; largest relative entry jump between neighbours " << entry_jump.maxCoeff();
  return s.str();
}

ReductionCheck checkReduction(const std::vector<StateSpace>& full, const Grid& grid, const LpvModel& red,
                              const Eigen::Ref<const Eigen::VectorXd>& omega, const Progress& progress,
                              const std::vector<Eigen::VectorXcd>* poles_full) {
  const std::size_t ng = full.size();
  if (static_cast<Eigen::Index>(ng) != grid.size() || red.points.size() != ng)
    throw InputError("reduction check: " + std::to_string(ng) + " full models, " +
                     std::to_string(red.points.size()) + " reduced models, " + std::to_string(grid.size()) +
                     " grid points");
  if (poles_full && poles_full->size() != ng)
    throw InputError("reduction check: " + std::to_string(poles_full->size()) + " pole sets for " +
                     std::to_string(ng) + " full models");
  ReductionCheck c;
  c.omega = omega;
  c.nu_gap_grid.resize(omega.size(), ng);
  c.max_nu_gap_grid.resize(ng);
  c.poles_full.resize(ng);
  c.poles_reduced.resize(ng);
  c.response_full.resize(ng);
  c.response_reduced.resize(ng);
  auto eig = [](const Eigen::MatrixXd& A) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    return Eigen::VectorXcd(es.eigenvalues());
  };
  const bool mid = ng >= 2 && grid.dimension() == 1;
  const std::size_t nmid = mid ? ng - 1 : 0;
  if (mid) {
    c.nu_gap_mid.resize(omega.size(), nmid);
    c.max_nu_gap_mid.resize(nmid);
  }
  // Tasks 0 … n_g − 1: grid points; then the midpoints. Each writes its own column.
  const std::size_t total = ng + nmid;
  std::mutex m;
  std::size_t done = 0;
  reportProgress(progress, "reduction check", 0, total);
  parallelFor(total, [&](std::size_t t) {
    if (t < ng) {
      const std::size_t k = t;
      const StateSpace r = fromLocalModel(red.points[k], red.dt);
      if (r.nu() != full[k].nu() || r.ny() != full[k].ny() || r.dt != full[k].dt)
        throw InputError("ν-gap: systems differ in n_u, n_y or dt");
      c.response_full[k] = FrequencyResponse(full[k]).at(omega);
      c.response_reduced[k] = FrequencyResponse(r).at(omega);
      const NuGapResult g = nuGapPerFrequency(c.response_full[k], c.response_reduced[k], omega);
      c.nu_gap_grid.col(k) = g.kappa;
      c.max_nu_gap_grid(k) = g.max;
      c.poles_full[k] = poles_full ? (*poles_full)[k] : eig(full[k].A);
      c.poles_reduced[k] = eig(r.A);
    } else {
      const std::size_t k = t - ng;
      const double mp = 0.5 * (grid.value(k) + grid.value(k + 1));
      StateSpace f;
      f.dt = full[k].dt;
      f.A = 0.5 * (full[k].A + full[k + 1].A);
      f.B = 0.5 * (full[k].B + full[k + 1].B);
      f.C = 0.5 * (full[k].C + full[k + 1].C);
      f.D = 0.5 * (full[k].D + full[k + 1].D);
      const StateSpace r = fromLocalModel(red.at(mp), red.dt);
      const NuGapResult g = nuGapPerFrequency(f, r, omega);
      c.nu_gap_mid.col(k) = g.kappa;
      c.max_nu_gap_mid(k) = g.max;
    }
    std::lock_guard<std::mutex> lock(m);
    reportProgress(progress, "reduction check", ++done, total);
  });
  if (ng >= 2) {
    c.entry_jump.resize(ng - 1);
    auto stack = [](const LocalModel& lm) {
      Eigen::MatrixXd S(lm.F.rows() + lm.H.rows(), lm.F.cols() + lm.G.cols());
      S << lm.F, lm.G, lm.H, lm.D;
      return S;
    };
    for (std::size_t k = 0; k + 1 < ng; ++k) {
      const Eigen::MatrixXd a = stack(red.points[k]), b = stack(red.points[k + 1]);
      c.entry_jump(k) = (b - a).cwiseAbs().maxCoeff() / std::max(a.cwiseAbs().maxCoeff(), 1e-300);
    }
  }
  return c;
}

}  // namespace snaprom
