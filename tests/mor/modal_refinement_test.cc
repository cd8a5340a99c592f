// Seed 000 Sec. 3.4 step 2 (refine the grid where the eq. (23) metric says two neighbouring points do not
// match) and Remark 3 (the matching applied to the Hankel singular values of balanced truncation), both
// against closed forms:
// * A(ρ) = R(θ(ρ)) diag(−1, −3) R(θ(ρ))ᵀ has orthonormal eigenvectors rotating by θ(ρ) = θ_max ρ², so
//   between two points M = [cos²Δθ sin²Δθ; sin²Δθ cos²Δθ] and a step matches iff sin²Δθ < tol: the refined
//   grid must be the recursive bisection by that rule, written out here.
// * Decoupled first-order channels G_i = b_i/(s + a_i) (B, C diagonal) have σ_i = |b_i|/(2a_i) and
//   balanced states = the channels, hidden by a ρ-dependent similarity T(ρ). With crossing σ_1(ρ),
//   σ_2(ρ), the HSV-paired truncation to one state must be channel 1 at every point (largest mean σ),
//   i.e. G_r(s) = b_1/(s + a_1) e_1 e_1ᵀ exactly, where sorting by magnitude would switch channels.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/error.h"
#include "linalg/lyapunov.h"
#include "mor/balanced_matching.h"
#include "mor/modal_matching.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::Matrix2d rot(double t) {
  Eigen::Matrix2d r;
  r << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
  return r;
}

constexpr double kThetaMax = 2.4;

StateSpace rotating(double rho) {
  const double th = kThetaMax * rho * rho;
  const Eigen::Matrix2d A = rot(th) * Eigen::Vector2d(-1.0, -3.0).asDiagonal() * rot(th).transpose();
  return StateSpace{A, Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Zero(),
                    0.0};
}

// The closed-form rule: bisect [a, b] while sin²(θ(b) − θ(a)) ≥ tol, at most `depth` times.
void bisect(double a, double b, double tol, int depth, std::vector<double>& out) {
  const double d = kThetaMax * (b * b - a * a);
  if (depth > 0 && std::pow(std::sin(d), 2) >= tol) {
    const double m = 0.5 * (a + b);
    bisect(a, m, tol, depth - 1, out);
    out.push_back(m);
    bisect(m, b, tol, depth - 1, out);
  }
}

TEST(ModalMatchingRefinement, RefinedGridIsTheBisectionByTheAnalyticMetric) {
  const std::vector<double> rho0 = {0.0, 0.25, 0.5, 0.75, 1.0};
  std::vector<StateSpace> pts;
  for (double r : rho0) pts.push_back(rotating(r));
  const Grid g0 = Grid::fromValues(rho0);
  ModalMatchingOptions o;  // tol = 0.1
  // Δθ = 2.4 (1, 3, 5, 7)/16 rad: sin²Δθ = 0.022, 0.19, 0.46, 0.75 — steps 1, 2, 3 do not match.
  const ModalMatchingResult plain = modalMatching(pts, g0, o);
  EXPECT_EQ(plain.coarse_steps, (std::vector<Eigen::Index>{1, 2, 3})) << plain.summary();
  const ModelAtParameter at = [](const Eigen::VectorXd& r) { return rotating(r(0)); };
  const RefinedModalMatching ref = modalMatchingWithRefinement(pts, g0, at, o);
  std::vector<double> want = {rho0[0]};
  for (std::size_t k = 0; k + 1 < rho0.size(); ++k) {
    bisect(rho0[k], rho0[k + 1], o.tol, GridRefinementOptions{}.max_rounds, want);
    want.push_back(rho0[k + 1]);
  }
  ASSERT_EQ(ref.grid.size(), static_cast<Eigen::Index>(want.size())) << ref.summary();
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(ref.grid.value(k), want[k], 1e-15) << k;
  EXPECT_TRUE(ref.converged) << ref.summary();
  EXPECT_TRUE(ref.matching.coarse_steps.empty()) << ref.summary();
  for (const auto& w : ref.matching.warnings) EXPECT_NE(w.code, "coarse_grid") << w.message;
  // On the refined grid the two eigenvector trajectories are tracked as two single subsets.
  ASSERT_EQ(ref.matching.subsets.size(), 2u) << ref.summary();
  for (const auto& s : ref.matching.subsets) {
    EXPECT_EQ(s.kind, SubsetKind::single);
    const double l0 = ref.matching.decompositions[0].lambda(s.members[0][0]).real();
    for (std::size_t k = 0; k < ref.points.size(); ++k)
      EXPECT_NEAR(ref.matching.decompositions[k].lambda(s.members[k][0]).real(), l0, 1e-12);
  }
  ASSERT_EQ(ref.points.size(), want.size());
  // The refined grid's models are the source's.
  for (std::size_t k = 0; k < want.size(); ++k)
    EXPECT_TRUE(test::matricesNearAbs(ref.points[k].A, rotating(want[k]).A, 1e-15, "A"));
  // A limit that stops early says so.
  GridRefinementOptions one;
  one.max_rounds = 1;
  const RefinedModalMatching r1 = modalMatchingWithRefinement(pts, g0, at, o, one);
  EXPECT_FALSE(r1.converged);
  EXPECT_EQ(r1.added.size(), 3u);
  bool limit = false;
  for (const auto& w : r1.matching.warnings) limit |= w.code == "refinement_limit";
  EXPECT_TRUE(limit) << r1.summary();
  // Bad input.
  Eigen::MatrixXd p2(3, 2);
  p2 << 0, 0, 0, 1, 1, 0;
  EXPECT_THROW(modalMatchingWithRefinement(pts, Grid(p2), at, o), OptionError);  // 2-D grid
  one.max_rounds = -1;
  EXPECT_THROW(modalMatchingWithRefinement(pts, g0, at, o, one), OptionError);
}

struct Channels {
  std::vector<StateSpace> points;
  Grid grid;
  std::vector<Eigen::Vector4d> sigma, b;
  Eigen::Vector4d a;
};

Channels channels(int p, std::mt19937_64& gen) {
  Channels c;
  c.a << 1.0, 2.0, 0.5, 3.0;
  std::normal_distribution<double> nd;
  Eigen::Matrix4d T0, T1;
  for (int i = 0; i < 16; ++i) T0(i) = nd(gen), T1(i) = 0.3 * nd(gen);
  T0 += 4.0 * Eigen::Matrix4d::Identity();
  std::vector<double> rho;
  for (int k = 0; k < p; ++k) {
    const double r = double(k) / (p - 1);
    rho.push_back(r);
    Eigen::Vector4d s(1.0 + 2.0 * r, 2.2 - r, 0.3, 0.05 + 0.1 * r);  // σ_1, σ_2 cross at ρ = 0.4
    const Eigen::Vector4d b = 2.0 * c.a.cwiseProduct(s);
    const Eigen::Matrix4d T = T0 + r * T1, Ti = T.inverse();
    const Eigen::Matrix4d A = -Eigen::Matrix4d(c.a.asDiagonal());
    c.points.push_back(
        StateSpace{T * A * Ti, T * Eigen::Matrix4d(b.asDiagonal()), Ti, Eigen::Matrix4d::Zero(), 0.0});
    c.sigma.push_back(s);
    c.b.push_back(b);
  }
  c.grid = Grid::fromValues(rho);
  return c;
}

TEST(BalancedMatching, HsvPairingKeepsTheSameChannelThroughACrossing) {
  std::mt19937_64 gen(test::testSeed() + 31);
  const int p = 12;  // ρ = 0.4 is not a grid point
  const Channels c = channels(p, gen);
  BalancedMatchingOptions o;
  o.order = 1;
  const BalancedMatchingResult r = balancedTruncationMatching(c.points, c.grid, o);
  ASSERT_EQ(r.order, 1) << r.summary();
  EXPECT_TRUE(r.matching.consistent) << r.summary();
  ASSERT_EQ(r.matching.subsets.size(), 4u) << r.summary();
  double maxBound = 0, meanBound = 0;
  for (int k = 0; k < p; ++k) {
    Eigen::Vector4d s = c.sigma[k];
    std::sort(s.data(), s.data() + 4, std::greater<double>());
    EXPECT_TRUE(test::matricesNearAbs(r.hsv[k], s, 1e-10 * s(0), "HSVs")) << "point " << k;
    const double bound = 2.0 * (c.sigma[k].sum() - c.sigma[k](0));
    maxBound = std::max(maxBound, bound);
    meanBound += bound / p;
    // G_r(s) = b_1/(s + a_1) e_1 e_1ᵀ (channel 1 at every point, though σ_2 > σ_1 for ρ < 0.4).
    const FrequencyResponse fr(fromLocalModel(r.reduced.points[k], 0.0));
    for (double w : {0.0, 0.7, 3.0}) {
      Eigen::MatrixXcd want = Eigen::MatrixXcd::Zero(4, 4);
      want(0, 0) = c.b[k](0) / (std::complex<double>(0, w) + c.a(0));
      EXPECT_LT((fr.at(w) - want).norm(), 1e-9 * std::abs(want(0, 0))) << "point " << k << " ω " << w;
    }
  }
  EXPECT_NEAR(r.max_bound, maxBound, 1e-9 * maxBound);
  EXPECT_NEAR(r.mean_bound, meanBound, 1e-9 * meanBound);
  EXPECT_LT(r.matching.max_biorthogonality_error, 1e-9);
  // Order 3: channels 1, 2, 3 (the three largest means), G_r = diag(b_i/(s + a_i), i < 3, 0).
  o.order = 3;
  const BalancedMatchingResult r3 = balancedTruncationMatching(c.points, c.grid, o);
  ASSERT_EQ(r3.order, 3);
  for (int k = 0; k < p; k += 5) {
    const FrequencyResponse fr(fromLocalModel(r3.reduced.points[k], 0.0));
    Eigen::MatrixXcd want = Eigen::MatrixXcd::Zero(4, 4);
    for (int i = 0; i < 3; ++i) want(i, i) = c.b[k](i) / (std::complex<double>(0, 1.1) + c.a(i));
    EXPECT_LT((fr.at(1.1) - want).norm(), 1e-9 * want.norm()) << "point " << k;
  }
  // An unstable point and a bad order are refused.
  std::vector<StateSpace> bad = c.points;
  bad[3].A = -bad[3].A;
  o.order = 1;
  EXPECT_THROW(balancedTruncationMatching(bad, c.grid, o), InputError);
  o.order = 0;
  EXPECT_THROW(balancedTruncationMatching(c.points, c.grid, o), OptionError);
}

// The balancing decomposition is a balanced realization: with T = V, T⁻¹ = Wᵀ, the Gramians become
// T⁻¹ P T⁻ᵀ = Tᵀ Q T = diag(σ) (continuous and discrete), on a random stable system.
TEST(BalancedMatching, BalancingDecompositionBalancesTheGramians) {
  std::mt19937_64 gen(test::testSeed() + 32);
  std::normal_distribution<double> nd;
  const int n = 6;
  Eigen::MatrixXd A(n, n), B(n, 2), C(3, n);
  for (auto* M : {&A, &B, &C})
    for (Eigen::Index i = 0; i < M->size(); ++i) M->data()[i] = nd(gen);
  for (double dt : {0.0, 0.1}) {
    StateSpace s{A, B, C, Eigen::MatrixXd::Zero(3, 2), dt};
    const double shift =
        dt == 0.0 ? Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().real().maxCoeff() + 0.5 : 0.0;
    if (dt == 0.0)
      s.A -= shift * Eigen::MatrixXd::Identity(n, n);
    else
      s.A /= 1.2 * Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().cwiseAbs().maxCoeff();
    const Eigen::MatrixXd P = dt == 0.0 ? solveContinuousLyapunov(s.A, s.B * s.B.transpose())
                                        : solveDiscreteLyapunov(s.A, s.B * s.B.transpose());
    const Eigen::MatrixXd Q = dt == 0.0 ? solveContinuousLyapunov(s.A.transpose(), s.C.transpose() * s.C)
                                        : solveDiscreteLyapunov(s.A.transpose(), s.C.transpose() * s.C);
    Eigen::VectorXd hsv;
    const ModalDecomposition d = balancingDecomposition(s, 1.0, &hsv);
    const Eigen::MatrixXd T = d.V.real(), Ti = d.W.real().transpose();
    EXPECT_EQ(d.V.imag().norm() + d.W.imag().norm(), 0.0);  // real by construction
    const Eigen::MatrixXd S = hsv.asDiagonal();
    EXPECT_TRUE(test::matricesNearAbs(Ti * T, Eigen::MatrixXd::Identity(n, n), 1e-9, "T⁻¹T"));
    EXPECT_TRUE(test::matricesNearAbs(Ti * P * Ti.transpose(), S, 1e-9 * hsv(0), "T⁻¹PT⁻ᵀ")) << "dt " << dt;
    EXPECT_TRUE(test::matricesNearAbs(T.transpose() * Q * T, S, 1e-9 * hsv(0), "TᵀQT")) << "dt " << dt;
    // σ² are the eigenvalues of P Q.
    Eigen::VectorXd ev = Eigen::EigenSolver<Eigen::MatrixXd>(P * Q).eigenvalues().real();
    std::sort(ev.data(), ev.data() + n, std::greater<double>());
    EXPECT_TRUE(test::matricesNearAbs(ev.cwiseSqrt(), hsv, 1e-8 * hsv(0), "sqrt eig(PQ)"));
  }
}

}  // namespace
}  // namespace snaprom
