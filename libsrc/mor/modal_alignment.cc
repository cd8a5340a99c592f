#include "mor/modal_alignment.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "mor/hungarian.h"
#include "mor/norms.h"

namespace snaprom {

using cd = std::complex<double>;

const char* toString(ModalDistance d) {
  return d == ModalDistance::h2 ? "h2" : "hinf";
}
ModalDistance modalDistanceFromString(const std::string& s) {
  if (s == "h2") return ModalDistance::h2;
  if (s == "hinf") return ModalDistance::hinf;
  throw OptionError("distance", s, "expected h2 or hinf");
}

void ModalAlignmentOptions::validate() const {
  if (!(sigma_margin > 0))
    throw OptionError("alignment.sigma_margin", std::to_string(sigma_margin), "must be > 0");
  if (!std::isfinite(sigma)) throw OptionError("alignment.sigma", std::to_string(sigma), "must be finite");
  modal.validate();
}

std::string ModalAlignmentResult::summary() const {
  std::ostringstream s;
  s << "modal alignment: " << (order.empty() ? 0 : order[0].size()) << " modes over " << order.size()
    << " grid points, σ = " << sigma << ", total assignment cost " << total_cost;
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

double automaticSigma(const std::vector<ModalDecomposition>& md, double dt, double margin) {
  double m = dt == 0.0 ? -INFINITY : 0.0;
  for (const auto& d : md)
    for (Eigen::Index i = 0; i < d.lambda.size(); ++i)
      m = std::max(m, dt == 0.0 ? d.lambda(i).real() : std::abs(d.lambda(i)));
  if (dt == 0.0) return std::max(0.0, m) + margin;
  return std::max(0.0, m - 1.0) + margin;
}

double modalDistance(const PoleResidue& a, const PoleResidue& b, ModalDistance d, double sigma) {
  const PoleResidue e = shifted(difference(a, b), sigma);
  if (d == ModalDistance::h2) return h2Norm(e);
  return hinfNorm(toStateSpace(e)).value;
}

ModalAlignmentResult alignModes(const std::vector<StateSpace>& points0, const Grid& grid,
                                const ModalAlignmentOptions& opt) {
  opt.validate();
  ModalAlignmentResult res;
  const std::size_t p = points0.size();
  if (p == 0) throw InputError("modal alignment: no grid points");
  if (static_cast<Eigen::Index>(p) != grid.size())
    throw InputError("modal alignment: " + std::to_string(p) + " models for " + std::to_string(grid.size()) +
                     " grid points");
  std::vector<StateSpace> pts = points0;
  for (std::size_t i = 0; i < p; ++i) {
    pts[i].validate("point " + std::to_string(i));
    if (pts[i].nx() != pts[0].nx() || pts[i].nu() != pts[0].nu() || pts[i].ny() != pts[0].ny() ||
        pts[i].dt != pts[0].dt)
      throw InputError("modal alignment: point " + std::to_string(i) +
                       " differs in n_x, n_u, n_y or dt from point 0");
  }
  {
    ScopedTimer t(res.timings, "eigendecomposition");
    res.decompositions = modalDecompositions(pts, opt.modal);
  }
  auto& md = res.decompositions;
  const std::size_t m = md[0].modes.size();
  for (std::size_t i = 0; i < p; ++i) {
    Eigen::Index pairs0 = 0, pairsi = 0;
    for (const auto& mo : md[0].modes) pairs0 += mo.isPair();
    for (const auto& mo : md[i].modes) pairsi += mo.isPair();
    if (md[i].modes.size() != m || pairs0 != pairsi)
      throw InputError("modal alignment: point " + std::to_string(i) + " has " +
                       std::to_string(md[i].modes.size()) + " modes (" + std::to_string(pairsi) +
                       " complex pairs), point 0 has " + std::to_string(m) + " (" + std::to_string(pairs0) +
                       "): complex–real transitions are not handled by modal alignment; use modal matching");
  }
  res.sigma = opt.sigma >= 0 ? opt.sigma : automaticSigma(md, pts[0].dt, opt.sigma_margin);
  // Modal transfer functions per point.
  auto modeTf = [&](std::size_t i, Eigen::Index mi) {
    return poleResidueOfMode(pts[i], md[i], md[i].modes[mi]);
  };
  res.order.assign(p, {});
  for (std::size_t j = 0; j < m; ++j) res.order[0].push_back(static_cast<Eigen::Index>(j));
  {
    ScopedTimer t(res.timings, "alignment");
    for (std::size_t i = 0; i + 1 < p; ++i) {
      std::vector<PoleResidue> a(m), b(m);
      for (std::size_t j = 0; j < m; ++j) {
        a[j] = modeTf(i, res.order[i][j]);
        b[j] = modeTf(i + 1, static_cast<Eigen::Index>(j));
      }
      Eigen::MatrixXd cost(m, m);
      parallelFor(m * m, [&](std::size_t q) {  // modalDistance throws: carried out of the region
        const std::size_t j = q / m, k = q % m;
        // A real mode never matches a complex pair (the mode kinds are preserved along the grid).
        const bool sameKind = md[i].modes[res.order[i][j]].isPair() == md[i + 1].modes[k].isPair();
        cost(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) =
            sameKind ? modalDistance(a[j], b[k], opt.distance, res.sigma) : INFINITY;
      });
      // Infinite costs (kind mismatch) get a finite big-M so the assignment stays well defined.
      double big = 0;
      for (Eigen::Index q = 0; q < cost.size(); ++q)
        if (std::isfinite(cost.data()[q])) big = std::max(big, cost.data()[q]);
      big = 1e6 * (big + 1.0);
      for (Eigen::Index q = 0; q < cost.size(); ++q)
        if (!std::isfinite(cost.data()[q])) cost.data()[q] = big;
      const AssignmentResult as = solveAssignment(cost);
      res.costs.push_back(cost);
      res.total_cost += as.total_cost;
      res.order[i + 1].resize(m);
      for (std::size_t j = 0; j < m; ++j) res.order[i + 1][j] = as.row_to_col[j];
    }
  }
  // Normalize realizations: x_mode scale α with ‖C v α‖ = ‖wᵀB/α‖, reference entry of b real > 0.
  if (opt.normalize) {
    std::vector<Eigen::Index> ref(m, 0);
    for (std::size_t i = 0; i < p; ++i)
      for (std::size_t j = 0; j < m; ++j) {
        const Mode& mo = md[i].modes[res.order[i][j]];
        const Eigen::VectorXcd c = pts[i].C.cast<cd>() * md[i].V.col(mo.first);
        const Eigen::RowVectorXcd b = md[i].W.col(mo.first).transpose() * pts[i].B.cast<cd>();
        if (i == 0) b.cwiseAbs().maxCoeff(&ref[j]);
        const double bn = b.norm(), cn = c.norm();
        double mag = (bn > 0 && cn > 0) ? std::sqrt(bn / cn) : 1.0;
        cd alpha = mag;
        const cd br = b(ref[j]);
        if (std::abs(br) > 0) {
          // b/α has arg(b_ref) − arg α = 0.
          alpha = std::polar(mag, std::arg(br));
          if (!mo.isPair()) alpha = br.real() >= 0 ? mag : -mag;
        }
        md[i].V.col(mo.first) *= alpha;
        md[i].W.col(mo.first) /= alpha;
        if (mo.isPair()) {
          md[i].V.col(mo.second) = md[i].V.col(mo.first).conjugate();
          md[i].W.col(mo.second) = md[i].W.col(mo.first).conjugate();
        }
      }
  }
  // Aligned real modal forms.
  res.model.method = "modal_alignment";
  res.model.dt = pts[0].dt;
  res.model.grid = grid;
  for (std::size_t i = 0; i < p; ++i) {
    ModalDecomposition d = md[i];
    d.modes.clear();
    for (std::size_t j = 0; j < m; ++j) d.modes.push_back(md[i].modes[res.order[i][j]]);
    const RealModalForm f = realModalForm(pts[i], d);
    if (i == 0) res.offset = f.offset;
    res.aligned.push_back(f.system);
    res.T.push_back(f.T);
    LocalModel lm;
    lm.F = f.system.A;
    lm.G = f.system.B;
    lm.H = f.system.C;
    lm.D = f.system.D;
    lm.zbar = Eigen::VectorXd::Zero(f.system.nx());
    lm.ubar = Eigen::VectorXd::Zero(f.system.nu());
    lm.ybar = Eigen::VectorXd::Zero(f.system.ny());
    res.model.points.push_back(std::move(lm));
  }
  res.model.validate();
  return res;
}

}  // namespace snaprom
