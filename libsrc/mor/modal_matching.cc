#include "mor/modal_matching.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "core/error.h"

namespace snaprom {

using cd = std::complex<double>;

void ModalMatchingOptions::validate() const {
  if (!(tol > 0 && tol < 0.5))
    throw OptionError("modal_matching.tol", std::to_string(tol), "must be in (0, 0.5)");
  if (!(band_low >= 0) || !(band_high >= band_low))
    throw OptionError("modal_matching.band",
                      "[" + std::to_string(band_low) + ", " + std::to_string(band_high) + "]",
                      "need 0 ≤ band_low ≤ band_high");
  if (!(repeat_tol >= 0 && repeat_tol < 1e-2))
    throw OptionError("modal_matching.repeat_tol", std::to_string(repeat_tol), "must be in [0, 0.01)");
  if (reference_point < -1)
    throw OptionError("modal_matching.reference_point", std::to_string(reference_point), "must be ≥ −1");
  modal.validate();
}

const char* toString(SubsetKind k) {
  switch (k) {
    case SubsetKind::single:
      return "single";
    case SubsetKind::conjugate_pair:
      return "conjugate_pair";
    case SubsetKind::special:
      return "special";
  }
  return "single";
}

Eigen::VectorXcd MatchedSubset::eigenvaluesAt(const std::vector<ModalDecomposition>& md,
                                              std::size_t k) const {
  Eigen::VectorXcd e(members[k].size());
  for (std::size_t i = 0; i < members[k].size(); ++i) e(i) = md[k].lambda(members[k][i]);
  return e;
}

std::string ModalMatchingResult::summary() const {
  std::ostringstream s;
  Eigen::Index nk = 0, nr = 0, nspecial = 0;
  for (const auto& m : subsets) {
    if (m.kept) {
      ++nk;
      nr += m.rank;
    }
    if (m.kind == SubsetKind::special) ++nspecial;
  }
  s << "modal matching: " << subsets.size() << " subsets (" << nspecial << " special, " << merges
    << " special merges) over " << decompositions.size() << " grid points, "
    << (consistent ? "consistent" : "INCONSISTENT ranks") << "; kept " << nk << " subsets = " << nr
    << " states";
  if (!Vr.empty()) s << ", max ‖W_rᵀV_r − I‖ = " << max_biorthogonality_error;
  for (const auto& w : warnings) s << "\n  warning [" << w.code << "]: " << w.message;
  return s.str();
}

Eigen::MatrixXd rankOneMatchingMetric(const ModalDecomposition& a, const ModalDecomposition& b) {
  const Eigen::MatrixXcd WtV = a.W.transpose() * b.V;  // w_{k,i}ᵀ v_{k+1,j}
  const Eigen::MatrixXcd VtW = a.V.transpose() * b.W;  // w_{k+1,j}ᵀ v_{k,i}
  return WtV.cwiseAbs().cwiseProduct(VtW.cwiseAbs());
}

namespace {

struct UnionFind {
  std::vector<Eigen::Index> p;
  explicit UnionFind(Eigen::Index n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  Eigen::Index find(Eigen::Index x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(Eigen::Index a, Eigen::Index b) { p[find(a)] = find(b); }
};

double oneNorm(const Eigen::MatrixXcd& M) {
  return M.cwiseAbs().colwise().sum().maxCoeff();
}

// Real basis / test basis of the projector Σ_{i∈idx} v_i w_iᵀ (idx closed under conjugation).
void realBases(const ModalDecomposition& md, const std::vector<Eigen::Index>& idx, Eigen::MatrixXd& V,
               Eigen::MatrixXd& W) {
  const Eigen::Index n = md.V.rows();
  std::set<Eigen::Index> in(idx.begin(), idx.end());
  V.resize(n, static_cast<Eigen::Index>(idx.size()));
  W.resize(n, static_cast<Eigen::Index>(idx.size()));
  Eigen::Index c = 0;
  for (Eigen::Index i : idx) {
    const Eigen::Index p = md.conjugate[i];
    if (!in.count(p))
      throw NumericalError("modal matching: kept eigenvalue " + std::to_string(i) +
                           " without its conjugate partner in the same set");
    if (p == i) {
      V.col(c) = md.V.col(i).real();
      W.col(c) = md.W.col(i).real();
      ++c;
    } else if (md.lambda(i).imag() > 0) {
      V.col(c) = md.V.col(i).real();
      V.col(c + 1) = md.V.col(i).imag();
      W.col(c) = 2.0 * md.W.col(i).real();
      W.col(c + 1) = -2.0 * md.W.col(i).imag();
      c += 2;
    }
  }
}

// V_0 = leading left singular vectors of Π = V Wᵀ (eq. 31) without forming Π.
Eigen::MatrixXd projectorRangeSvd(const Eigen::MatrixXd& V, const Eigen::MatrixXd& W) {
  const Eigen::Index r = V.cols();
  if (r == 0) return Eigen::MatrixXd(V.rows(), 0);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(V);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(V.rows(), r);
  const Eigen::MatrixXd R = Q.transpose() * V;
  Eigen::BDCSVD<Eigen::MatrixXd> svd(R * W.transpose(), Eigen::ComputeThinU);
  return Q * svd.matrixU();
}

// Adds the "+"-separated reasons of `more` to `r` that it does not hold yet.
void addReasons(std::string& r, const std::string& more) {
  std::stringstream ss(more);
  for (std::string ev; std::getline(ss, ev, '+');) {
    if (ev.empty() || ("+" + r + "+").find("+" + ev + "+") != std::string::npos) continue;
    r += (r.empty() ? "" : "+") + ev;
  }
}

std::string classify(const std::vector<ModalDecomposition>& md, std::size_t k,
                     const std::vector<Eigen::Index>& at_k, const std::vector<Eigen::Index>& at_k1) {
  bool realK = false, cplxK = false, realK1 = false, cplxK1 = false;
  for (auto i : at_k) (md[k].lambda(i).imag() == 0 ? realK : cplxK) = true;
  for (auto j : at_k1) (md[k + 1].lambda(j).imag() == 0 ? realK1 : cplxK1) = true;
  if ((cplxK && realK1 && !cplxK1) || (realK && !cplxK && cplxK1)) return "complex_real";
  double minsep = INFINITY, scale = 1.0;
  for (std::size_t a = 0; a < at_k1.size(); ++a)
    for (std::size_t b = a + 1; b < at_k1.size(); ++b) {
      const cd la = md[k + 1].lambda(at_k1[a]), lb = md[k + 1].lambda(at_k1[b]);
      if (md[k + 1].conjugate[at_k1[a]] == at_k1[b]) continue;
      minsep = std::min(minsep, std::abs(la - lb));
      scale = std::max(scale, std::abs(la));
    }
  if (minsep <= 1e-6 * scale) return "repeated";
  if (realK != realK1 || cplxK != cplxK1) return "complex_real";
  return "crossing";
}

}  // namespace

namespace {

ModalMatchingResult matchImpl(const std::vector<StateSpace>& points0, const Grid& grid,
                              const ModalMatchingOptions& opt, std::vector<ModalDecomposition>* given) {
  opt.validate();
  ModalMatchingResult res;
  const std::size_t ng = points0.size();
  if (ng == 0) throw InputError("modal matching: no grid points");
  if (static_cast<Eigen::Index>(ng) != grid.size())
    throw InputError("modal matching: " + std::to_string(ng) + " models for " + std::to_string(grid.size()) +
                     " grid points");
  std::vector<StateSpace> pts = points0;
  for (std::size_t k = 0; k < ng; ++k) {
    pts[k].validate("point " + std::to_string(k));
    if (pts[k].nx() != pts[0].nx() || pts[k].nu() != pts[0].nu() || pts[k].ny() != pts[0].ny() ||
        pts[k].dt != pts[0].dt)
      throw InputError("modal matching: point " + std::to_string(k) + " has n_x/n_u/n_y/dt " +
                       std::to_string(pts[k].nx()) + "/" + std::to_string(pts[k].nu()) + "/" +
                       std::to_string(pts[k].ny()) + "/" + std::to_string(pts[k].dt) + ", point 0 has " +
                       std::to_string(pts[0].nx()) + "/" + std::to_string(pts[0].nu()) + "/" +
                       std::to_string(pts[0].ny()) + "/" + std::to_string(pts[0].dt));
  }
  const Eigen::Index n = pts[0].nx();
  if (given) {
    if (given->size() != ng)
      throw InputError("modal matching: " + std::to_string(given->size()) + " decompositions for " +
                       std::to_string(ng) + " grid points");
    for (std::size_t k = 0; k < ng; ++k) {
      const ModalDecomposition& d = (*given)[k];
      if (d.lambda.size() != n || d.V.rows() != n || d.V.cols() != n || d.W.rows() != n || d.W.cols() != n ||
          static_cast<Eigen::Index>(d.conjugate.size()) != n)
        throw InputError("modal matching: decomposition " + std::to_string(k) + " does not have " +
                         std::to_string(n) + " terms of length " + std::to_string(n));
    }
    res.decompositions = std::move(*given);
  } else {
    ScopedTimer t(res.timings, "eigendecomposition");
    res.decompositions = modalDecompositions(pts, opt.modal);
  }
  for (std::size_t k = 0; k < ng; ++k)
    for (const auto& w : res.decompositions[k].warnings)
      res.warnings.push_back({w.code, "point " + std::to_string(k) + ": " + w.message});
  const auto& md = res.decompositions;
  // Step 1: one subset per eigenvalue at the first point.
  auto repeated = [&](std::size_t k, Eigen::Index a, Eigen::Index b) {
    const cd la = md[k].lambda(a), lb = md[k].lambda(b);
    return std::abs(la - lb) <= opt.repeat_tol * std::max(1.0, std::abs(la));
  };
  std::vector<MatchedSubset> S;
  {
    UnionFind uf0(n);
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = a + 1; b < n; ++b)
        if (repeated(0, a, b)) uf0.unite(a, b);
    std::map<Eigen::Index, std::vector<Eigen::Index>> g0;
    for (Eigen::Index i = 0; i < n; ++i) g0[uf0.find(i)].push_back(i);
    for (auto& [root, mem] : g0) {
      (void)root;
      MatchedSubset m;
      m.members.assign(ng, {});
      m.members[0] = mem;
      if (mem.size() > 1) {
        m.kind = SubsetKind::special;
        m.reason = "repeated";
      }
      S.push_back(std::move(m));
    }
  }
  {
    ScopedTimer t(res.timings, "matching");
    for (std::size_t k = 0; k + 1 < ng; ++k) {
      const Eigen::Index ns = static_cast<Eigen::Index>(S.size());
      const Eigen::MatrixXcd WtV = md[k].W.transpose() * md[k + 1].V;
      const Eigen::MatrixXcd VtW = md[k].V.transpose() * md[k + 1].W;
      Eigen::MatrixXd M(ns, n);
      for (Eigen::Index s = 0; s < ns; ++s) {
        const auto& mem = S[s].members[k];
        if (mem.empty()) {
          M.row(s).setZero();
        } else if (mem.size() == 1) {
          const Eigen::Index i = mem[0];
          M.row(s) = WtV.row(i).cwiseAbs().cwiseProduct(VtW.row(i).cwiseAbs());
        } else {
          const Eigen::Index r = static_cast<Eigen::Index>(mem.size());
          Eigen::MatrixXcd VI(n, r), WI(n, r), a(r, n), b(r, n);
          for (Eigen::Index c = 0; c < r; ++c) {
            VI.col(c) = md[k].V.col(mem[c]);
            WI.col(c) = md[k].W.col(mem[c]);
            a.row(c) = WtV.row(mem[c]);
            b.row(c) = VtW.row(mem[c]);
          }
          const double normPi = oneNorm(VI * WI.transpose());  // once per merged subset
          const Eigen::MatrixXcd P = VI * a, Q = WI * b;       // columns p_j, q_j
          for (Eigen::Index j = 0; j < n; ++j)
            M(s, j) = P.col(j).cwiseAbs().sum() * Q.col(j).cwiseAbs().maxCoeff() / normPi;
        }
      }
      res.metrics.push_back(M);
      UnionFind uf(ns + n);
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = a + 1; b < n; ++b)
          if (repeated(k + 1, a, b)) uf.unite(ns + a, ns + b);
      for (Eigen::Index s = 0; s < ns; ++s)
        for (Eigen::Index j = 0; j < n; ++j)
          if (M(s, j) >= opt.tol) uf.unite(s, ns + j);
      // Step 2 of Sec. 3.4 on the rank-one projectors of the two points (independent of the subsets
      // formed so far): entries neither paired nor unpaired. "Most" of them out of tolerance means the
      // step is too large; a few mean close trajectories. Eigenvalues repeated at their point are left
      // out (their eigenvectors are not unique, eq. 13), and so is the subset structure: after a merge
      // of trajectories that separate again their rank-one terms match cleanly (no false alarm).
      std::vector<char> repK(n, 0), repK1(n, 0);
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = a + 1; b < n; ++b) {
          if (repeated(k, a, b)) repK[a] = repK[b] = 1;
          if (repeated(k + 1, a, b)) repK1[a] = repK1[b] = 1;
        }
      Eigen::Index nspecial_entries = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (repK[i]) continue;
        for (Eigen::Index j = 0; j < n; ++j) {
          if (repK1[j]) continue;
          const double m1 = std::abs(WtV(i, j)) * std::abs(VtW(i, j));
          if (m1 >= opt.tol && std::abs(m1 - 1.0) >= opt.tol) ++nspecial_entries;
        }
      }
      if (nspecial_entries > std::max<Eigen::Index>(2, n / 2)) {
        res.coarse_steps.push_back(static_cast<Eigen::Index>(k));
        res.warnings.push_back({"coarse_grid", "step " + std::to_string(k) + " → " + std::to_string(k + 1) +
                                                   ": " + std::to_string(nspecial_entries) +
                                                   " metric entries outside the tolerance; refine the grid"});
      }
      std::map<Eigen::Index, std::pair<std::vector<Eigen::Index>, std::vector<Eigen::Index>>> comp;
      for (Eigen::Index s = 0; s < ns; ++s)
        if (!S[s].members[k].empty()) comp[uf.find(s)].first.push_back(s);
      for (Eigen::Index j = 0; j < n; ++j) comp[uf.find(ns + j)].second.push_back(j);
      std::vector<MatchedSubset> next;
      std::vector<char> used(ns, 0);
      for (auto& [root, c] : comp) {
        (void)root;
        auto& [subs, modes] = c;
        MatchedSubset m;
        m.members.assign(ng, {});
        Eigen::Index rank_k = 0;
        for (Eigen::Index s : subs) {
          used[s] = 1;
          for (std::size_t q = 0; q <= k; ++q)
            m.members[q].insert(m.members[q].end(), S[s].members[q].begin(), S[s].members[q].end());
          rank_k += static_cast<Eigen::Index>(S[s].members[k].size());
          if (S[s].kind == SubsetKind::special) {
            m.kind = SubsetKind::special;
            addReasons(m.reason, S[s].reason);
          }
        }
        for (auto& q : m.members) std::sort(q.begin(), q.end());
        m.members[k + 1] = modes;
        if (subs.size() > 1 || rank_k != static_cast<Eigen::Index>(modes.size()) ||
            (subs.size() == 1 && modes.size() > 1)) {
          if (subs.size() > 1) ++res.merges;
          // Classify the event of this step. A special subset carried on unchanged (one subset, same
          // rank, same real/complex pattern) keeps its reasons; new events are appended ("a+b").
          auto realCount = [&](std::size_t q, const std::vector<Eigen::Index>& idx) {
            return std::count_if(idx.begin(), idx.end(),
                                 [&](Eigen::Index i) { return md[q].lambda(i).imag() == 0; });
          };
          const bool carried = m.kind == SubsetKind::special && subs.size() == 1 &&
                               rank_k == static_cast<Eigen::Index>(modes.size()) &&
                               realCount(k, m.members[k]) == realCount(k + 1, modes);
          m.kind = SubsetKind::special;
          if (!carried) addReasons(m.reason, classify(md, k, m.members[k], modes));
        }
        if (rank_k != static_cast<Eigen::Index>(modes.size())) {
          res.consistent = false;
          if (res.coarse_steps.empty() || res.coarse_steps.back() != static_cast<Eigen::Index>(k))
            res.coarse_steps.push_back(static_cast<Eigen::Index>(k));
          res.warnings.push_back({"rank_change", "step " + std::to_string(k) + " → " + std::to_string(k + 1) +
                                                     ": a group of " + std::to_string(rank_k) +
                                                     " eigenvalues maps to " + std::to_string(modes.size()) +
                                                     "; refine the grid"});
        }
        next.push_back(std::move(m));
      }
      S = std::move(next);
    }
  }
  // Merge subsets holding conjugate trajectories (Sec. 3.2, last paragraph).
  {
    const Eigen::Index ns = static_cast<Eigen::Index>(S.size());
    UnionFind uf(ns);
    for (std::size_t k = 0; k < ng; ++k) {
      std::vector<Eigen::Index> owner(n, -1);
      for (Eigen::Index s = 0; s < ns; ++s)
        for (auto i : S[s].members[k]) owner[i] = s;
      for (Eigen::Index i = 0; i < n; ++i)
        if (owner[i] >= 0 && owner[md[k].conjugate[i]] >= 0) uf.unite(owner[i], owner[md[k].conjugate[i]]);
    }
    std::map<Eigen::Index, std::vector<Eigen::Index>> groups;
    for (Eigen::Index s = 0; s < ns; ++s) groups[uf.find(s)].push_back(s);
    std::vector<MatchedSubset> out;
    for (auto& [root, g] : groups) {
      (void)root;
      MatchedSubset m;
      m.members.assign(ng, {});
      bool special = false;
      for (auto s : g) {
        for (std::size_t q = 0; q < ng; ++q)
          m.members[q].insert(m.members[q].end(), S[s].members[q].begin(), S[s].members[q].end());
        if (S[s].kind == SubsetKind::special) {
          special = true;
          addReasons(m.reason, S[s].reason);
        }
      }
      for (auto& q : m.members) std::sort(q.begin(), q.end());
      m.kind =
          special ? SubsetKind::special : (g.size() == 2 ? SubsetKind::conjugate_pair : SubsetKind::single);
      out.push_back(std::move(m));
    }
    S = std::move(out);
  }
  for (auto& m : S) {
    m.rank = static_cast<Eigen::Index>(m.members[0].size());
    double f = 0;
    Eigen::Index cnt = 0;
    for (std::size_t k = 0; k < ng; ++k) {
      if (static_cast<Eigen::Index>(m.members[k].size()) != m.rank) res.consistent = false;
      for (auto i : m.members[k]) {
        f += std::abs(md[k].lambda(i));
        ++cnt;
      }
    }
    m.mean_frequency = cnt ? f / double(cnt) : 0.0;
  }
  std::stable_sort(S.begin(), S.end(), [](const MatchedSubset& a, const MatchedSubset& b) {
    return a.mean_frequency < b.mean_frequency;
  });
  // Selection (eq. 27).
  for (std::size_t s = 0; s < S.size(); ++s)
    S[s].kept = opt.keep.empty()
                    ? (S[s].mean_frequency >= opt.band_low && S[s].mean_frequency <= opt.band_high)
                    : false;
  for (auto s : opt.keep) {
    if (s < 0 || s >= static_cast<Eigen::Index>(S.size()))
      throw OptionError("modal_matching.keep", std::to_string(s),
                        "subset index out of range [0, " + std::to_string(S.size()) + ")");
    S[s].kept = true;
  }
  res.subsets = S;
  if (opt.match_only) return res;
  if (!res.consistent) {
    std::string where;
    std::size_t listed = 0, more = 0;
    for (const auto& w : res.warnings)
      if (w.code == "rank_change") (listed < 3 ? (where += "; " + w.message, ++listed) : ++more);
    if (more) where += "; " + std::to_string(more) + " more rank changes";
    throw NumericalError("modal matching: subset ranks change along the grid" + where + "; refine the grid");
  }

  ScopedTimer t(res.timings, "reconstruction");
  auto indexSet = [&](std::size_t k, bool kept) {
    std::vector<Eigen::Index> idx;
    for (const auto& m : S)
      if (m.kept == kept) idx.insert(idx.end(), m.members[k].begin(), m.members[k].end());
    std::sort(idx.begin(), idx.end());
    return idx;
  };
  const std::size_t kref = opt.reference_point < 0 ? ng / 2 : static_cast<std::size_t>(opt.reference_point);
  if (kref >= ng)
    throw OptionError("modal_matching.reference_point", std::to_string(opt.reference_point),
                      "must be < n_g = " + std::to_string(ng));
  Eigen::MatrixXd Vref, Wref, V0, V0t;
  realBases(md[kref], indexSet(kref, true), Vref, Wref);
  V0 = projectorRangeSvd(Vref, Wref);
  const Eigen::Index nr = V0.cols();
  if (nr == 0) throw InputError("modal matching: no subset kept (band or keep list selects nothing)");
  if (opt.residualize) {
    Eigen::MatrixXd Vt, Wt;
    realBases(md[kref], indexSet(kref, false), Vt, Wt);
    V0t = projectorRangeSvd(Vt, Wt);
  }
  LpvModel& lpv = res.reduced;
  lpv.method = "modal_matching";
  lpv.dt = pts[0].dt;
  lpv.grid = grid;
  res.Vr.resize(ng);
  res.Wr.resize(ng);
  for (std::size_t k = 0; k < ng; ++k) {
    Eigen::MatrixXd Vk, Wk;
    realBases(md[k], indexSet(k, true), Vk, Wk);
    auto build = [&](const Eigen::MatrixXd& Vb, const Eigen::MatrixXd& Wb, const Eigen::MatrixXd& V0b,
                     Eigen::MatrixXd& Vo, Eigen::MatrixXd& Wo) {
      const Eigen::MatrixXd WtV0 = Wb.transpose() * V0b;  // eq. (30): must have full rank
      Eigen::JacobiSVD<Eigen::MatrixXd> sv(WtV0);
      const auto& s = sv.singularValues();
      if (s.size() && s(s.size() - 1) < 1e-10 * s(0))
        res.warnings.push_back({"rank_condition", "point " + std::to_string(k) +
                                                      ": Π_r V_0 loses rank (eq. 30), σ_min/σ_max = " +
                                                      std::to_string(s(s.size() - 1) / s(0))});
      Vo = Vb * WtV0;                                                     // eq. (29)
      Wo = Wb * (Vb.transpose() * Vo) * (Vo.transpose() * Vo).inverse();  // eq. (29)
    };
    build(Vk, Wk, V0, res.Vr[k], res.Wr[k]);
    const Eigen::MatrixXd& Vr = res.Vr[k];
    const Eigen::MatrixXd& Wr = res.Wr[k];
    res.max_biorthogonality_error =
        std::max(res.max_biorthogonality_error,
                 (Wr.transpose() * Vr - Eigen::MatrixXd::Identity(nr, nr)).cwiseAbs().maxCoeff());
    LocalModel lm;
    lm.F = Wr.transpose() * pts[k].A * Vr;
    lm.G = Wr.transpose() * pts[k].B;
    lm.H = pts[k].C * Vr;
    lm.D = pts[k].D;
    if (opt.residualize && V0t.cols() > 0) {
      Eigen::MatrixXd Vtb, Wtb, Vt, Wt;
      realBases(md[k], indexSet(k, false), Vtb, Wtb);
      build(Vtb, Wtb, V0t, Vt, Wt);
      const Eigen::MatrixXd Art = Wr.transpose() * pts[k].A * Vt, Atr = Wt.transpose() * pts[k].A * Vr;
      const Eigen::MatrixXd At = Wt.transpose() * pts[k].A * Vt, Bt = Wt.transpose() * pts[k].B,
                            Ct = pts[k].C * Vt;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(At);
      if (!lu.isInvertible())
        throw InputError("modal matching: residualization needs invertible truncated dynamics at point " +
                         std::to_string(k) + " (a truncated subset has a zero eigenvalue)");
      if (pts[0].dt != 0.0)
        throw InputError("modal matching: residualization (eq. 32) is implemented for continuous time only");
      const Eigen::MatrixXd X = lu.solve(Atr), Y = lu.solve(Bt);  // eq. (32)
      lm.F -= Art * X;
      lm.G -= Art * Y;
      lm.H -= Ct * X;
      lm.D -= Ct * Y;
    }
    lm.zbar = Eigen::VectorXd::Zero(nr);
    lm.ubar = Eigen::VectorXd::Zero(pts[k].nu());
    lm.ybar = Eigen::VectorXd::Zero(pts[k].ny());
    lm.W = Wr;
    lpv.points.push_back(std::move(lm));
  }
  lpv.validate();
  return res;
}

}  // namespace

ModalMatchingResult modalMatching(const std::vector<StateSpace>& points, const Grid& grid,
                                  const ModalMatchingOptions& options) {
  return matchImpl(points, grid, options, nullptr);
}

ModalMatchingResult modalMatching(const std::vector<StateSpace>& points, const Grid& grid,
                                  const ModalMatchingOptions& options,
                                  std::vector<ModalDecomposition> decompositions) {
  return matchImpl(points, grid, options, &decompositions);
}

void GridRefinementOptions::validate() const {
  if (max_rounds < 0)
    throw OptionError("grid_refinement.max_rounds", std::to_string(max_rounds), "must be ≥ 0");
  if (max_points < 2)
    throw OptionError("grid_refinement.max_points", std::to_string(max_points), "must be ≥ 2");
}

std::string RefinedModalMatching::summary() const {
  std::ostringstream s;
  s << "grid refinement (seed 000 Sec. 3.4 step 2): " << added.size() << " points added in " << rounds
    << " rounds, " << grid.size() << " points"
    << (converged ? ", every step matches" : ", STILL FLAGGED steps (limit reached)") << "\n"
    << matching.summary();
  return s.str();
}

RefinedModalMatching modalMatchingWithRefinement(const std::vector<StateSpace>& points, const Grid& grid,
                                                 const ModelAtParameter& model_at,
                                                 const ModalMatchingOptions& options,
                                                 const GridRefinementOptions& refinement) {
  options.validate();
  refinement.validate();
  if (grid.dimension() != 1)
    throw OptionError("grid_refinement", std::to_string(grid.dimension()) + "-D grid",
                      "midpoint refinement needs a 1-D grid");
  if (static_cast<Eigen::Index>(points.size()) != grid.size())
    throw InputError("modal matching: " + std::to_string(points.size()) + " models for " +
                     std::to_string(grid.size()) + " grid points");
  if (!model_at) throw InputError("grid refinement: no model source for new grid points");
  RefinedModalMatching out;
  out.points = points;
  std::vector<double> rho(static_cast<std::size_t>(grid.size()));
  for (Eigen::Index k = 0; k < grid.size(); ++k) rho[static_cast<std::size_t>(k)] = grid.value(k);
  std::vector<ModalDecomposition> md = modalDecompositions(out.points, options.modal);
  ModalMatchingOptions probe = options;
  probe.match_only = true;
  Warnings stopped;
  for (;;) {
    const ModalMatchingResult r = modalMatching(
        out.points, Grid::fromValues(rho, grid.parameterNames().empty() ? "rho" : grid.parameterNames()[0]),
        probe, md);
    if (r.coarse_steps.empty()) break;
    if (out.rounds >= refinement.max_rounds ||
        static_cast<Eigen::Index>(rho.size() + r.coarse_steps.size()) > refinement.max_points) {
      out.converged = false;
      stopped.push_back({"refinement_limit", std::to_string(r.coarse_steps.size()) +
                                                 " steps still flagged after " + std::to_string(out.rounds) +
                                                 " rounds (max_rounds " +
                                                 std::to_string(refinement.max_rounds) + ", max_points " +
                                                 std::to_string(refinement.max_points) + ")"});
      break;
    }
    // Insert from the back so the indices of earlier steps stay valid.
    for (auto it = r.coarse_steps.rbegin(); it != r.coarse_steps.rend(); ++it) {
      const std::size_t k = static_cast<std::size_t>(*it);
      const double mid = 0.5 * (rho[k] + rho[k + 1]);
      StateSpace s = model_at(Eigen::VectorXd::Constant(1, mid));
      s.validate("model at ρ = " + std::to_string(mid));
      const StateSpace& p0 = out.points[0];
      if (s.nx() != p0.nx() || s.nu() != p0.nu() || s.ny() != p0.ny() || s.dt != p0.dt)
        throw InputError("grid refinement: the model at ρ = " + std::to_string(mid) +
                         " does not have the grid's n_x/n_u/n_y/dt");
      md.insert(md.begin() + static_cast<std::ptrdiff_t>(k + 1), modalDecomposition(s.A, options.modal));
      out.points.insert(out.points.begin() + static_cast<std::ptrdiff_t>(k + 1), std::move(s));
      rho.insert(rho.begin() + static_cast<std::ptrdiff_t>(k + 1), mid);
      out.added.push_back(mid);
    }
    ++out.rounds;
  }
  out.grid = Grid::fromValues(rho, grid.parameterNames().empty() ? "rho" : grid.parameterNames()[0]);
  out.matching = modalMatching(out.points, out.grid, options, std::move(md));
  for (auto& w : stopped) out.matching.warnings.push_back(w);
  return out;
}

}  // namespace snaprom
