#include "mor/reduction_check.h"

#include <sstream>

#include "core/error.h"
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
                              const Eigen::Ref<const Eigen::VectorXd>& omega) {
  const std::size_t ng = full.size();
  if (static_cast<Eigen::Index>(ng) != grid.size() || red.points.size() != ng)
    throw InputError("reduction check: " + std::to_string(ng) + " full models, " +
                     std::to_string(red.points.size()) + " reduced models, " + std::to_string(grid.size()) +
                     " grid points");
  ReductionCheck c;
  c.omega = omega;
  c.nu_gap_grid.resize(omega.size(), ng);
  c.max_nu_gap_grid.resize(ng);
  auto eig = [](const Eigen::MatrixXd& A) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    return Eigen::VectorXcd(es.eigenvalues());
  };
  for (std::size_t k = 0; k < ng; ++k) {
    const StateSpace r = fromLocalModel(red.points[k], red.dt);
    const NuGapResult g = nuGapPerFrequency(full[k], r, omega);
    c.nu_gap_grid.col(k) = g.kappa;
    c.max_nu_gap_grid(k) = g.max;
    c.poles_full.push_back(eig(full[k].A));
    c.poles_reduced.push_back(eig(r.A));
  }
  if (ng >= 2) {
    c.entry_jump.resize(ng - 1);
    auto stack = [](const LocalModel& m) {
      Eigen::MatrixXd S(m.F.rows() + m.H.rows(), m.F.cols() + m.G.cols());
      S << m.F, m.G, m.H, m.D;
      return S;
    };
    for (std::size_t k = 0; k + 1 < ng; ++k) {
      const Eigen::MatrixXd a = stack(red.points[k]), b = stack(red.points[k + 1]);
      c.entry_jump(k) = (b - a).cwiseAbs().maxCoeff() / std::max(a.cwiseAbs().maxCoeff(), 1e-300);
    }
  }
  if (ng >= 2 && grid.dimension() == 1) {
    c.nu_gap_mid.resize(omega.size(), ng - 1);
    c.max_nu_gap_mid.resize(ng - 1);
    for (std::size_t k = 0; k + 1 < ng; ++k) {
      const double mid = 0.5 * (grid.value(k) + grid.value(k + 1));
      StateSpace f;
      f.dt = full[k].dt;
      f.A = 0.5 * (full[k].A + full[k + 1].A);
      f.B = 0.5 * (full[k].B + full[k + 1].B);
      f.C = 0.5 * (full[k].C + full[k + 1].C);
      f.D = 0.5 * (full[k].D + full[k + 1].D);
      const StateSpace r = fromLocalModel(red.at(mid), red.dt);
      const NuGapResult g = nuGapPerFrequency(f, r, omega);
      c.nu_gap_mid.col(k) = g.kappa;
      c.max_nu_gap_mid(k) = g.max;
    }
  }
  return c;
}

}  // namespace snaprom
