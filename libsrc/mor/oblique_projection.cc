#include "mor/oblique_projection.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "linalg/lyapunov.h"
#include "mor/butterworth.h"

namespace snaprom {

void ObliqueProjectionOptions::validate() const {
  if (order < 0)
    throw OptionError("oblique.order", std::to_string(order), "must be ≥ 0 (0: choose by epsilon)");
  if (!(epsilon > 0)) throw OptionError("oblique.epsilon", std::to_string(epsilon), "must be > 0");
  if (input_filter_order < 0 || input_filter_order > 12)
    throw OptionError("oblique.input_filter_order", std::to_string(input_filter_order), "must be in [0, 12]");
  if (output_filter_order < 0 || output_filter_order > 12)
    throw OptionError("oblique.output_filter_order", std::to_string(output_filter_order),
                      "must be in [0, 12]");
  if (!(input_filter_cutoff > 0))
    throw OptionError("oblique.input_filter_cutoff", std::to_string(input_filter_cutoff), "must be > 0");
  if (!(output_filter_cutoff > 0))
    throw OptionError("oblique.output_filter_cutoff", std::to_string(output_filter_cutoff), "must be > 0");
  if (!(unstable_weight > 0))
    throw OptionError("oblique.unstable_weight", std::to_string(unstable_weight), "must be > 0");
  if (!(stability_margin >= 0))
    throw OptionError("oblique.stability_margin", std::to_string(stability_margin), "must be ≥ 0");
  split.validate();
}

std::string ObliqueProjectionResult::summary() const {
  std::ostringstream s;
  s << "oblique projection: n_z = " << order << " (" << n_unstable << " unstable/marginal kept; "
    << order_reason << ") over " << points.size()
    << " grid points; max ‖W_kᵀV − I‖ = " << max_biorthogonality_error;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto& p = points[k];
    s << "\n  point " << k << ": σ₁ = " << (p.hsv.size() ? p.hsv(0) : 0.0)
      << ", tail trace(Σ₂²) = " << p.tail_energy << ", max " << (reduced.dt == 0 ? "Re" : "|") << "λ reduced "
      << p.max_real_reduced << " (full " << p.max_real_full << "), unstable reduced/full "
      << p.n_unstable_reduced << "/" << p.n_unstable_full;
  }
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

namespace {

Eigen::MatrixXd orthBasis(const Eigen::MatrixXd& X, Eigen::Index r) {
  Eigen::BDCSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeThinU);
  return svd.matrixU().leftCols(std::min<Eigen::Index>(r, svd.matrixU().cols()));
}

struct PointFactors {
  Eigen::MatrixXd Lc, Lo;  // n_x × ·, embedded in the original coordinates (stable part)
  Eigen::MatrixXd Ubasis;  // n_x × n_u,k: unstable right invariant subspace (orthonormal)
  Eigen::MatrixXd Uleft;   // n_x × n_u,k: rows of T⁻¹ for the unstable part, transposed
  double residual = 0;
  Eigen::VectorXcd poles;  // eigenvalues of A when the shared Schur form was used, else empty
  bool has_poles = false;
  Warnings warnings;
};

double lyapResidual(const LyapunovResult& r) {
  return r.relative_residual;
}

// Unweighted Gramians of a model without unstable or marginal modes: one Schur form of A serves the
// stability test, both Stein/Lyapunov equations (the observability one through the flipped form, see
// linalg/lyapunov.h) and the pole report. Returns false (and leaves f alone) when A has modes outside
// the stable region of opt.split, which go through stableSplit.
bool stableGramianFactors(const StateSpace& g, const ObliqueProjectionOptions& opt, PointFactors& f) {
  const Eigen::Index n = g.nx();
  const RealSchurForm sf = realSchurForm(g.A);
  const Eigen::VectorXcd ev = sf.eigenvalues();
  // The stable-mode rule of stableSplit (mor/stable_split.cc).
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (!(g.continuous() ? ev(i).real() < -opt.split.margin : std::abs(ev(i)) < 1.0 - opt.split.margin))
      return false;
  LyapunovOptions lo;
  const bool cont = g.continuous();
  // Low-rank right-hand sides B Bᵀ and Cᵀ C (seed 002 eq. 4), factored.
  const Eigen::MatrixXd Ct = g.C.transpose();
  const LyapunovResult rc = cont ? solveContinuousLyapunovFactored(sf, g.A, g.B, false, lo)
                                 : solveDiscreteLyapunovFactored(sf, g.A, g.B, false, lo);
  const LyapunovResult ro = cont ? solveContinuousLyapunovFactored(sf, g.A, Ct, true, lo)
                                 : solveDiscreteLyapunovFactored(sf, g.A, Ct, true, lo);
  f.residual = std::max(lyapResidual(rc), lyapResidual(ro));
  for (const auto& w : rc.warnings) f.warnings.push_back(w);
  for (const auto& w : ro.warnings) f.warnings.push_back(w);
  f.Lc = psdFactor(rc.X);
  f.Lo = psdFactor(ro.X);
  f.Ubasis.resize(n, 0);
  f.Uleft.resize(n, 0);
  f.poles = ev;
  f.has_poles = true;
  return true;
}

PointFactors gramianFactors(const StateSpace& g, const ObliqueProjectionOptions& opt) {
  PointFactors f;
  if (opt.input_filter_order == 0 && opt.output_filter_order == 0 && stableGramianFactors(g, opt, f))
    return f;
  const StableSplitResult sp = stableSplit(g, opt.split);
  for (const auto& w : sp.warnings) f.warnings.push_back(w);
  const Eigen::Index n = g.nx(), ns = sp.n_stable;
  f.Ubasis = n - ns > 0 ? orthBasis(sp.T.rightCols(n - ns), n - ns) : Eigen::MatrixXd(n, 0);
  f.Uleft = sp.Tinv.bottomRows(n - ns).transpose();
  if (ns == 0) {
    f.Lc.resize(n, 0);
    f.Lo.resize(n, 0);
    return f;
  }
  const StateSpace& s = sp.stable;
  const bool cont = g.continuous();
  LyapunovOptions lo;
  // Input weighting (eq. 8a): [A  B C_i; 0  A_i], input [B D_i; B_i].
  Eigen::MatrixXd Aa = s.A, Ba = s.B;
  if (opt.input_filter_order > 0) {
    const StateSpace wi = butterworth(opt.input_filter_order, opt.input_filter_cutoff, g.nu(), g.dt);
    const Eigen::Index nf = wi.nx();
    Aa = Eigen::MatrixXd::Zero(ns + nf, ns + nf);
    Aa.topLeftCorner(ns, ns) = s.A;
    Aa.topRightCorner(ns, nf) = s.B * wi.C;
    Aa.bottomRightCorner(nf, nf) = wi.A;
    Ba.resize(ns + nf, g.nu());
    Ba << s.B * wi.D, wi.B;
  }
  const LyapunovResult rc = cont ? solveContinuousLyapunov(Aa, Ba * Ba.transpose(), lo)
                                 : solveDiscreteLyapunov(Aa, Ba * Ba.transpose(), lo);
  // Output weighting (eq. 8b): [A 0; B_o C  A_o], output [D_o C  C_o].
  Eigen::MatrixXd Ao = s.A, Co = s.C;
  if (opt.output_filter_order > 0) {
    const StateSpace wo = butterworth(opt.output_filter_order, opt.output_filter_cutoff, g.ny(), g.dt);
    const Eigen::Index nf = wo.nx();
    Ao = Eigen::MatrixXd::Zero(ns + nf, ns + nf);
    Ao.topLeftCorner(ns, ns) = s.A;
    Ao.bottomLeftCorner(nf, ns) = wo.B * s.C;
    Ao.bottomRightCorner(nf, nf) = wo.A;
    Co.resize(g.ny(), ns + nf);
    Co << wo.D * s.C, wo.C;
  }
  const LyapunovResult ro = cont ? solveContinuousLyapunov(Ao.transpose(), Co.transpose() * Co, lo)
                                 : solveDiscreteLyapunov(Ao.transpose(), Co.transpose() * Co, lo);
  f.residual = std::max(lyapResidual(rc), lyapResidual(ro));
  // A and Aᵀ have the same eigenvalues: the two equations' eigenvalue warnings are one finding.
  for (const auto* ws : {&rc.warnings, &ro.warnings})
    for (const auto& w : *ws)
      if (std::none_of(f.warnings.begin(), f.warnings.end(),
                       [&](const Warning& v) { return v.code == w.code && v.message == w.message; }))
        f.warnings.push_back(w);
  const Eigen::MatrixXd Lcs = psdFactor(rc.X.topLeftCorner(ns, ns));
  const Eigen::MatrixXd Los = psdFactor(ro.X.topLeftCorner(ns, ns));
  f.Lc = sp.T.leftCols(ns) * Lcs;
  f.Lo = sp.Tinv.topRows(ns).transpose() * Los;
  return f;
}

}  // namespace

ObliqueProjectionResult obliqueProjection(const std::vector<StateSpace>& points0, const Grid& grid,
                                          const ObliqueProjectionOptions& opt,
                                          const ObliqueGramianFactors* given, const Progress& progress) {
  opt.validate();
  ObliqueProjectionResult res;
  const std::size_t ng = points0.size();
  if (ng == 0) throw InputError("oblique projection: no grid points");
  if (static_cast<Eigen::Index>(ng) != grid.size())
    throw InputError("oblique projection: " + std::to_string(ng) + " models for " +
                     std::to_string(grid.size()) + " grid points");
  std::vector<StateSpace> pts = points0;
  for (std::size_t k = 0; k < ng; ++k) {
    pts[k].validate("point " + std::to_string(k));
    if (pts[k].nx() != pts[0].nx() || pts[k].nu() != pts[0].nu() || pts[k].ny() != pts[0].ny() ||
        pts[k].dt != pts[0].dt)
      throw InputError("oblique projection: point " + std::to_string(k) + " has n_x/n_u/n_y/dt " +
                       std::to_string(pts[k].nx()) + "/" + std::to_string(pts[k].nu()) + "/" +
                       std::to_string(pts[k].ny()) + "/" + std::to_string(pts[k].dt) + ", point 0 has " +
                       std::to_string(pts[0].nx()) + "/" + std::to_string(pts[0].nu()) + "/" +
                       std::to_string(pts[0].ny()) + "/" + std::to_string(pts[0].dt));
  }
  const Eigen::Index n = pts[0].nx();
  const bool cont = pts[0].continuous();
  if (given) {
    if (given->Lc.size() != ng || given->Lo.size() != ng)
      throw InputError("oblique projection: " + std::to_string(given->Lc.size()) + "/" +
                       std::to_string(given->Lo.size()) + " Gramian factors for " + std::to_string(ng) +
                       " points");
    for (std::size_t k = 0; k < ng; ++k)
      if (given->Lc[k].rows() != n || given->Lo[k].rows() != n)
        throw InputError("oblique projection: Gramian factors of point " + std::to_string(k) + " have " +
                         std::to_string(given->Lc[k].rows()) + "/" + std::to_string(given->Lo[k].rows()) +
                         " rows, expected n_x = " + std::to_string(n));
  }
  // Step 1: factors and per-point SVDs.
  std::vector<PointFactors> F(ng);
  std::vector<Eigen::MatrixXd> U1(ng);
  res.points.resize(ng);
  {
    ScopedTimer t(res.timings, "gramians");
    // Exceptions (InputError, NumericalError of the Lyapunov solvers) leave the OpenMP region through
    // core/parallel_for.h with their types.
    std::mutex m;
    std::size_t done = 0;
    reportProgress(progress, "Gramians", 0, ng);
    parallelFor(ng, [&](std::size_t k) {
      if (given) {
        F[k].Lc = given->Lc[k];
        F[k].Lo = given->Lo[k];
        F[k].Ubasis.resize(n, 0);
        F[k].Uleft.resize(n, 0);
      } else {
        F[k] = gramianFactors(pts[k], opt);
      }
      std::lock_guard<std::mutex> lock(m);
      reportProgress(progress, "Gramians", ++done, ng);
    });
  }
  std::vector<Eigen::MatrixXd> Uk(ng);
  {
    ScopedTimer t(res.timings, "hankel_svd");
    for (std::size_t k = 0; k < ng; ++k) {
      for (const auto& w : F[k].warnings)
        res.warnings.push_back({w.code, "point " + std::to_string(k) + ": " + w.message});
      auto& rep = res.points[k];
      rep.lyapunov_residual = F[k].residual;
      rep.n_unstable_full = F[k].Ubasis.cols();
      if (F[k].Lc.cols() == 0 || F[k].Lo.cols() == 0) {
        rep.hsv.resize(0);
        U1[k].resize(F[k].Lc.cols(), 0);
        continue;
      }
      Eigen::BDCSVD<Eigen::MatrixXd> svd(F[k].Lc.transpose() * F[k].Lo, Eigen::ComputeThinU);
      rep.hsv = svd.singularValues();
      U1[k] = svd.matrixU();
    }
  }
  // Order (trace(Σ₂²) < ε or given).
  Eigen::Index nun = 0;
  for (std::size_t k = 0; k < ng; ++k) nun = std::max(nun, F[k].Ubasis.cols());
  res.n_unstable = nun;
  Eigen::Index r_needed = 0;
  for (std::size_t k = 0; k < ng; ++k) {
    auto& rep = res.points[k];
    const Eigen::VectorXd s2 = rep.hsv.array().square();
    const double total = s2.sum();
    const double eps = opt.relative_epsilon ? opt.epsilon * total : opt.epsilon;
    Eigen::Index r = 0;
    double tail = total;
    while (r < s2.size() && !(tail < eps)) tail -= s2(r++);
    rep.order_needed = r;
    r_needed = std::max(r_needed, r);
  }
  Eigen::Index rs;
  if (opt.order > 0) {
    if (opt.order < nun)
      throw OptionError("oblique.order", std::to_string(opt.order),
                        "must be ≥ the " + std::to_string(nun) + " unstable/marginal modes that are kept");
    rs = opt.order - nun;
    res.order_reason = "given";
  } else {
    rs = r_needed;
    res.order_reason = std::string("trace(Σ₂²) < ") + std::to_string(opt.epsilon) +
                       (opt.relative_epsilon ? " · trace(Σ²)" : "");
  }
  Eigen::Index max_rank = 0;
  for (std::size_t k = 0; k < ng; ++k) max_rank = std::max<Eigen::Index>(max_rank, res.points[k].hsv.size());
  if (rs > max_rank) {
    res.warnings.push_back({"order_clipped", "stable order " + std::to_string(rs) +
                                                 " exceeds the Gramian rank " + std::to_string(max_rank) +
                                                 "; using " + std::to_string(max_rank)});
    rs = max_rank;
  }
  for (std::size_t k = 0; k < ng; ++k) {
    auto& rep = res.points[k];
    const Eigen::Index m = rep.hsv.size();
    const Eigen::Index r = std::min(rs, m);
    rep.tail_energy = m > r ? rep.hsv.tail(m - r).squaredNorm() : 0.0;
    rep.bt_error_bound = m > r ? 2.0 * rep.hsv.tail(m - r).sum() : 0.0;
  }
  // Step 2: fixed basis V (Prop. 3): unstable subspaces first, then the stable directions.
  Eigen::MatrixXd V(n, 0);
  {
    ScopedTimer t(res.timings, "basis");
    Eigen::MatrixXd Vu(n, 0);
    if (nun > 0) {
      Eigen::Index tot = 0;
      for (std::size_t k = 0; k < ng; ++k) tot += F[k].Ubasis.cols();
      Eigen::MatrixXd stack(n, tot);
      Eigen::Index c = 0;
      for (std::size_t k = 0; k < ng; ++k) {
        stack.middleCols(c, F[k].Ubasis.cols()) = F[k].Ubasis;
        c += F[k].Ubasis.cols();
      }
      Vu = orthBasis(stack, nun);
    }
    Eigen::MatrixXd Vs(n, 0);
    if (rs > 0) {
      Eigen::MatrixXd stack(n, 0);
      for (std::size_t k = 0; k < ng; ++k) {
        const Eigen::Index r = std::min<Eigen::Index>(rs, U1[k].cols());
        if (r == 0) continue;
        Eigen::MatrixXd Ub = orthBasis(F[k].Lc * U1[k].leftCols(r), r);  // Sec. III-D: svd(L_c U(:,1:n_z))
        if (opt.hsv_weighting) Ub = Ub * res.points[k].hsv.head(r).asDiagonal();  // eq. (25)
        if (Vu.cols() > 0) Ub -= Vu * (Vu.transpose() * Ub);
        Eigen::MatrixXd s2(n, stack.cols() + r);
        s2 << stack, Ub;
        stack.swap(s2);
      }
      Eigen::BDCSVD<Eigen::MatrixXd> svd(stack, Eigen::ComputeThinU);
      res.basis_singular_values = svd.singularValues();
      Vs = svd.matrixU().leftCols(std::min<Eigen::Index>(rs, svd.matrixU().cols()));
    }
    V.resize(n, Vu.cols() + Vs.cols());
    V << Vu, Vs;
  }
  res.V = V;
  res.order = V.cols();
  const Eigen::Index nz = V.cols();
  if (nz == 0) throw InputError("oblique projection: reduced order is 0");
  // Step 3: test spaces W_k = L_o Q R⁻ᵀ with QR of L_oᵀV (augmented by the unstable left subspace).
  LpvModel& lpv = res.reduced;
  lpv.method = "oblique_projection";
  lpv.dt = pts[0].dt;
  lpv.grid = grid;
  lpv.V = V;
  res.W.resize(ng);
  {
    ScopedTimer t(res.timings, "test_spaces");
    for (std::size_t k = 0; k < ng; ++k) {
      Eigen::MatrixXd Lo = F[k].Lo;
      if (F[k].Uleft.cols() > 0) {
        double lon = 1.0;
        if (Lo.cols() > 0) {
          Eigen::JacobiSVD<Eigen::MatrixXd> s(Lo.transpose() * Lo);
          lon = std::sqrt(std::max(s.singularValues()(0), 1e-300));
        }
        Eigen::MatrixXd La(n, Lo.cols() + F[k].Uleft.cols());
        La << Lo, (opt.unstable_weight * lon) * F[k].Uleft;
        Lo.swap(La);
      }
      if (Lo.cols() < nz)
        throw NumericalError("oblique projection: point " + std::to_string(k) +
                             ": observability factor has rank " + std::to_string(Lo.cols()) +
                             " < n_z = " + std::to_string(nz));
      const Eigen::MatrixXd M = Lo.transpose() * V;
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(M);
      const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(M.rows(), nz);
      const Eigen::MatrixXd R = qr.matrixQR().topRows(nz).triangularView<Eigen::Upper>();
      const double dmin = R.diagonal().cwiseAbs().minCoeff(), dmax = R.diagonal().cwiseAbs().maxCoeff();
      if (!(dmin > 1e-13 * dmax))
        res.warnings.push_back({"singular_test_space", "point " + std::to_string(k) +
                                                           ": L_oᵀV is rank deficient (" +
                                                           std::to_string(dmin / dmax) + ")"});
      // W = L_o Q R⁻ᵀ  ⇔  Wᵀ = R⁻¹ Qᵀ L_oᵀ.
      const Eigen::MatrixXd Wt = R.triangularView<Eigen::Upper>().solve(Q.transpose() * Lo.transpose());
      res.W[k] = Wt.transpose();
      res.max_biorthogonality_error = std::max(
          res.max_biorthogonality_error, (Wt * V - Eigen::MatrixXd::Identity(nz, nz)).cwiseAbs().maxCoeff());
      LocalModel lm;
      lm.F = Wt * pts[k].A * V;
      lm.G = Wt * pts[k].B;
      lm.H = pts[k].C * V;
      lm.D = pts[k].D;
      lm.zbar = Eigen::VectorXd::Zero(nz);
      lm.ubar = Eigen::VectorXd::Zero(pts[k].nu());
      lm.ybar = Eigen::VectorXd::Zero(pts[k].ny());
      lm.W = res.W[k];
      lm.hsv = res.points[k].hsv;
      // Frozen-point stability report (seed 002 Sec. III-C).
      auto& rep = res.points[k];
      auto measure = [&](const Eigen::VectorXcd& ev, Eigen::Index& unstable) {
        double m = cont ? -INFINITY : 0.0;
        unstable = 0;
        for (Eigen::Index i = 0; i < ev.size(); ++i) {
          const auto l = ev(i);
          const double v = cont ? l.real() : std::abs(l);
          m = std::max(m, v);
          if (cont ? v >= -opt.stability_margin : v >= 1.0 - opt.stability_margin) ++unstable;
        }
        return m;
      };
      Eigen::Index dummy = 0;
      auto eigenvalues = [](const Eigen::MatrixXd& A) {
        Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
        return Eigen::VectorXcd(es.eigenvalues());
      };
      rep.max_real_reduced = measure(eigenvalues(lm.F), rep.n_unstable_reduced);
      rep.poles_full = F[k].has_poles ? F[k].poles : eigenvalues(pts[k].A);
      rep.max_real_full = measure(rep.poles_full, dummy);
      if (rep.n_unstable_reduced > rep.n_unstable_full)
        res.warnings.push_back({"unstable_reduced", "point " + std::to_string(k) + ": reduced model has " +
                                                        std::to_string(rep.n_unstable_reduced) +
                                                        " unstable/marginal poles, the full model " +
                                                        std::to_string(rep.n_unstable_full)});
      lm.diagnostics["max_real_eig"] = rep.max_real_reduced;
      lm.diagnostics["unstable_poles"] = double(rep.n_unstable_reduced);
      lpv.points.push_back(std::move(lm));
    }
  }
  lpv.validate();
  return res;
}

ObliqueProjectionResult balancedTruncation(const StateSpace& g, const ObliqueProjectionOptions& options) {
  return obliqueProjection({g}, Grid::fromValues({0.0}), options);
}

}  // namespace snaprom
