#include "mor/balanced_matching.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "linalg/lyapunov.h"

namespace snaprom {

void BalancedMatchingOptions::validate() const {
  if (order <= 0) throw OptionError("balanced_matching.order", std::to_string(order), "must be > 0");
  matching.validate();
}

std::string BalancedMatchingResult::summary() const {
  std::ostringstream s;
  s << "balanced truncation with HSV pairing (seed 000 Remark 3): " << matching.subsets.size()
    << " HSV trajectories over " << hsv.size() << " points, kept " << order
    << " states; pointwise bound 2Σ σ_truncated: max " << max_bound << ", mean " << mean_bound;
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

ModalDecomposition balancingDecomposition(const StateSpace& sys, double scale, Eigen::VectorXd* hsv) {
  const Eigen::Index n = sys.nx();
  Eigen::MatrixXd P, Q;
  try {
    if (sys.continuous()) {
      P = solveContinuousLyapunov(sys.A, sys.B * sys.B.transpose());
      Q = solveContinuousLyapunov(sys.A.transpose(), sys.C.transpose() * sys.C);
    } else {
      P = solveDiscreteLyapunov(sys.A, sys.B * sys.B.transpose());
      Q = solveDiscreteLyapunov(sys.A.transpose(), sys.C.transpose() * sys.C);
    }
  } catch (const NumericalError& e) {
    throw InputError(std::string("balanced truncation needs a stable system: ") + e.what());
  }
  const Eigen::MatrixXd L = psdFactor(P), R = psdFactor(Q);
  Eigen::BDCSVD<Eigen::MatrixXd> svd(R.transpose() * L, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  if (s.size() < n || !(s(n - 1) > 1e-12 * s(0)))
    throw NumericalError("balanced truncation: the system is not minimal (" + std::to_string(s.size()) +
                         " of " + std::to_string(n) +
                         " Hankel singular values above 1e-12 σ_max); reduce "
                         "its uncontrollable/unobservable part first");
  const Eigen::VectorXd isq = s.head(n).cwiseSqrt().cwiseInverse();
  ModalDecomposition d;
  d.lambda = (s.head(n) / scale).cast<std::complex<double>>();
  d.V = (L * svd.matrixV().leftCols(n) * isq.asDiagonal()).cast<std::complex<double>>();
  d.W = (R * svd.matrixU().leftCols(n) * isq.asDiagonal()).cast<std::complex<double>>();
  d.conjugate.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    d.conjugate[static_cast<std::size_t>(i)] = i;
    Mode m;
    m.first = i;
    m.lambda = d.lambda(i);
    d.modes.push_back(m);
  }
  d.biorthogonality_error = (d.W.transpose() * d.V - Eigen::MatrixXcd::Identity(n, n)).cwiseAbs().maxCoeff();
  if (d.biorthogonality_error > 1e-6)
    d.warnings.push_back(
        {"ill_conditioned_balancing", "‖T⁻¹T − I‖ = " + std::to_string(d.biorthogonality_error) +
                                          " (Hankel singular values over " +
                                          std::to_string(std::log10(s(0) / s(n - 1))) + " decades)"});
  if (hsv) *hsv = s.head(n);
  return d;
}

BalancedMatchingResult balancedTruncationMatching(const std::vector<StateSpace>& points0, const Grid& grid,
                                                  const BalancedMatchingOptions& opt) {
  opt.validate();
  BalancedMatchingResult res;
  const std::size_t ng = points0.size();
  if (ng == 0) throw InputError("balanced matching: no grid points");
  std::vector<StateSpace> pts = points0;
  for (std::size_t k = 0; k < ng; ++k) pts[k].validate("point " + std::to_string(k));
  if (opt.order > pts[0].nx())
    throw OptionError("balanced_matching.order", std::to_string(opt.order),
                      "must be ≤ n_x = " + std::to_string(pts[0].nx()));
  std::vector<ModalDecomposition> md(ng);
  res.hsv.resize(ng);
  for (std::size_t k = 0; k < ng; ++k) {
    try {
      md[k] = balancingDecomposition(pts[k], 1.0, &res.hsv[k]);
    } catch (const Error& e) {
      throw InputError("balanced matching: point " + std::to_string(k) + ": " + e.what());
    }
  }
  double smax = 0;
  for (const auto& h : res.hsv) smax = std::max(smax, h(0));
  for (auto& d : md) {
    d.lambda /= smax;
    for (auto& m : d.modes) m.lambda /= smax;
  }
  // First the matching alone (subsets and their mean σ), then the kept set: the largest means.
  ModalMatchingOptions mo = opt.matching;
  mo.match_only = true;
  mo.keep.clear();
  mo.residualize = false;
  const ModalMatchingResult probe = modalMatching(pts, grid, mo, md);
  if (!probe.consistent)
    throw NumericalError("balanced matching: HSV trajectories change rank along the grid; refine the grid");
  std::vector<Eigen::Index> order(probe.subsets.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<Eigen::Index>(i);
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return probe.subsets[a].mean_frequency > probe.subsets[b].mean_frequency;
  });
  Eigen::Index kept = 0;
  for (Eigen::Index s : order) {
    if (kept >= opt.order) break;
    mo.keep.push_back(s);
    kept += probe.subsets[s].rank;
  }
  if (kept != opt.order)
    res.warnings.push_back(
        {"order_raised", "order " + std::to_string(opt.order) + " raised to " + std::to_string(kept) +
                             ": a kept HSV subset is merged (repeated or crossing values)"});
  mo.match_only = false;
  res.matching = modalMatching(pts, grid, mo, std::move(md));
  res.order = kept;
  for (std::size_t k = 0; k < ng; ++k) {
    double b = 0;
    for (const auto& s : res.matching.subsets)
      if (!s.kept)
        for (auto i : s.members[k]) b += 2.0 * res.matching.decompositions[k].lambda(i).real() * smax;
    res.max_bound = std::max(res.max_bound, b);
    res.mean_bound += b / double(ng);
  }
  res.reduced = res.matching.reduced;
  res.reduced.method = "balanced_matching";
  for (const auto& w : res.matching.warnings) res.warnings.push_back(w);
  return res;
}

}  // namespace snaprom
