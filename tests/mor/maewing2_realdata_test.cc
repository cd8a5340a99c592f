// mAEWing2 flexible flying wing (4 speeds, 21 states, continuous time, a zero rigid-body pole):
// modal matching pairs every mode across the speeds, oblique projection to n_z = 10 with a stability
// report, and the reduced LPV models interpolate continuously (entry continuity, ν-gap at grid points
// and midpoints, with a negative control that breaks state consistency at one point).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "mor/modal_alignment.h"
#include "mor/modal_matching.h"
#include "mor/norms.h"
#include "mor/oblique_projection.h"
#include "mor/reduction_check.h"
#include "mor_test_data.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

struct Wing {
  std::vector<StateSpace> points;
  Grid grid;
};

// Vinnicombe's chordal distance written out here (not the library's norms.cc):
//   κ(P₁, P₂)(ω) = σ_max[(I + P₂P₂*)^{-1/2} (P₂ − P₁) (I + P₁*P₁)^{-1/2}],
// inverse square roots of the Hermitian factors by their eigendecomposition.
Eigen::MatrixXcd inverseSqrt(const Eigen::MatrixXcd& M) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(M);
  return es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
         es.eigenvectors().adjoint();
}
double chordal(const Eigen::MatrixXcd& P1, const Eigen::MatrixXcd& P2) {
  const Eigen::MatrixXcd Iy = Eigen::MatrixXcd::Identity(P1.rows(), P1.rows()),
                         Iu = Eigen::MatrixXcd::Identity(P1.cols(), P1.cols());
  const Eigen::MatrixXcd K =
      inverseSqrt(Iy + P2 * P2.adjoint()) * (P2 - P1) * inverseSqrt(Iu + P1.adjoint() * P1);
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(K).singularValues()(0);
}

Wing loadWing(const std::filesystem::path& dir) {
  Wing w;
  for (int v : {18, 23, 28, 33}) w.points.push_back(test::maewing2(dir, v));
  w.grid = Grid::fromValues({18.0, 23.0, 28.0, 33.0}, "V");
  return w;
}

TEST(Maewing2Realdata, ModalMatchingPairsEveryMode) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = loadWing(dir);
  ASSERT_EQ(w.points[0].nx(), 21);
  ModalMatchingOptions o;
  o.band_high = 100.0;   // keep rigid-body, short-period and the first flexible modes (< 100 rad/s)
  o.residualize = true;  // eq. (32): the truncated 110–170 rad/s modes keep their static contribution
  const ModalMatchingResult r = modalMatching(w.points, w.grid, o);
  std::cout << r.summary() << "\n";
  for (const auto& s : r.subsets)
    std::cout << "  subset rank " << s.rank << " " << toString(s.kind) << " " << s.reason << " |λ| ≈ "
              << s.mean_frequency << (s.kept ? " kept" : "") << "\n";
  EXPECT_TRUE(r.consistent);
  Eigen::Index total = 0;
  for (const auto& s : r.subsets) {
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(static_cast<Eigen::Index>(s.members[k].size()), s.rank);
    total += s.rank;
  }
  EXPECT_EQ(total, 21);
  EXPECT_LT(r.max_biorthogonality_error, 1e-8);
  // Kept subsets: the exact spectral truncation at each grid point (basis invariant). Reference from the
  // full model's own eigendecomposition A = X Λ X⁻¹ (not from the matching): residues R_i = C x_i y_iᵀ B,
  //   G_r(s) = Σ_{|λ_i| < 100} R_i / (s − λ_i) + D + Σ_{|λ_i| ≥ 100} R_i / (−λ_i)   (eq. 32 residualized),
  // at frequencies away from the zero pole. 1e-6 relative: the eigenvector matrix of the 21-state wing is
  // well conditioned (cond ≈ 1e3), round-off stays < 1e-9.
  for (std::size_t k = 0; k < 4; ++k) {
    const StateSpace& g = w.points[k];
    const Eigen::EigenSolver<Eigen::MatrixXd> es(g.A);
    const Eigen::MatrixXcd X = es.eigenvectors(), Y = X.inverse();
    const Eigen::VectorXcd lam = es.eigenvalues();
    const FrequencyResponse fr(fromLocalModel(r.reduced.points[k], 0.0));
    for (double om : {0.3, 2.0, 9.0, 30.0, 60.0}) {
      const std::complex<double> s(0.0, om);
      Eigen::MatrixXcd ref = g.D.cast<std::complex<double>>();
      for (Eigen::Index i = 0; i < lam.size(); ++i) {
        const Eigen::MatrixXcd R =
            (g.C.cast<std::complex<double>>() * X.col(i)) * (Y.row(i) * g.B.cast<std::complex<double>>());
        ref +=
            std::abs(lam(i)) < 100.0 ? Eigen::MatrixXcd(R / (s - lam(i))) : Eigen::MatrixXcd(R / (-lam(i)));
      }
      const Eigen::MatrixXcd got = fr.at(om);
      EXPECT_LT((got - ref).norm(), 1e-6 * ref.norm()) << "point " << k << ", ω = " << om;
    }
  }
  const ReductionCheck chk = checkReduction(w.points, w.grid, r.reduced, logspace(0.1, 60, 60));
  std::cout << chk.summary() << "\n  ν-gap grid:";
  for (Eigen::Index k = 0; k < 4; ++k) std::cout << " " << chk.max_nu_gap_grid(k);
  std::cout << "\n  ν-gap mid:";
  for (Eigen::Index k = 0; k < 3; ++k) std::cout << " " << chk.max_nu_gap_mid(k);
  std::cout << "\n  entry jumps:";
  for (Eigen::Index k = 0; k < 3; ++k) std::cout << " " << chk.entry_jump(k);
  std::cout << "\n";
  // Continuity (ν-gap at midpoints, entry jumps) is checked on IO-scaled models in
  // ReducedModelsInterpolateContinuously: unscaled, κ ≈ 1 everywhere and a bound on it cannot fail.
}

TEST(Maewing2Realdata, ObliqueProjectionToTenStatesWithStabilityReport) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = loadWing(dir);
  ObliqueProjectionOptions o;
  o.order = 10;
  const ObliqueProjectionResult r = obliqueProjection(w.points, w.grid, o);
  std::cout << r.summary() << "\n";
  EXPECT_EQ(r.order, 10);
  EXPECT_EQ(r.n_unstable, 1);  // the zero rigid-body pole is kept exactly
  EXPECT_LT(r.max_biorthogonality_error, 1e-8);
  for (std::size_t k = 0; k < 4; ++k) {
    // The kept marginal mode stays at the origin (it lies in span V and is kept exactly).
    bool zero_pole = false;
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(r.reduced.points[k].F).eigenvalues();
    for (Eigen::Index i = 0; i < ev.size(); ++i) zero_pole |= std::abs(ev(i)) < 1e-6;
    EXPECT_TRUE(zero_pole) << "point " << k;
    EXPECT_GE(r.points[k].n_unstable_full, 1);
  }
  const ReductionCheck chk = checkReduction(w.points, w.grid, r.reduced, logspace(0.1, 60, 60));
  std::cout << chk.summary() << "\n";  // continuity: see ReducedModelsInterpolateContinuously
  // One point alone = balanced truncation of the stable part + the kept zero pole: the H∞ error of the
  // stable part respects the BT bound.
  ObliqueProjectionOptions o1 = o;
  const ObliqueProjectionResult r1 = balancedTruncation(w.points[0], o1);
  StableSplitOptions so;
  const StableSplitResult full = stableSplit(w.points[0], so);
  const StableSplitResult red = stableSplit(fromLocalModel(r1.reduced.points[0], 0.0), so);
  ASSERT_EQ(red.n_unstable, 1);
  const double err = hinfNorm(difference(full.stable, red.stable)).value;
  EXPECT_LE(err, r1.points[0].bt_error_bound * (1 + 1e-6)) << r1.summary();
}

TEST(Maewing2Realdata, ModalAlignmentAcrossSpeeds) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = loadWing(dir);
  const ModalAlignmentResult al = alignModes(w.points, w.grid);
  std::cout << al.summary() << "\n";
  // Aligned modes follow continuous eigenvalue trajectories: each aligned mode's eigenvalue moves less
  // between neighbours than the distance to any other mode of the next point.
  for (std::size_t j = 0; j < al.order[0].size(); ++j)
    for (std::size_t i = 0; i + 1 < 4; ++i) {
      const auto l0 = al.mode(i, j).lambda, l1 = al.mode(i + 1, j).lambda;
      for (std::size_t q = 0; q < al.order[0].size(); ++q)
        if (q != j && al.mode(i + 1, q).isPair() == al.mode(i, j).isPair()) {
          EXPECT_LE(std::abs(l1 - l0), std::abs(al.mode(i + 1, q).lambda - l0) + 1e-9)
              << "mode " << j << " step " << i;
        }
    }
}

// The ν-gap is not scale invariant and the 52 outputs span five decades of gain (accelerations ~1e4,
// angles ~1): rows, then columns, are scaled to unit peak gain over the grid and 0.1–100 rad/s, as
// one would before judging the chordal distance (otherwise κ ≈ 1 at every order: the small-gain
// outputs carry relative errors of O(1) even when the absolute error is small).
Wing scaledWing(const std::filesystem::path& dir) {
  Wing w = loadWing(dir);
  const Eigen::VectorXd ws = logspace(0.1, 100, 80);
  Eigen::VectorXd ro = Eigen::VectorXd::Zero(w.points[0].ny()), ci = Eigen::VectorXd::Zero(w.points[0].nu());
  for (const auto& g : w.points) {
    const FrequencyResponse f(g);
    for (Eigen::Index q = 0; q < ws.size(); ++q) ro = ro.cwiseMax(f.at(ws(q)).rowwise().norm());
  }
  for (auto& g : w.points) {
    g.C = ro.cwiseInverse().asDiagonal() * g.C;
    g.D = ro.cwiseInverse().asDiagonal() * g.D;
  }
  for (const auto& g : w.points) {
    const FrequencyResponse f(g);
    for (Eigen::Index q = 0; q < ws.size(); ++q) ci = ci.cwiseMax(f.at(ws(q)).colwise().norm().transpose());
  }
  for (auto& g : w.points) {
    g.B = g.B * ci.cwiseInverse().asDiagonal();
    g.D = g.D * ci.cwiseInverse().asDiagonal();
  }
  return w;
}

double entryJump(const StateSpace& a, const StateSpace& b) {
  auto M = [](const StateSpace& s) {
    Eigen::MatrixXd X(s.nx() + s.ny(), s.nx() + s.nu());
    X << s.A, s.B, s.C, s.D;
    return X;
  };
  return (M(a) - M(b)).cwiseAbs().maxCoeff() / M(a).cwiseAbs().maxCoeff();
}

// The same reduced model with the state of grid point k changed by a random similarity: identical
// transfer functions at the grid points, inconsistent states between them (seed 000 Fig. 12's failure).
LpvModel scrambled(LpvModel m, std::size_t k) {
  std::mt19937_64 gen(test::testSeed() + 21);
  std::normal_distribution<double> nd;
  const Eigen::Index n = m.nz();
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) T(i, j) += 0.5 * nd(gen);
  const Eigen::MatrixXd Ti = T.inverse();
  LocalModel& p = m.points[k];
  p.F = Ti * p.F * T;
  p.G = Ti * p.G;
  p.H = p.H * T;
  if (p.W.size()) p.W = p.W * Ti.transpose();
  return m;
}

// Continuity of the reduced LPV models (issue 7): at the midpoints between speeds the interpolated
// reduced model is as close (ν-gap) to the interpolated full model as the grid models are to theirs,
// and the reduced matrix entries change by no more than a few times the full model's own entry changes.
// A reduced model with the same transfer functions at the grid points but an inconsistent state at one
// point must fail both checks (negative control), so the checks are not vacuous.
TEST(Maewing2Realdata, ReducedModelsInterpolateContinuously) {
  SNAPROM_REQUIRE_DATA(dir, "maewing2");
  const Wing w = scaledWing(dir);
  const Eigen::VectorXd omega = logspace(0.1, 60, 60);
  double fullJump = 0;
  for (std::size_t k = 0; k + 1 < 4; ++k)
    fullJump = std::max(fullJump, entryJump(w.points[k], w.points[k + 1]));
  ModalMatchingOptions mo;
  mo.band_high = 100.0;
  mo.residualize = true;
  const ModalMatchingResult mm = modalMatching(w.points, w.grid, mo);
  ObliqueProjectionOptions oo;
  oo.order = 12;
  const ObliqueProjectionResult op = obliqueProjection(w.points, w.grid, oo);
  struct Case {
    const char* name;
    const LpvModel* model;
    double grid_bound;  // claim on the max ν-gap at the grid points; 0: none (values checked below)
  };
  // Modal matching keeps every mode below 100 rad/s and residualizes the rest: at the grid points it is
  // the exact spectral truncation (ModalMatchingPairsEveryMode), a small ν-gap by construction (measured
  // 0.041 scaled; the claim 0.1 is what "nearly exact" means here). The oblique projection to 12 states
  // has no a-priori bound on κ (balanced truncation of a 13-input, 52-output system keeps little of every
  // channel, κ_grid 0.48–0.86 measured): its values are checked against the reference below instead.
  for (const Case& c :
       {Case{"modal matching", &mm.reduced, 0.1}, Case{"oblique n_z = 12", &op.reduced, 0.0}}) {
    const ReductionCheck chk = checkReduction(w.points, w.grid, *c.model, omega);
    std::cout << c.name << ": " << chk.summary() << "\n";
    if (c.grid_bound > 0) {
      EXPECT_LT(chk.max_nu_gap_grid.maxCoeff(), c.grid_bound) << c.name;
    }
    // The grid ν-gaps against the chordal distance computed here, and against the bound every chordal
    // distance obeys, κ(ω) ≤ σ_max(P₂ − P₁)(jω) (both outer factors have norm ≤ 1): the reported values are
    // those of the two transfer functions, not numbers that merely lie below a margin.
    for (std::size_t k = 0; k < 4; ++k) {
      const FrequencyResponse ff(w.points[k]), fr(fromLocalModel(c.model->points[k], 0.0));
      double ref = 0, bound = 0;
      for (Eigen::Index q = 0; q < omega.size(); ++q) {
        const Eigen::MatrixXcd P1 = ff.at(omega(q)), P2 = fr.at(omega(q));
        ref = std::max(ref, chordal(P1, P2));
        bound = std::max(bound, Eigen::JacobiSVD<Eigen::MatrixXcd>(P2 - P1).singularValues()(0));
      }
      // 1e-8: two implementations of the same formula on matrices of norm ≤ 1.
      EXPECT_NEAR(chk.max_nu_gap_grid(static_cast<Eigen::Index>(k)), ref, 1e-8) << c.name << " point " << k;
      EXPECT_LE(ref, bound + 1e-12) << c.name << " point " << k;
    }
    for (Eigen::Index k = 0; k < 3; ++k) {
      // Midpoint ν-gap within the neighbours' worst + 0.05 (interpolation adds little error).
      const double nb = std::max(chk.max_nu_gap_grid(k), chk.max_nu_gap_grid(k + 1));
      EXPECT_LE(chk.max_nu_gap_mid(k), nb + 0.05) << c.name << " midpoint " << k;
      EXPECT_LE(chk.entry_jump(k), 6.0 * fullJump) << c.name << " step " << k;
    }
    // Negative control: same grid transfer functions, inconsistent state at point 2.
    const LpvModel bad = scrambled(*c.model, 2);
    const ReductionCheck cb = checkReduction(w.points, w.grid, bad, omega);
    std::cout << "  scrambled point 2: " << cb.summary() << "\n";
    EXPECT_NEAR(cb.max_nu_gap_grid(2), chk.max_nu_gap_grid(2), 1e-6) << c.name;  // same G_r at the point
    EXPECT_GT(std::max(cb.max_nu_gap_mid(1), cb.max_nu_gap_mid(2)),
              std::max(chk.max_nu_gap_mid(1), chk.max_nu_gap_mid(2)) + 0.05)
        << c.name;
    EXPECT_GT(std::max(cb.entry_jump(1), cb.entry_jump(2)), 6.0 * fullJump) << c.name;
  }
  // Stability report of the oblique projection: every frozen reduced model has exactly the kept zero
  // rigid-body pole on the stability boundary and the rest strictly stable.
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(op.points[k].n_unstable_full, 1) << k;
    EXPECT_EQ(op.points[k].n_unstable_reduced, 1) << k;
    Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(op.reduced.points[k].F).eigenvalues();
    std::sort(ev.data(), ev.data() + ev.size(), [](auto a, auto b) { return a.real() > b.real(); });
    EXPECT_LT(std::abs(ev(0)), 1e-6) << k;
    // Strictly stable beyond rounding; the full model's slowest stable mode is at −4.8e-4 … −8.9e-4.
    EXPECT_LT(ev(1).real(), -1e-5) << k;
  }
}

}  // namespace
}  // namespace snaprom
