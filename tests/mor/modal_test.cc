// Modal decomposition, Hungarian assignment, pole–residue norms and modal costs, modal alignment of
// shuffled grids (seed 001 Sec. 2.2 test), modal matching of crossing / repeated / complex–real
// trajectories (seed 000 Fig. 5) with consistent V_r, W_r, AGSSD and CMCA on synthetic grids.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "core/error.h"
#include "linalg/lyapunov.h"
#include "mor/agssd.h"
#include "mor/cmca.h"
#include "mor/hungarian.h"
#include "mor/modal_alignment.h"
#include "mor/modal_matching.h"
#include "mor/norms.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::MatrixXd randn(Eigen::Index r, Eigen::Index c, std::mt19937_64& g) {
  std::normal_distribution<double> n;
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = n(g);
  return M;
}

TEST(Hungarian, MatchesBruteForce) {
  std::mt19937_64 gen(test::testSeed());
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 6;
    const Eigen::MatrixXd C = randn(n, n, gen).cwiseAbs();
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e300;
    do {
      double s = 0;
      for (int i = 0; i < n; ++i) s += C(i, perm[i]);
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    const AssignmentResult a = solveAssignment(C);
    EXPECT_NEAR(a.total_cost, best, 1e-12);
    std::vector<Eigen::Index> cols = a.row_to_col;
    std::sort(cols.begin(), cols.end());
    for (int i = 0; i < n; ++i) EXPECT_EQ(cols[i], i);
  }
  // Rectangular: 2 rows, 3 columns.
  Eigen::MatrixXd R(2, 3);
  R << 5, 1, 9, 1, 2, 9;
  const AssignmentResult a = solveAssignment(R);
  EXPECT_EQ(a.row_to_col[0], 1);
  EXPECT_EQ(a.row_to_col[1], 0);
  EXPECT_THROW(solveAssignment(R.transpose()), InputError);
}

StateSpace randomStable(Eigen::Index n, Eigen::Index nu, Eigen::Index ny, std::mt19937_64& g, double dt = 0) {
  StateSpace s;
  s.A = randn(n, n, g) / std::sqrt(double(n));
  Eigen::EigenSolver<Eigen::MatrixXd> es(s.A, false);
  if (dt == 0) {
    s.A.diagonal().array() -= es.eigenvalues().real().maxCoeff() + 0.5;
  } else {
    s.A *= 0.9 / es.eigenvalues().cwiseAbs().maxCoeff();
  }
  s.B = randn(n, nu, g);
  s.C = randn(ny, n, g);
  s.D = dt == 0 ? Eigen::MatrixXd::Zero(ny, nu) : randn(ny, nu, g);
  s.dt = dt;
  return s;
}

TEST(ModalDecomposition, BiorthogonalRealFormAndPoleResidueNorms) {
  std::mt19937_64 gen(test::testSeed() + 1);
  for (double dt : {0.0, 0.1}) {
    const StateSpace g = randomStable(12, 2, 3, gen, dt);
    const ModalDecomposition md = modalDecomposition(g.A);
    EXPECT_LT(md.biorthogonality_error, 1e-10);
    // A = Σ λ v wᵀ (seed 000 eq. 8).
    const Eigen::MatrixXcd Arec = md.V * md.lambda.asDiagonal() * md.W.transpose();
    EXPECT_LT((Arec.real() - g.A).norm(), 1e-10 * g.A.norm());
    EXPECT_LT(Arec.imag().norm(), 1e-10 * g.A.norm());
    const RealModalForm f = realModalForm(g, md);
    EXPECT_TRUE(test::matricesNear(f.T * f.Tinv, Eigen::MatrixXd::Identity(12, 12), 1e-10, "T T⁻¹"));
    EXPECT_TRUE(test::matricesNear(f.Tinv * g.A * f.T, f.system.A, 1e-10, "block-diagonal modal A"));
    // Transfer function invariance.
    FrequencyResponse f1(g), f2(f.system);
    for (double w : {0.0, 0.3, 2.0}) EXPECT_LT((f1.at(w) - f2.at(w)).norm(), 1e-10 * f1.at(w).norm());
    // Pole–residue H2 equals the Lyapunov H2 (exact identity, round-off only).
    const PoleResidue pr = poleResidue(g, md);
    EXPECT_NEAR(h2Norm(pr) / h2Norm(g), 1.0, 1e-10) << "dt = " << dt;
    // Σ modal costs = ‖G‖²₂ without D (seed 001 eq. 19).
    StateSpace g0 = g;
    g0.D.setZero();
    EXPECT_NEAR(modalCosts(poleResidue(g0, md, {}, false)).sum() / std::pow(h2Norm(g0), 2), 1.0, 1e-10);
    // σ-shifted pole–residue H2 equals the Lyapunov H2 of shifted().
    EXPECT_NEAR(h2Norm(shifted(pr, 0.05)) / h2NormShifted(g, 0.05), 1.0, 1e-10);
    // Real realization of a pole–residue system has the same transfer function.
    FrequencyResponse f3(toStateSpace(pr));
    EXPECT_LT((f1.at(0.7) - f3.at(0.7)).norm(), 1e-10 * f1.at(0.7).norm());
  }
}

TEST(Norms, FirstOrderAnalytic) {
  // G(s) = c b / (s + a): H2² = (cb)²/(2a), H∞ = |cb|/a at ω = 0.
  const double a = 2.0, b = 3.0, c = 0.5;
  StateSpace g{Eigen::MatrixXd::Constant(1, 1, -a), Eigen::MatrixXd::Constant(1, 1, b),
               Eigen::MatrixXd::Constant(1, 1, c), Eigen::MatrixXd::Zero(1, 1), 0.0};
  EXPECT_NEAR(h2Norm(g), std::sqrt(c * c * b * b / (2 * a)), 1e-14);
  const HinfResult h = hinfNorm(g);
  EXPECT_NEAR(h.value, c * b / a, 1e-12);
  // Discrete x⁺ = 0.5x + u, y = x: H∞ = 1/(1 − 0.5) = 2 at ω = 0; H2² = 1/(1 − 0.25).
  StateSpace d{Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1), 0.1};
  EXPECT_NEAR(hinfNorm(d).value, 2.0, 1e-10);
  EXPECT_NEAR(h2Norm(d), std::sqrt(1 / 0.75), 1e-13);
  // Lightly damped discrete resonance: level sets agree with a dense sweep from above.
  std::mt19937_64 gen(test::testSeed() + 2);
  const StateSpace r = randomStable(8, 2, 2, gen, 0.05);
  const HinfResult hr = hinfNorm(r);
  FrequencyResponse fr(r);
  double sweep = 0;
  for (int k = 0; k <= 20000; ++k) sweep = std::max(sweep, fr.sigmaMax(M_PI / 0.05 * k / 20000.0));
  EXPECT_GE(hr.value, sweep * (1 - 1e-12));
  EXPECT_LE(hr.value, sweep * 1.01);
  EXPECT_NEAR(fr.sigmaMax(hr.peak_frequency), hr.value, 1e-9 * hr.value);
  // ν-gap: identical systems 0, and κ ∈ [0, 1].
  const NuGapResult ng = nuGapPerFrequency(r, r, logspace(0.1, 10, 5));
  EXPECT_LT(ng.max, 1e-12);
  StateSpace r2 = r;
  r2.B *= 1.1;
  const NuGapResult ng2 = nuGapPerFrequency(r, r2, logspace(0.1, 10, 5));
  EXPECT_GT(ng2.max, 1e-3);
  EXPECT_LE(ng2.max, 1.0);
}

// A grid of modal systems: complex modes with frequencies that cross over the grid, real modes, all
// smoothly varying; then modes shuffled randomly within each point and hidden by a random similarity.
struct SyntheticGrid {
  std::vector<StateSpace> points;
  std::vector<std::vector<int>> label;  // label[i][block b] = true mode index of block b at point i
  Grid grid;
};

SyntheticGrid shuffledGrid(int p, std::mt19937_64& gen, bool shuffle) {
  SyntheticGrid s;
  const int nc = 5, nr = 2, nu = 2, ny = 3;
  const int n = 2 * nc + nr;
  std::vector<double> rho(p);
  for (int i = 0; i < p; ++i) rho[i] = double(i) / (p - 1);
  s.grid = Grid::fromValues(rho);
  const Eigen::MatrixXd B0 = randn(n, nu, gen), B1 = randn(n, nu, gen), C0 = randn(ny, n, gen),
                        C1 = randn(ny, n, gen);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < p; ++i) {
    const double r = rho[i];
    // Mode m: ω_m(ρ) = 2 + m ± crossing slopes; ζ = 0.05.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    std::vector<int> order(nc + nr);
    std::iota(order.begin(), order.end(), 0);
    if (shuffle) std::shuffle(order.begin(), order.end(), gen);
    Eigen::MatrixXd B(n, nu), C(ny, n);
    int off = 0;
    for (int b : order) {
      if (b < nc) {
        const double w = 2.0 + b + (b % 2 ? 1.5 : -1.5) * r, z = 0.05 + 0.02 * b;
        A.block(off, off, 2, 2) << -z * w, w, -w, -z * w;
        B.middleRows(off, 2) = B0.middleRows(2 * b, 2) + r * B1.middleRows(2 * b, 2);
        C.middleCols(off, 2) = C0.middleCols(2 * b, 2) + r * C1.middleCols(2 * b, 2);
        off += 2;
      } else {
        const int q = b - nc;
        A(off, off) = -(1.0 + 3.0 * q) - 0.5 * r;
        B.row(off) = B0.row(2 * nc + q) + r * B1.row(2 * nc + q);
        C.col(off) = C0.col(2 * nc + q) + r * C1.col(2 * nc + q);
        off += 1;
      }
    }
    const Eigen::MatrixXd T = randn(n, n, gen) + 3.0 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd Ti = T.inverse();
    s.points.push_back(StateSpace{T * A * Ti, T * B, C * Ti, Eigen::MatrixXd::Zero(ny, nu), 0.0});
    s.label.push_back(order);
  }
  return s;
}

TEST(ModalAlignment, ShuffledModesAreRealignedExactly) {
  std::mt19937_64 gen(test::testSeed() + 3);
  const SyntheticGrid s = shuffledGrid(12, gen, true);
  const ModalAlignmentResult al = alignModes(s.points, s.grid);
  // Identify the true label of every aligned mode by its eigenvalue (construction is known).
  auto trueLabel = [&](int i, std::complex<double> l) {
    const double r = s.grid.value(i);
    int best = -1;
    double bd = 1e300;
    for (int b = 0; b < 7; ++b) {
      std::complex<double> lb;
      if (b < 5) {
        const double w = 2.0 + b + (b % 2 ? 1.5 : -1.5) * r, z = 0.05 + 0.02 * b;
        lb = {-z * w, w};
      } else {
        lb = {-(1.0 + 3.0 * (b - 5)) - 0.5 * r, 0.0};
      }
      if (std::abs(lb - l) < bd) {
        bd = std::abs(lb - l);
        best = b;
      }
    }
    return best;
  };
  const std::size_t m = al.order[0].size();
  ASSERT_EQ(m, 7u);
  for (std::size_t j = 0; j < m; ++j) {
    const int l0 = trueLabel(0, al.mode(0, j).lambda);
    for (int i = 1; i < 12; ++i)
      EXPECT_EQ(trueLabel(i, al.mode(i, j).lambda), l0) << "mode " << j << " point " << i;
  }
  // Sorting by natural frequency alone would mis-pair the crossing modes: the alignment must not be
  // the identity at every step.
  bool nontrivial = false;
  for (int i = 1; i < 12; ++i)
    for (std::size_t j = 0; j < m; ++j) nontrivial |= al.order[i][j] != static_cast<Eigen::Index>(j);
  EXPECT_TRUE(nontrivial);
  // Aligned realizations: same transfer function as the original at every point.
  for (int i = 0; i < 12; ++i) {
    FrequencyResponse a(s.points[i]), b(al.aligned[i]);
    EXPECT_LT((a.at(1.3) - b.at(1.3)).norm(), 1e-9 * a.at(1.3).norm());
  }
  // AGSSD: fewer points for larger δ, and dropped points interpolate within δ (interpolation criterion).
  Eigen::Index prev = 1000;
  for (double delta : {0.05, 0.2, 1.0, 5.0}) {
    AgssdOptions ao;
    ao.delta = delta;
    ao.criterion = AgssdCriterion::interpolation;
    const AgssdResult r = agssd(al, s.grid, ao);
    EXPECT_LE(static_cast<Eigen::Index>(r.kept.size()), prev) << r.summary();
    prev = r.kept.size();
    EXPECT_EQ(r.kept.front(), 0);
    EXPECT_EQ(r.kept.back(), 11);
    EXPECT_LE(r.max_interpolation_error, delta) << r.summary();
  }
  // CMCA: composite costs sum to Σ_i ‖G^i‖²₂ (all modes stable, σ = 0).
  const CmcaResult c = cmca(al, s.points);
  double tot = 0;
  for (int i = 0; i < 12; ++i) tot += std::pow(h2Norm(s.points[i]), 2);
  EXPECT_NEAR(c.composite.sum() / tot, 1.0, 1e-9);
  EXPECT_EQ(c.ranking.size(), 7u);
}

// Seed 000 Fig. 5: repeated roots, crossing real trajectories, a complex pair becoming two real poles.
SyntheticGrid specialGrid(int p, std::mt19937_64& gen) {
  SyntheticGrid s;
  std::vector<double> rho(p);
  for (int i = 0; i < p; ++i) rho[i] = double(i) / (p - 1);
  s.grid = Grid::fromValues(rho);
  const int n = 9, nu = 2, ny = 2;
  const Eigen::MatrixXd B0 = randn(n, nu, gen), C0 = randn(ny, n, gen), B1 = randn(n, nu, gen);
  const Eigen::MatrixXd T0 = randn(n, n, gen) + 4.0 * Eigen::MatrixXd::Identity(n, n),
                        T1 = 0.3 * randn(n, n, gen);
  for (int i = 0; i < p; ++i) {
    const double r = rho[i];
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    A(0, 0) = A(1, 1) = -20.0;  // repeated actuator poles (identical at every point)
    A(2, 2) = -1.0 - 2.0 * r;   // crossing real trajectories: meet at ρ = 0.5
    A(3, 3) = -3.0 + 2.0 * r;
    const double c = 1.0 + 3.0 * r;  // [0 1; −4 −c]: complex for c < 4, real for c > 4 (ρ > 1)
    A.block(4, 4, 2, 2) << 0, 1, -4.0, -(c + 2.2 * r);  // c + 2.2ρ crosses 4 at ρ ≈ 0.58
    A.block(6, 6, 2, 2) << -0.5, 8.0, -8.0, -0.5;       // an ordinary pair
    A(8, 8) = -50.0;                                    // a fast real mode
    const Eigen::MatrixXd T = T0 + r * T1;
    s.points.push_back(StateSpace{T * A * T.inverse(), T * (B0 + r * B1), C0 * T.inverse(),
                                  Eigen::MatrixXd::Zero(ny, nu), 0.0});
  }
  return s;
}

TEST(ModalMatching, SpecialTrajectoriesAreMergedWithConsistentBases) {
  std::mt19937_64 gen(test::testSeed() + 4);
  const int p = 13;  // ρ = 0.5 is a grid point: the crossing happens exactly on the grid
  const SyntheticGrid s = specialGrid(p, gen);
  ModalMatchingOptions o;
  o.band_high = 30.0;  // drop the fast real mode at 50 rad/s
  const ModalMatchingResult r = modalMatching(s.points, s.grid, o);
  EXPECT_TRUE(r.consistent) << r.summary();
  // Subsets: {repeated −20 ×2}, {crossing −1−2ρ / −3+2ρ}, {complex→real pair}, {ordinary pair}, {−50}.
  ASSERT_EQ(r.subsets.size(), 5u) << r.summary();
  std::vector<Eigen::Index> ranks;
  int special = 0;
  for (const auto& m : r.subsets) {
    ranks.push_back(m.rank);
    special += m.kind == SubsetKind::special;
  }
  std::sort(ranks.begin(), ranks.end());
  EXPECT_EQ(ranks, (std::vector<Eigen::Index>{1, 2, 2, 2, 2})) << r.summary();
  EXPECT_GE(special, 3) << r.summary();
  // Each special subset is the right one and says why (seed 000 Sec. 3.2): identified by its
  // eigenvalues at the first point.
  auto subsetWith = [&](std::complex<double> l) -> const MatchedSubset* {
    for (const auto& m : r.subsets)
      for (auto i : m.members[0])
        if (std::abs(r.decompositions[0].lambda(i) - l) < 1e-8) return &m;
    return nullptr;
  };
  const MatchedSubset* rep = subsetWith(-20.0);
  const MatchedSubset* cross = subsetWith(-1.0);
  const MatchedSubset* cr = subsetWith({-0.5, std::sqrt(4.0 - 0.25)});  // [0 1; −4 −1] at ρ = 0
  ASSERT_TRUE(rep && cross && cr);
  EXPECT_EQ(rep->kind, SubsetKind::special);
  EXPECT_EQ(rep->reason, "repeated");  // carried unchanged over the grid: no other event
  EXPECT_EQ(rep->rank, 2);
  EXPECT_EQ(cross->kind, SubsetKind::special);
  EXPECT_EQ(cross->reason, "repeated");  // the trajectories meet on the grid point ρ = 0.5: −2 twice
  EXPECT_EQ(cross, subsetWith(-3.0));    // both crossing trajectories in one subset
  EXPECT_EQ(cr->kind, SubsetKind::special);
  EXPECT_NE(cr->reason.find("complex_real"), std::string::npos) << cr->reason;
  EXPECT_EQ(cr->rank, 2);
  for (auto i : cr->members[p - 1])
    EXPECT_EQ(r.decompositions[p - 1].lambda(i).imag(), 0.0);  // real at ρ = 1
  EXPECT_EQ(subsetWith({-0.5, 8.0})->kind, SubsetKind::conjugate_pair);
  {
    // 12 points: the real trajectories cross between ρ = 5/11 and 6/11, not on a grid point. Their
    // eigenvectors differ, so the metric of eq. (23) pairs each with itself through the crossing: no
    // merge is needed, and the subset starting at −1 must end at −1 − 2 = −3 (not at −1, where the
    // other trajectory ends, as nearest-eigenvalue tracking would give).
    std::mt19937_64 gen2(test::testSeed() + 4);
    const SyntheticGrid s12 = specialGrid(12, gen2);
    const ModalMatchingResult r12 = modalMatching(s12.points, s12.grid, o);
    EXPECT_TRUE(r12.consistent) << r12.summary();
    for (const auto& m : r12.subsets)
      for (auto i : m.members[0])
        if (std::abs(r12.decompositions[0].lambda(i) + 1.0) < 1e-8) {
          ASSERT_EQ(m.rank, 1);
          EXPECT_NEAR(r12.decompositions[11].lambda(m.members[11][0]).real(), -3.0, 1e-8);
          for (int k = 0; k < 12; ++k)
            EXPECT_NEAR(r12.decompositions[k].lambda(m.members[k][0]).real(), -1.0 - 2.0 * k / 11.0, 1e-8)
                << k;
        }
  }
  EXPECT_LT(r.max_biorthogonality_error, 1e-9);
  // After the crossing subset is merged at ρ = 0.5 its two real eigenvalues separate again: the subset
  // metric ‖Π_I Π_J Π_I‖₁/‖Π_I‖₁ ≈ 1 says the steps match, so no "refine the grid" warning.
  for (const auto& w : r.warnings) EXPECT_NE(w.code, "coarse_grid") << w.message;
  // Kept: everything but the 50 rad/s mode → 8 states. The reduced model at each point is the exact
  // spectral truncation: G_r(s) = Σ_kept c b/(s − λ) (basis invariant).
  ASSERT_EQ(r.reduced.nz(), 8);
  for (int i = 0; i < p; ++i) {
    const ModalDecomposition& md = r.decompositions[i];
    std::vector<Eigen::Index> idx;
    for (Eigen::Index a = 0; a < md.lambda.size(); ++a)
      if (std::abs(md.lambda(a) + 50.0) > 1e-6) idx.push_back(a);
    const StateSpace exact = toStateSpace(poleResidue(s.points[i], md, idx, false));
    FrequencyResponse fe(exact), fr(fromLocalModel(r.reduced.points[i], 0.0));
    for (double w : {0.0, 1.0, 7.9, 20.0})
      EXPECT_LT((fe.at(w) - fr.at(w)).norm(), 1e-8 * fe.at(w).norm()) << "point " << i << " ω " << w;
    EXPECT_TRUE(
        test::matricesNearAbs(r.Wr[i].transpose() * r.Vr[i], Eigen::MatrixXd::Identity(8, 8), 1e-9, "WᵀV"));
  }
  // Continuity of V_r(ρ) = Π_r(ρ) V_0: steps shrink with the grid step (no jumps at the special points).
  double maxStep = 0;
  for (int i = 0; i + 1 < p; ++i)
    maxStep = std::max(maxStep, (r.Vr[i + 1] - r.Vr[i]).norm() / r.Vr[i].norm());
  EXPECT_LT(maxStep, 0.2);
  // Modal residualization keeps the DC gain of the full model exactly (eq. 32).
  o.residualize = true;
  const ModalMatchingResult rr = modalMatching(s.points, s.grid, o);
  for (int i = 0; i < p; i += 4) {
    FrequencyResponse ff(s.points[i]), fr(fromLocalModel(rr.reduced.points[i], 0.0));
    EXPECT_LT((ff.at(0.0) - fr.at(0.0)).norm(), 1e-9 * ff.at(0.0).norm());
  }
}

// Seed 001 eqs. (16)–(18) and Table 2: CMCA with a disturbance input of intensity W, and the unshifted
// costs with the unstable modes omitted. Modal blocks (two damped pairs, a stable real mode and a real
// mode a(ρ) = −0.5 + ρ that is unstable for ρ > 0.5) hidden by a fixed similarity T, so the stable part
// is known exactly: Σ_j M_j = Σ_i trace(C_s P_s C_sᵀ) with P_s the Lyapunov solution of the stable
// blocks for the disturbance input B_w W^{1/2} (eqs. 17–19), computed here in the block coordinates.
TEST(Cmca, DisturbanceIntensityAndTable2UnstableModesOmitted) {
  std::mt19937_64 gen(test::testSeed() + 21);
  const int p = 5, n = 6, nu = 2, ny = 2;
  const Eigen::MatrixXd T = randn(n, n, gen) + 3.0 * Eigen::MatrixXd::Identity(n, n), Ti = T.inverse();
  const Eigen::MatrixXd B0 = randn(n, nu, gen), C0 = randn(ny, n, gen);
  std::vector<StateSpace> pts, stableBlocks;
  std::vector<double> rho;
  for (int i = 0; i < p; ++i) {
    const double r = double(i) / (p - 1);
    rho.push_back(r);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    A.block(0, 0, 2, 2) << -0.1, 2.0 + r, -2.0 - r, -0.1;
    A.block(2, 2, 2, 2) << -0.3, 5.0, -5.0, -0.3;
    A(4, 4) = -1.0 - r;
    A(5, 5) = -0.5 + r;
    const Eigen::MatrixXd B = B0 * (1.0 + 0.2 * r);
    pts.push_back(StateSpace{T * A * Ti, T * B, C0 * Ti, Eigen::MatrixXd::Zero(ny, nu), 0.0});
    stableBlocks.push_back(
        StateSpace{A.topLeftCorner(5, 5), B.topRows(5), C0.leftCols(5), Eigen::MatrixXd::Zero(ny, nu), 0.0});
  }
  const ModalAlignmentResult al = alignModes(pts, Grid::fromValues(rho));
  CmcaOptions o;
  o.omit_unstable = true;
  const double w = 2.5;
  o.intensity = Eigen::MatrixXd::Constant(1, 1, w);
  for (const auto& g : pts) o.disturbance_input.push_back(g.B.col(1));
  const CmcaResult c = cmca(al, pts, o);
  EXPECT_EQ(c.sigma, 0.0);
  EXPECT_TRUE(c.omitted_unstable);
  double want = 0;
  for (const auto& g : stableBlocks) {
    const Eigen::MatrixXd Bw = g.B.col(1) * std::sqrt(w);
    const Eigen::MatrixXd P = solveContinuousLyapunov(g.A, Bw * Bw.transpose());  // eq. (18)
    want += (g.C * P * g.C.transpose()).trace();                                  // eq. (17)
  }
  EXPECT_NEAR(c.composite.sum() / want, 1.0, 1e-9);
  // The unstable mode (a(ρ) crosses 0) has cost 0, is flagged and always retained.
  Eigen::Index nUnstable = 0;
  for (std::size_t j = 0; j < c.unstable.size(); ++j)
    if (c.unstable[j]) {
      ++nUnstable;
      EXPECT_EQ(c.composite(static_cast<Eigen::Index>(j)), 0.0);
      const auto sel = c.select(1);
      EXPECT_NE(std::find(sel.begin(), sel.end(), static_cast<Eigen::Index>(j)), sel.end());
    }
  EXPECT_EQ(nUnstable, 1);
  // Intensity scales the costs linearly (eq. 18).
  CmcaOptions o1 = o;
  o1.intensity(0, 0) = 1.0;
  EXPECT_NEAR(cmca(al, pts, o1).composite.sum() * w / want, 1.0, 1e-9);
  CmcaOptions bad = o;
  bad.sigma = 0.3;
  EXPECT_THROW(cmca(al, pts, bad), OptionError);
}

// Band-limited H2 with D (continuous): the closed form against composite Gauss–Legendre quadrature of
// ‖G(jω)‖²_F on the Hessenberg frequency response (no modal form), and its limits: W → ∞ with D = 0 is
// h2Norm; a constant D alone gives ‖D‖²_F W/π. Then AGSSD with varying D uses it without the warning.
TEST(Norms, BandLimitedH2WithFeedthroughMatchesQuadrature) {
  std::mt19937_64 gen(test::testSeed() + 22);
  const int n = 5;
  StateSpace g;
  g.A = randn(n, n, gen);
  Eigen::EigenSolver<Eigen::MatrixXd> es(g.A, false);
  g.A.diagonal().array() -= es.eigenvalues().real().maxCoeff() + 0.3;
  g.B = randn(n, 2, gen);
  g.C = randn(3, n, gen);
  g.D = randn(3, 2, gen);
  const double W = 7.0;
  // (1/2π)∫_{−W}^{W} ‖G₁(jω) − G₂(jω)‖²_F dω by 2000 panels of 8-point Gauss–Legendre: poles are ≥ 0.3
  // from the axis, so the integrand is smooth on the panel width 0.007 and the rule is accurate to
  // ~1e-12 relative.
  auto quadH2 = [&](const StateSpace& g1, const StateSpace* g2) {
    const double xg[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    const double wg[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    const FrequencyResponse f1(g1), f2(g2 ? *g2 : g1);
    double q = 0;
    const int panels = 2000;
    for (int k = 0; k < panels; ++k) {
      const double a = -W + 2 * W * k / panels, h = W / panels, c = a + h;
      for (int i = 0; i < 4; ++i)
        for (double sgn : {-1.0, 1.0}) {
          const double w = c + sgn * h * xg[i];
          q += wg[i] * h * (g2 ? Eigen::MatrixXcd(f1.at(w) - f2.at(w)) : f1.at(w)).squaredNorm();
        }
    }
    return std::sqrt(q / (2 * M_PI));
  };
  const double quad0 = quadH2(g, nullptr);
  EXPECT_NEAR(h2NormBandLimited(g, W) / quad0, 1.0, 1e-10);
  StateSpace g0 = g;
  g0.D.setZero();
  EXPECT_NEAR(h2NormBandLimited(g0, 1e9) / h2Norm(g0), 1.0, 1e-7);  // tail ∝ 1/W
  StateSpace d = g;
  d.C.setZero();
  EXPECT_NEAR(h2NormBandLimited(d, W), std::sqrt(g.D.squaredNorm() * W / M_PI), 1e-12);
  g0.dt = 0.1;
  EXPECT_THROW(h2NormBandLimited(g0, W), InputError);
  // AGSSD: D varies along a 1-D grid; with a band the distances are finite and include D.
  std::vector<StateSpace> G;
  for (int i = 0; i < 4; ++i) {
    StateSpace gi = g;
    gi.A.diagonal().array() -= 0.05 * i;
    gi.D = g.D * (1.0 + 0.1 * i);
    G.push_back(gi);
  }
  AgssdOptions ao;
  ao.delta = 1e6;
  ao.feedthrough_band = W;
  const AgssdResult r = agssd(G, Grid::fromValues({0, 1, 2, 3}), 0.0, ao);
  for (const auto& w : r.warnings) EXPECT_NE(w.code, "feedthrough_ignored");
  EXPECT_NEAR(gridModelDistance(G[0], G[3], ModalDistance::h2, 0.0, true, W) / quadH2(G[0], &G[3]), 1.0,
              1e-9);
  ao.feedthrough_band = 0;
  bool warned = false;
  for (const auto& w : agssd(G, Grid::fromValues({0, 1, 2, 3}), 0.0, ao).warnings)
    warned |= w.code == "feedthrough_ignored";
  EXPECT_TRUE(warned);
}

TEST(ModalMatching, RankOneMetricIsTheOneNormRatio) {
  std::mt19937_64 gen(test::testSeed() + 5);
  const StateSpace a = randomStable(6, 1, 1, gen), b = randomStable(6, 1, 1, gen);
  const ModalDecomposition ma = modalDecomposition(a.A), mb = modalDecomposition(b.A);
  const Eigen::MatrixXd M = rankOneMatchingMetric(ma, mb);
  auto one = [](const Eigen::MatrixXcd& X) { return X.cwiseAbs().colwise().sum().maxCoeff(); };
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const Eigen::MatrixXcd Pi = ma.V.col(i) * ma.W.col(i).transpose();
      const Eigen::MatrixXcd Pj = mb.V.col(j) * mb.W.col(j).transpose();
      EXPECT_NEAR(M(i, j), one(Pi * Pj * Pi) / one(Pi), 1e-10 * std::max(1.0, M(i, j)));  // eq. (23)
    }
  // Same point: Kronecker delta (eq. 17).
  EXPECT_TRUE(
      test::matricesNearAbs(rankOneMatchingMetric(ma, ma), Eigen::MatrixXd::Identity(6, 6), 1e-10, "δ_ij"));
}

// The LAPACK (dgeev) and Eigen backends give the same decomposition: eigenvalues of a matrix built with
// known real, complex and repeated (non-defective) eigenvalues, identical spectral projectors of the
// simple eigenvalues (basis invariant: v wᵀ does not depend on the eigenvector scaling) and the
// Markov parameters C A^k B = Σ λ_a^k c_a b_aᵀ. Tolerances: eigenvalue condition numbers here are
// O(10) (T = I + 0.3·randn/√n), so 1e-10 relative covers the backward-stable solvers' rounding.
TEST(ModalDecomposition, LapackAndEigenBackendsAgree) {
  if (!lapackEigenAvailable()) GTEST_SKIP() << "built without LAPACKE";
  std::mt19937_64 gen(test::testSeed() + 9);
  const int n = 30;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  std::vector<std::complex<double>> exact;
  for (int j = 0; j < 10; ++j) {  // 10 pairs −0.1 j ± i (1 + j)
    const double a = -0.1 * (j + 1), b = 1.0 + j;
    L.block(2 * j, 2 * j, 2, 2) << a, b, -b, a;
    exact.push_back({a, b});
    exact.push_back({a, -b});
  }
  for (int j = 20; j < n; ++j) {  // real, with −2 three times (identical actuator poles)
    L(j, j) = j < 23 ? -2.0 : -0.3 * (j - 19);
    exact.push_back({L(j, j), 0.0});
  }
  const Eigen::MatrixXd T = Eigen::MatrixXd::Identity(n, n) + 0.3 * randn(n, n, gen) / std::sqrt(double(n));
  StateSpace g{T * L * T.inverse(), randn(n, 2, gen), randn(3, n, gen), Eigen::MatrixXd::Zero(3, 2), 0.0};
  ModalDecompositionOptions ol, oe;
  ol.backend = EigenBackend::lapack;
  oe.backend = EigenBackend::eigen;
  const ModalDecomposition ml = modalDecomposition(g.A, ol), me = modalDecomposition(g.A, oe);
  for (const ModalDecomposition* md : {&ml, &me}) {
    EXPECT_LT(md->biorthogonality_error, 1e-10);
    for (const auto& e : exact) {
      double d = INFINITY;
      for (Eigen::Index i = 0; i < n; ++i) d = std::min(d, std::abs(md->lambda(i) - e));
      EXPECT_LT(d, 1e-10 * std::abs(e)) << e;
    }
    const PoleResidue p = poleResidue(g, *md);
    Eigen::MatrixXd Ak = Eigen::MatrixXd::Identity(n, n);
    for (int k = 0; k < 4; ++k) {
      const Eigen::MatrixXcd markov = p.c * p.lambda.array().pow(k).matrix().asDiagonal() * p.b;
      EXPECT_LT((markov - (g.C * Ak * g.B).cast<std::complex<double>>()).norm(),
                1e-10 * (g.C * Ak * g.B).norm())
          << "k = " << k;
      Ak = Ak * g.A;
    }
    EXPECT_EQ(md->modes.size(), 20u);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::abs(ml.lambda(i) + 2.0) < 1e-6) continue;  // repeated: the eigenvectors are not unique
    Eigen::Index j = 0;
    (me.lambda.array() - ml.lambda(i)).abs().minCoeff(&j);
    const Eigen::MatrixXcd Pl = ml.V.col(i) * ml.W.col(i).transpose(),
                           Pe = me.V.col(j) * me.W.col(j).transpose();
    EXPECT_LT((Pl - Pe).norm(), 1e-9 * Pl.norm()) << ml.lambda(i);
  }
  // The repeated eigenvalue's spectral projector (sum over the three) is unique.
  Eigen::MatrixXcd Pl = Eigen::MatrixXcd::Zero(n, n), Pe = Pl;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::abs(ml.lambda(i) + 2.0) < 1e-6) Pl += ml.V.col(i) * ml.W.col(i).transpose();
    if (std::abs(me.lambda(i) + 2.0) < 1e-6) Pe += me.V.col(i) * me.W.col(i).transpose();
  }
  EXPECT_NEAR(Pl.trace().real(), 3.0, 1e-9);
  EXPECT_LT((Pl - Pe).norm(), 1e-9 * Pl.norm());
}

}  // namespace
}  // namespace snaprom
