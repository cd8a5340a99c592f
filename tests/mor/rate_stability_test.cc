// Rate-bounded LPV stability certificate (seed 002 Sec. III-C) against analytic thresholds.
//
// Rotated-frame system (continuous): A(θ) = R(θ) A₀ R(θ)ᵀ, A₀ = [−1 k; 0 −1], R(θ) the rotation by θ.
// Every frozen A(θ) has the double eigenvalue −1. In z = R(θ)ᵀx the system is ż = (A₀ − θ̇J)z,
// J = [0 −1; 1 0], so a constant rate θ̇ = ω gives det(A₀ − ωJ) = ω² + kω + 1, which is < 0 (unstable)
// for ω between the roots −(k ∓ √(k²−4))/2: the system loses stability at |θ̇| = ν* = (k − √(k²−4))/2
// (k = 2.5: ν* = 0.5). With the Lyapunov basis {1, cos 2θ, sin 2θ} on a uniform grid of N = 8 angles,
// averaging a solution over the rotations by 2π/N (the LMIs are convex and invariant) gives one of the
// form P(θ) = R(θ) P̃ R(θ)ᵀ, whose LMIs reduce to a common Lyapunov matrix P̃ of A₀ ± νJ. By Shorten &
// Narendra (IEEE TAC 1999) two Hurwitz 2 × 2 matrices have one iff the pencils A + γB and A + γB⁻¹
// (γ ≥ 0) are Hurwitz; for A, B = A₀ ∓ νJ both pencils reduce to det(A₀ − ωJ) > 0 on |ω| ≤ ν, i.e.
// ν < ν*. So the certificate exists exactly for ν < ν* = 0.5, the true stability bound.
// Quadratic stability (constant P): averaging gives P = I, feasible iff A₀ + A₀ᵀ ≺ 0 iff k < 2
// (continuous), and iff ‖A₀‖₂ < 1 for the discrete A₀ = λ[1 k; 0 1] (‖·‖₂ = λ(k + √(k² + 4))/2).
#include "mor/rate_stability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/error.h"

namespace snaprom {
namespace {

Eigen::Matrix2d rot(double t) {
  Eigen::Matrix2d r;
  r << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
  return r;
}

struct Rotated {
  std::vector<Eigen::MatrixXd> A;
  Grid grid;
};

Rotated rotatedSystem(const Eigen::Matrix2d& A0, int N) {
  Rotated s;
  std::vector<double> th;
  for (int i = 0; i < N; ++i) {
    th.push_back(2 * M_PI * i / N);
    s.A.push_back(rot(th.back()) * A0 * rot(th.back()).transpose());
  }
  s.grid = Grid::fromValues(th, "theta");
  return s;
}

LyapunovBasis fourierBasis() {
  LyapunovBasis b;
  b.size = 3;
  b.names = {"1", "cos 2θ", "sin 2θ"};
  b.value = [](const Eigen::VectorXd& r) {
    return Eigen::Vector3d(1.0, std::cos(2 * r(0)), std::sin(2 * r(0))).eval();
  };
  b.gradient = [](const Eigen::VectorXd& r) {
    Eigen::MatrixXd g(3, 1);
    g << 0.0, -2 * std::sin(2 * r(0)), 2 * std::cos(2 * r(0));
    return g;
  };
  return b;
}

Eigen::Matrix2d jordanLike(double lambda, double k) {
  Eigen::Matrix2d a;
  a << lambda, k, 0, lambda;
  return a;
}

TEST(RateStability, RotatedFrameCertifiedBelowAndRefusedAboveTheAnalyticRate) {
  const double k = 2.5, nuStar = 0.5 * (k - std::sqrt(k * k - 4));  // = 0.5
  ASSERT_NEAR(nuStar, 0.5, 1e-15);
  const Rotated s = rotatedSystem(jordanLike(-1, k), 8);
  // Beyond ν* the system is genuinely unstable: constant rate ω = −0.51 makes A₀ − ωJ unstable.
  Eigen::Matrix2d J;
  J << 0, -1, 1, 0;
  EXPECT_GT(Eigen::EigenSolver<Eigen::Matrix2d>(jordanLike(-1, k) + 0.51 * J).eigenvalues().real().maxCoeff(),
            0);
  RateStabilityOptions o;
  o.basis = fourierBasis();
  for (double nu : {0.0, 0.3, 0.45, 0.49}) {
    o.rate = {nu};
    const RateStabilityResult r = rateBoundedStability(s.A, 0.0, s.grid, o);
    std::cout << "ν = " << nu << " (ν* = 0.5): " << toString(r.status) << ", t* = " << r.solver_objective
              << ", margin " << r.margin << " 1/s\n";
    EXPECT_EQ(r.status, RateStabilityStatus::certified) << "ν = " << nu << ": " << r.summary();
    EXPECT_GT(r.margin, 0) << nu;
    EXPECT_GE(r.min_eig_P, 1.0 - 1e-6) << nu;  // the SDP's normalisation P ⪰ I
    EXPECT_TRUE(r.exact_in_rate);
  }
  for (double nu : {0.51, 0.55, 0.7, 2.0}) {
    o.rate = {nu};
    const RateStabilityResult r = rateBoundedStability(s.A, 0.0, s.grid, o);
    std::cout << "ν = " << nu << " (ν* = 0.5): " << toString(r.status) << ", t* = " << r.solver_objective
              << "\n";
    EXPECT_EQ(r.status, RateStabilityStatus::not_certified) << "ν = " << nu << ": " << r.summary();
    EXPECT_LT(r.solver_objective, 0) << nu;
  }
}

TEST(RateStability, CertificateLmisHoldWhenRecheckedOffTheGrid) {
  // P(θ) = Σ f_j(θ) P_j from the SDP at ν = 0.45, evaluated at 360 angles between the 8 grid points with
  // the exact A(θ): the rotated-frame certificate is equivariant, so it holds everywhere (the averaging
  // argument of the file comment), up to the SDP's accuracy.
  const Eigen::Matrix2d A0 = jordanLike(-1, 2.5);
  const Rotated s = rotatedSystem(A0, 8);
  RateStabilityOptions o;
  o.basis = fourierBasis();
  o.rate = {0.45};
  const RateStabilityResult r = rateBoundedStability(s.A, 0.0, s.grid, o);
  ASSERT_EQ(r.status, RateStabilityStatus::certified) << r.summary();
  double worst = -INFINITY;
  for (int i = 0; i < 360; ++i) {
    const double t = 2 * M_PI * i / 360;
    const Eigen::Vector3d f(1, std::cos(2 * t), std::sin(2 * t)),
        df(0, -2 * std::sin(2 * t), 2 * std::cos(2 * t));
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero(), dP = Eigen::Matrix2d::Zero();
    for (int j = 0; j < 3; ++j) P += f(j) * r.P_basis[j], dP += df(j) * r.P_basis[j];
    const Eigen::Matrix2d A = rot(t) * A0 * rot(t).transpose();
    for (double sgn : {-1.0, 1.0}) {
      const Eigen::Matrix2d L = A.transpose() * P + P * A + sgn * 0.45 * dP;
      worst = std::max(worst, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(L).eigenvalues().maxCoeff() /
                                  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(P).eigenvalues().maxCoeff());
    }
  }
  EXPECT_LT(worst, 0.0);
}

TEST(RateStability, QuadraticStabilityThresholdContinuous) {
  // Constant P (degree 0): certified iff A₀ + A₀ᵀ ≺ 0 iff k < 2, for any rate.
  RateStabilityOptions o;
  o.degree = 0;
  o.rate = {100.0};
  const Rotated good = rotatedSystem(jordanLike(-1, 1.9), 8), bad = rotatedSystem(jordanLike(-1, 2.1), 8);
  const RateStabilityResult a = rateBoundedStability(good.A, 0.0, good.grid, o);
  const RateStabilityResult b = rateBoundedStability(bad.A, 0.0, bad.grid, o);
  EXPECT_EQ(a.status, RateStabilityStatus::certified) << a.summary();
  EXPECT_EQ(b.status, RateStabilityStatus::not_certified) << b.summary();
}

TEST(RateStability, QuadraticStabilityThresholdDiscrete) {
  // x_{k+1} = A(θ_k) x_k with A₀ = λ[1 k; 0 1], k = 0.5: constant P certified iff ‖A₀‖₂ < 1 iff
  // λ < λ* = 2/(k + √(k² + 4)) = 0.78078.
  const double k = 0.5, lstar = 2 / (k + std::sqrt(k * k + 4));
  RateStabilityOptions o;
  o.degree = 0;
  o.rate = {1.0};
  for (double l : {0.97 * lstar, 0.99 * lstar}) {
    const Rotated s = rotatedSystem(jordanLike(l, l * k), 8);  // λ[1 k; 0 1]
    const RateStabilityResult r = rateBoundedStability(s.A, 0.01, s.grid, o);
    EXPECT_EQ(r.status, RateStabilityStatus::certified) << l << ": " << r.summary();
    EXPECT_FALSE(r.continuous);
  }
  for (double l : {1.01 * lstar, 1.05 * lstar}) {
    const Rotated s = rotatedSystem(jordanLike(l, l * k), 8);  // λ[1 k; 0 1]
    const RateStabilityResult r = rateBoundedStability(s.A, 0.01, s.grid, o);
    EXPECT_EQ(r.status, RateStabilityStatus::not_certified) << l << ": " << r.summary();
  }
}

TEST(RateStability, DiscreteAffineBasisStepsAreVerticesAndClippedToTheRange) {
  // Two frozen-stable discrete points with a slow rate: the affine basis is certified; the steps at
  // the end points of the range only point inwards (one-sided), so a huge rate still gives a finite
  // problem, and ν = 0 reduces to one Stein inequality per point.
  std::vector<Eigen::MatrixXd> A = {jordanLike(0.9, 1.0), jordanLike(0.5, -1.0)};
  const Grid g = Grid::fromValues({0.0, 1.0});
  RateStabilityOptions o;
  o.rate = {0.0};
  const RateStabilityResult r0 = rateBoundedStability(A, 0.1, g, o);
  EXPECT_EQ(r0.status, RateStabilityStatus::certified) << r0.summary();
  EXPECT_TRUE(r0.exact_in_rate);
  EXPECT_TRUE(r0.midpoints_checked);
  // An unstable frozen point can never be certified.
  A[1] = jordanLike(1.01, 0.0);
  const RateStabilityResult r1 = rateBoundedStability(A, 0.1, g, o);
  EXPECT_EQ(r1.status, RateStabilityStatus::not_certified) << r1.summary();
}

TEST(RateStability, BadInputAndMissingSolver) {
  const Rotated s = rotatedSystem(jordanLike(-1, 1.0), 8);
  RateStabilityOptions o;
  o.rate = {-1.0};
  EXPECT_THROW(rateBoundedStability(s.A, 0.0, s.grid, o), OptionError);
  o.rate = {1.0, 2.0};
  EXPECT_THROW(rateBoundedStability(s.A, 0.0, s.grid, o), OptionError);
  o.rate = {1.0};
  std::vector<Eigen::MatrixXd> wrong = s.A;
  wrong[3] = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(rateBoundedStability(wrong, 0.0, s.grid, o), InputError);
  o.solver.executable = "/nonexistent/csdp";
  const RateStabilityResult r = rateBoundedStability(s.A, 0.0, s.grid, o);
  EXPECT_EQ(r.status, RateStabilityStatus::solver_failure);
  EXPECT_NE(r.message.find("/nonexistent/csdp"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace snaprom
