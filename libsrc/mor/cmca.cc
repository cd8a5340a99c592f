#include "mor/cmca.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.h"

namespace snaprom {

void CmcaOptions::validate() const {
  if (!(margin >= 0)) throw OptionError("cmca.margin", std::to_string(margin), "must be ≥ 0");
  if (omit_unstable && sigma > 0)
    throw OptionError("cmca.sigma", std::to_string(sigma), "omit_unstable uses the unshifted costs (σ = 0)");
  if (intensity.size() > 0 && intensity.rows() != intensity.cols())
    throw OptionError("cmca.intensity",
                      std::to_string(intensity.rows()) + " × " + std::to_string(intensity.cols()),
                      "must be square");
}

std::string CmcaResult::summary() const {
  std::ostringstream s;
  s << "CMCA (seed 001 eqs. 16–22, σ = " << sigma
    << (omitted_unstable ? ", unstable modes omitted as in Table 2" : "") << "): ranking";
  for (std::size_t q = 0; q < ranking.size() && q < 12; ++q)
    s << " " << ranking[q] << (unstable[ranking[q]] ? "*" : "") << "(" << composite(ranking[q]) << ")";
  if (ranking.size() > 12) s << " …";
  s << "  (* unstable/marginal, retained)";
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

std::vector<Eigen::Index> CmcaResult::select(Eigen::Index count) const {
  std::vector<Eigen::Index> out;
  for (auto j : ranking)
    if (unstable[j] || static_cast<Eigen::Index>(out.size()) < count) out.push_back(j);
  std::sort(out.begin(), out.end());
  return out;
}

CmcaResult cmca(const ModalAlignmentResult& al, const std::vector<StateSpace>& pts, const CmcaOptions& opt) {
  opt.validate();
  CmcaResult r;
  const std::size_t p = al.aligned.size();
  if (pts.size() != p)
    throw InputError("CMCA: " + std::to_string(pts.size()) + " models for " + std::to_string(p) +
                     " aligned points");
  if (!opt.disturbance_input.empty() && opt.disturbance_input.size() != p)
    throw InputError("CMCA: " + std::to_string(opt.disturbance_input.size()) + " disturbance matrices for " +
                     std::to_string(p) + " points");
  const std::size_t m = al.order.empty() ? 0 : al.order[0].size();
  r.cost = Eigen::MatrixXd::Zero(p, m);
  r.unstable.assign(m, false);
  const bool cont = pts[0].continuous();
  bool anyUnstable = false;
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      const auto l = al.mode(i, j).lambda;
      if (cont ? l.real() >= -opt.margin : std::abs(l) >= 1 - opt.margin) {
        r.unstable[j] = true;
        anyUnstable = true;
      }
    }
  r.sigma = opt.omit_unstable ? 0.0 : opt.sigma >= 0 ? opt.sigma : (anyUnstable ? al.sigma : 0.0);
  r.omitted_unstable = opt.omit_unstable && anyUnstable;
  for (std::size_t i = 0; i < p; ++i) {
    StateSpace g = pts[i];
    if (!opt.disturbance_input.empty()) {
      g.B = opt.disturbance_input[i];
      if (g.B.rows() != g.nx())
        throw InputError("CMCA: disturbance input of point " + std::to_string(i) + " has " +
                         std::to_string(g.B.rows()) + " rows, expected n_x = " + std::to_string(g.nx()));
      if (opt.intensity.size() > 0) {
        if (opt.intensity.rows() != g.B.cols())
          throw InputError("CMCA: intensity is " + std::to_string(opt.intensity.rows()) + " × " +
                           std::to_string(opt.intensity.cols()) +
                           ", expected n_w = " + std::to_string(g.B.cols()));
        Eigen::LLT<Eigen::MatrixXd> llt(opt.intensity);
        if (llt.info() != Eigen::Success) throw InputError("CMCA: intensity is not positive definite");
        g.B = g.B * Eigen::MatrixXd(llt.matrixL());
      }
    }
    g.D = Eigen::MatrixXd::Zero(g.ny(), g.nu());
    const auto& md = al.decompositions[i];
    std::vector<Eigen::Index> idx, owner;
    for (std::size_t j = 0; j < m; ++j) {
      const Mode& mo = al.mode(i, j);
      if (opt.omit_unstable && r.unstable[j]) continue;  // Table 2: left out of the costs
      idx.push_back(mo.first);
      owner.push_back(static_cast<Eigen::Index>(j));
      if (mo.isPair()) {
        idx.push_back(mo.second);
        owner.push_back(static_cast<Eigen::Index>(j));
      }
    }
    if (idx.empty()) continue;
    const PoleResidue pr = shifted(poleResidue(g, md, idx, false), r.sigma);
    for (Eigen::Index a = 0; a < pr.lambda.size(); ++a)
      if (cont ? !(pr.lambda(a).real() < 0) : !(std::abs(pr.lambda(a)) < 1))
        throw InputError("CMCA: point " + std::to_string(i) + " is not stable after the shift σ = " +
                         std::to_string(r.sigma) + "; give a larger sigma");
    const Eigen::VectorXd v = modalCosts(pr);  // eq. (19)
    for (Eigen::Index a = 0; a < v.size(); ++a) r.cost(i, owner[a]) += v(a);
  }
  r.composite = r.cost.colwise().sum().transpose();  // eq. (21)
  r.ranking.resize(m);
  std::iota(r.ranking.begin(), r.ranking.end(), 0);
  std::stable_sort(r.ranking.begin(), r.ranking.end(), [&](Eigen::Index a, Eigen::Index b) {
    if (r.unstable[a] != r.unstable[b]) return static_cast<bool>(r.unstable[a]);
    return std::abs(r.composite(a)) > std::abs(r.composite(b));  // eq. (22)
  });
  return r;
}

}  // namespace snaprom
