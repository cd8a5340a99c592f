#include "mor/rate_stability.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace snaprom {

const char* toString(RateStabilityStatus s) {
  switch (s) {
    case RateStabilityStatus::certified:
      return "certified";
    case RateStabilityStatus::not_certified:
      return "not_certified";
    case RateStabilityStatus::inconclusive:
      return "inconclusive";
    case RateStabilityStatus::solver_failure:
      return "solver_failure";
  }
  return "?";
}

void RateStabilityOptions::validate() const {
  if (rate.empty())
    throw OptionError("rate_stability.rate", "[]", "needs one rate bound (or one per parameter)");
  for (double v : rate)
    if (!(v >= 0) || !std::isfinite(v))
      throw OptionError("rate_stability.rate", std::to_string(v), "must be finite and ≥ 0");
  if (basis.size == 0 && (degree < 0 || degree > 4))
    throw OptionError("rate_stability.degree", std::to_string(degree), "must be in [0, 4]");
  if (basis.size > 0 && (!basis.value || !basis.gradient))
    throw OptionError("rate_stability.basis", std::to_string(basis.size),
                      "needs value and gradient functions");
  if (!(max_condition > 1) || !std::isfinite(max_condition))
    throw OptionError("rate_stability.max_condition", std::to_string(max_condition),
                      "must be finite and > 1");
  if (step_samples < 2)
    throw OptionError("rate_stability.step_samples", std::to_string(step_samples), "must be ≥ 2");
  if (!(refuse_tolerance > 0))
    throw OptionError("rate_stability.refuse_tolerance", std::to_string(refuse_tolerance), "must be > 0");
  if (!(verify_tolerance >= 0))
    throw OptionError("rate_stability.verify_tolerance", std::to_string(verify_tolerance), "must be ≥ 0");
  solver.validate();
}

LyapunovBasis polynomialLyapunovBasis(const Grid& grid, int degree) {
  if (degree < 0) throw OptionError("rate_stability.degree", std::to_string(degree), "must be ≥ 0");
  const Eigen::Index d = grid.dimension();
  if (grid.size() == 0 || d == 0) throw InputError("polynomial Lyapunov basis: empty grid");
  Eigen::VectorXd c(d), h(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    const double lo = grid.points().col(i).minCoeff(), hi = grid.points().col(i).maxCoeff();
    c(i) = 0.5 * (lo + hi);
    h(i) = hi > lo ? 0.5 * (hi - lo) : 1.0;
  }
  // Exponent tuples of total degree ≤ degree, constant first.
  std::vector<std::vector<int>> ex;
  std::vector<int> cur(d, 0);
  for (int total = 0; total <= degree; ++total) {
    std::function<void(Eigen::Index, int)> rec = [&](Eigen::Index i, int left) {
      if (i == d - 1) {
        cur[i] = left;
        ex.push_back(cur);
        return;
      }
      for (int e = left; e >= 0; --e) {
        cur[i] = e;
        rec(i + 1, left - e);
      }
    };
    rec(0, total);
  }
  LyapunovBasis b;
  b.size = static_cast<Eigen::Index>(ex.size());
  b.affine = degree <= 1;
  for (const auto& e : ex) {
    std::string n;
    for (Eigen::Index i = 0; i < d; ++i)
      if (e[i] > 0) {
        const std::string p = grid.parameterNames().size() > static_cast<std::size_t>(i)
                                  ? grid.parameterNames()[i]
                                  : "rho" + std::to_string(i);
        n += (n.empty() ? "" : "·") + std::string("ξ(") + p + ")" +
             (e[i] > 1 ? "^" + std::to_string(e[i]) : "");
      }
    b.names.push_back(n.empty() ? "1" : n);
  }
  b.value = [ex, c, h](const Eigen::VectorXd& rho) {
    Eigen::VectorXd f(ex.size());
    for (std::size_t j = 0; j < ex.size(); ++j) {
      double v = 1;
      for (Eigen::Index i = 0; i < c.size(); ++i) v *= std::pow((rho(i) - c(i)) / h(i), ex[j][i]);
      f(j) = v;
    }
    return f;
  };
  b.gradient = [ex, c, h](const Eigen::VectorXd& rho) {
    Eigen::MatrixXd g(ex.size(), c.size());
    for (std::size_t j = 0; j < ex.size(); ++j)
      for (Eigen::Index q = 0; q < c.size(); ++q) {
        if (ex[j][q] == 0) {
          g(j, q) = 0;
          continue;
        }
        double v = ex[j][q] / h(q);
        for (Eigen::Index i = 0; i < c.size(); ++i)
          v *= std::pow((rho(i) - c(i)) / h(i), i == q ? ex[j][i] - 1 : ex[j][i]);
        g(j, q) = v;
      }
    return g;
  };
  return b;
}

std::string RateStabilityResult::summary() const {
  std::ostringstream s;
  s << "rate-bounded stability (seed 002 Sec. III-C, P(ρ) = Σ f_j(ρ) P_j over " << basis_names.size()
    << " basis functions, |ρ̇| ≤ [";
  for (Eigen::Index i = 0; i < rate.size(); ++i) s << (i ? ", " : "") << rate(i);
  s << "] /s, " << (continuous ? "continuous" : "discrete") << " time): " << toString(status);
  if (!message.empty()) s << " — " << message;
  if (std::isfinite(margin)) s << "; margin " << margin << (continuous ? " 1/s" : " per step");
  if (std::isfinite(solver_objective)) s << "; SDP t* = " << solver_objective;
  if (midpoints_checked) s << "; max λ(L) at the midpoints " << midpoint_max_eig_L;
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

namespace {

// Rate vertices (continuous: ρ̇ ∈ {±ν_i}) or steps Δ (discrete) at grid point rho.
std::vector<Eigen::VectorXd> rateSet(const Eigen::VectorXd& nu, bool continuous, double dt, bool affine,
                                     int samples, const Eigen::VectorXd& rho, const Eigen::VectorXd& lo,
                                     const Eigen::VectorXd& hi) {
  const Eigen::Index d = nu.size();
  std::vector<std::vector<double>> axis(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    double a = -nu(i), b = nu(i);
    if (!continuous) {
      a = std::max(-nu(i) * dt, lo(i) - rho(i));
      b = std::min(nu(i) * dt, hi(i) - rho(i));
    }
    if (!(b > a)) {
      axis[i] = {0.5 * (a + b)};
    } else if (continuous || affine) {
      axis[i] = {a, b};
    } else {
      for (int q = 0; q < samples; ++q) axis[i].push_back(a + (b - a) * q / (samples - 1));
    }
  }
  std::vector<Eigen::VectorXd> out(1, Eigen::VectorXd::Zero(d));
  for (Eigen::Index i = 0; i < d; ++i) {
    std::vector<Eigen::VectorXd> next;
    for (const auto& v : out)
      for (double x : axis[i]) {
        Eigen::VectorXd w = v;
        w(i) = x;
        next.push_back(w);
      }
    out.swap(next);
  }
  return out;
}

double maxEig(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}

}  // namespace

RateStabilityResult rateBoundedStability(const std::vector<Eigen::MatrixXd>& A0, double dt, const Grid& grid,
                                         const RateStabilityOptions& opt) {
  opt.validate();
  RateStabilityResult res;
  const std::size_t ng = A0.size();
  if (ng == 0) throw InputError("rate-bounded stability: no grid points");
  if (static_cast<Eigen::Index>(ng) != grid.size())
    throw InputError("rate-bounded stability: " + std::to_string(ng) + " models for " +
                     std::to_string(grid.size()) + " grid points");
  if (!(dt >= 0) || !std::isfinite(dt))
    throw InputError("rate-bounded stability: dt = " + std::to_string(dt));
  const Eigen::Index n = A0[0].rows(), d = grid.dimension();
  for (std::size_t k = 0; k < ng; ++k)
    if (A0[k].rows() != n || A0[k].cols() != n || !A0[k].allFinite())
      throw InputError("rate-bounded stability: A at point " + std::to_string(k) + " is " +
                       std::to_string(A0[k].rows()) + " × " + std::to_string(A0[k].cols()) +
                       (A0[k].allFinite() ? "" : " with non-finite entries") + ", expected " +
                       std::to_string(n) + " × " + std::to_string(n));
  if (n == 0) throw InputError("rate-bounded stability: n_z = 0");
  if (opt.rate.size() != 1 && static_cast<Eigen::Index>(opt.rate.size()) != d)
    throw OptionError("rate_stability.rate", std::to_string(opt.rate.size()) + " values",
                      "needs 1 or n_rho = " + std::to_string(d));
  res.continuous = dt == 0.0;
  res.rate.resize(d);
  for (Eigen::Index i = 0; i < d; ++i) res.rate(i) = opt.rate.size() == 1 ? opt.rate[0] : opt.rate[i];
  const LyapunovBasis basis = opt.basis.size > 0 ? opt.basis : polynomialLyapunovBasis(grid, opt.degree);
  res.basis_names = basis.names;
  if (res.basis_names.size() != static_cast<std::size_t>(basis.size))
    for (Eigen::Index j = static_cast<Eigen::Index>(res.basis_names.size()); j < basis.size; ++j)
      res.basis_names.push_back("f" + std::to_string(j));
  res.exact_in_rate = res.continuous || basis.affine;
  // Continuous time: time scaled so that max ‖A_k‖₂ = 1 (ρ̇ scales alike), the SDP's units.
  std::vector<Eigen::MatrixXd> A = A0;
  Eigen::VectorXd nu = res.rate;
  if (res.continuous) {
    double s = 0;
    for (const auto& a : A0)
      if (a.size()) s = std::max(s, Eigen::JacobiSVD<Eigen::MatrixXd>(a).singularValues()(0));
    res.time_scale = s > 0 ? s : 1.0;
    for (auto& a : A) a /= res.time_scale;
    nu /= res.time_scale;
  }
  Eigen::VectorXd lo(d), hi(d);
  for (Eigen::Index i = 0; i < d; ++i) {
    lo(i) = grid.points().col(i).minCoeff();
    hi(i) = grid.points().col(i).maxCoeff();
  }
  const Eigen::Index nb = basis.size, npair = n * (n + 1) / 2;
  std::vector<std::pair<Eigen::Index, Eigen::Index>> pairs;
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = a; b < n; ++b) pairs.emplace_back(a, b);
  auto E = [&](Eigen::Index q) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    M(pairs[q].first, pairs[q].second) = 1;
    M(pairs[q].second, pairs[q].first) = 1;
    return M;
  };
  auto evalBasis = [&](const Eigen::VectorXd& rho) {
    Eigen::VectorXd f = basis.value(rho);
    if (f.size() != nb || !f.allFinite())
      throw InputError("rate-bounded stability: basis returned " + std::to_string(f.size()) + " values for " +
                       std::to_string(nb) + " functions");
    return f;
  };
  auto evalGrad = [&](const Eigen::VectorXd& rho) {
    Eigen::MatrixXd g = basis.gradient(rho);
    if (g.rows() != nb || g.cols() != d || !g.allFinite())
      throw InputError("rate-bounded stability: basis gradient is " + std::to_string(g.rows()) + " × " +
                       std::to_string(g.cols()) + ", expected " + std::to_string(nb) + " × " +
                       std::to_string(d));
    return g;
  };

  SdpProblem sdp;
  sdp.variables = nb * npair + 1;
  const Eigen::Index tvar = sdp.variables;  // 1-based matrix index of t
  sdp.c = Eigen::VectorXd::Zero(sdp.variables);
  sdp.c(tvar - 1) = -1.0;  // minimize −t
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  std::vector<std::vector<Eigen::VectorXd>> sets(ng);
  {
    ScopedTimer t(res.timings, "sdp_setup");
    for (std::size_t k = 0; k < ng; ++k) {
      const Eigen::VectorXd rho = grid.point(static_cast<Eigen::Index>(k));
      const Eigen::VectorXd f = evalBasis(rho);
      // P(ρ_k) − I ⪰ 0 and κI − P(ρ_k) ⪰ 0.
      const Eigen::Index b1 = static_cast<Eigen::Index>(sdp.block_sizes.size());
      sdp.block_sizes.push_back(n);
      sdp.block_sizes.push_back(n);
      sdp.add(0, b1, I);
      sdp.add(0, b1 + 1, -opt.max_condition * I);
      for (Eigen::Index j = 0; j < nb; ++j)
        for (Eigen::Index q = 0; q < npair; ++q) {
          if (f(j) == 0.0) continue;
          const Eigen::MatrixXd Eq = f(j) * E(q);
          sdp.add(1 + j * npair + q, b1, Eq);
          sdp.add(1 + j * npair + q, b1 + 1, -Eq);
        }
      // −L_k(P) − tI ⪰ 0 for every rate vertex / step.
      sets[k] = rateSet(nu, res.continuous, dt, basis.affine, opt.step_samples, rho, lo, hi);
      std::vector<Eigen::MatrixXd> S(npair);  // AᵀE + EA (continuous) or AᵀEA (discrete)
      for (Eigen::Index q = 0; q < npair; ++q) {
        const Eigen::MatrixXd Eq = E(q);
        S[q] = res.continuous ? Eigen::MatrixXd(A[k].transpose() * Eq + Eq * A[k])
                              : Eigen::MatrixXd(A[k].transpose() * Eq * A[k]);
      }
      const Eigen::MatrixXd g = res.continuous ? evalGrad(rho) : Eigen::MatrixXd();
      for (const Eigen::VectorXd& r : sets[k]) {
        const Eigen::Index b = static_cast<Eigen::Index>(sdp.block_sizes.size());
        sdp.block_sizes.push_back(n);
        sdp.add(tvar, b, -I);
        const Eigen::VectorXd fn = res.continuous ? f : evalBasis(rho + r);
        const Eigen::VectorXd dr = res.continuous ? Eigen::VectorXd(g * r) : Eigen::VectorXd();
        for (Eigen::Index j = 0; j < nb; ++j)
          for (Eigen::Index q = 0; q < npair; ++q) {
            const Eigen::MatrixXd L = res.continuous ? Eigen::MatrixXd(f(j) * S[q] + dr(j) * E(q))
                                                     : Eigen::MatrixXd(fn(j) * S[q] - f(j) * E(q));
            sdp.add(1 + j * npair + q, b, -L);
          }
      }
    }
  }
  res.variables = sdp.variables;
  res.blocks = static_cast<Eigen::Index>(sdp.block_sizes.size());
  SdpSolution sol;
  {
    ScopedTimer t(res.timings, "csdp");
    sol = solveWithCsdp(sdp, opt.solver);
  }
  res.solver_code = sol.code;
  res.solver_log = sol.log;
  if (!sol.has_solution) {
    res.status = RateStabilityStatus::solver_failure;
    res.message = sol.message;
    return res;
  }
  res.solver_objective = sol.y(tvar - 1);
  res.P_basis.assign(nb, Eigen::MatrixXd::Zero(n, n));
  for (Eigen::Index j = 0; j < nb; ++j)
    for (Eigen::Index q = 0; q < npair; ++q) {
      const double v = sol.y(j * npair + q);
      res.P_basis[j](pairs[q].first, pairs[q].second) = v;
      res.P_basis[j](pairs[q].second, pairs[q].first) = v;
    }
  auto P = [&](const Eigen::VectorXd& rho) {
    const Eigen::VectorXd f = evalBasis(rho);
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index j = 0; j < nb; ++j) M += f(j) * res.P_basis[j];
    return M;
  };
  auto lmi = [&](const Eigen::MatrixXd& Ak, const Eigen::VectorXd& rho, const Eigen::VectorXd& r) {
    const Eigen::MatrixXd Pk = P(rho);
    if (!res.continuous) return Eigen::MatrixXd(Ak.transpose() * P(rho + r) * Ak - Pk);
    const Eigen::VectorXd dr = evalGrad(rho) * r;
    Eigen::MatrixXd L = Ak.transpose() * Pk + Pk * Ak;
    for (Eigen::Index j = 0; j < nb; ++j) L += dr(j) * res.P_basis[j];
    return L;
  };
  // Independent re-check of the certificate by eigenvalues.
  double minP = INFINITY, maxP = 0, maxL = -INFINITY;
  for (std::size_t k = 0; k < ng; ++k) {
    const Eigen::VectorXd rho = grid.point(static_cast<Eigen::Index>(k));
    const Eigen::MatrixXd Pk = P(rho);
    res.P_grid.push_back(Pk);
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Pk, Eigen::EigenvaluesOnly).eigenvalues();
    minP = std::min(minP, ev.minCoeff());
    maxP = std::max(maxP, ev.maxCoeff());
    for (const auto& r : sets[k]) {
      const double m = maxEig(lmi(A[k], rho, r));
      if (m > maxL) {
        maxL = m;
        res.worst_point = static_cast<Eigen::Index>(k);
      }
    }
  }
  const double unit = res.continuous ? res.time_scale : 1.0;  // L in the model's time units
  res.min_eig_P = minP;
  res.max_eig_L = maxL * unit;
  res.margin = maxP > 0 ? -maxL / maxP * unit : NAN;
  const bool verified = minP > 0 && maxP > 0 && -maxL >= opt.verify_tolerance * maxP;
  const bool trusted = sol.code == 0 || sol.code == 3;
  if (sol.code == 3)
    res.warnings.push_back({"sdp_partial", "csdp reached only partial accuracy (exit code 3)"});
  if (verified) {
    res.status = RateStabilityStatus::certified;
    res.message = "P(ρ) re-checked: min λ(P) = " + std::to_string(minP) +
                  ", max λ(L) = " + std::to_string(res.max_eig_L);
  } else if (trusted && res.solver_objective < -opt.refuse_tolerance) {
    res.status = RateStabilityStatus::not_certified;
    res.message = "no P(ρ) of this basis with I ⪯ P ⪯ " + std::to_string(opt.max_condition) +
                  "·I satisfies the LMIs (best max λ(L) = " + std::to_string(-res.solver_objective) +
                  " in scaled units); stability under these rates is not proven";
  } else if (trusted) {
    res.status = RateStabilityStatus::inconclusive;
    res.message = "SDP optimum t* = " + std::to_string(res.solver_objective) +
                  " is within the tolerances of 0: on the boundary of the certifiable rates";
  } else {
    res.status = RateStabilityStatus::solver_failure;
    res.message = sol.message;
  }
  // 1-D grids: the same LMIs between the grid points (A interpolated entry-wise, as LpvModel::at).
  if (d == 1 && ng >= 2 && res.status == RateStabilityStatus::certified) {
    double m = -INFINITY;
    for (std::size_t k = 0; k + 1 < ng; ++k) {
      const Eigen::VectorXd rho = 0.5 * (grid.point(k) + grid.point(k + 1));
      const Eigen::MatrixXd Am = 0.5 * (A[k] + A[k + 1]);
      for (const auto& r : rateSet(nu, res.continuous, dt, basis.affine, opt.step_samples, rho, lo, hi))
        m = std::max(m, maxEig(lmi(Am, rho, r)));
    }
    res.midpoints_checked = true;
    res.midpoint_max_eig_L = m * unit;
    if (!(m < 0))
      res.warnings.push_back({"midpoint_lmi", "the certificate's LMI fails between grid points (max λ(L) = " +
                                                  std::to_string(m * unit) +
                                                  "): stability is certified at the grid points only"});
  }
  return res;
}

RateStabilityResult rateBoundedStability(const LpvModel& model, const RateStabilityOptions& options) {
  std::vector<Eigen::MatrixXd> A;
  for (const auto& p : model.points) A.push_back(p.F);
  return rateBoundedStability(A, model.dt, model.grid, options);
}

}  // namespace snaprom
