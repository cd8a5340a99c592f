// Warnings of the Lyapunov / Stein solvers (issue 19): "nearly violates unique solvability" only where
// two eigenvalues nearly give λ_i + λ_j = 0 or λ_i λ_j = 1 — not on a stable system whose state is badly
// scaled (which made ‖A‖_F large and the warning fire on every point of the plant) — and in words, not
// C++ function names. Systems are built as A = T Λ T⁻¹ with chosen eigenvalues Λ.
#include <gtest/gtest.h>

#include <cmath>

#include "linalg/lyapunov.h"

namespace snaprom {
namespace {

bool hasCode(const LyapunovResult& r, const std::string& code) {
  for (const auto& w : r.warnings)
    if (w.code == code) return true;
  return false;
}

// Real Schur-form block of r e^{±iθ} and a real eigenvalue, in coordinates scaled by T = diag(t).
Eigen::MatrixXd scaledSystem(double r, double theta, double real, const Eigen::Vector3d& t) {
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  L.topLeftCorner<2, 2>() << r * std::cos(theta), -r * std::sin(theta), r * std::sin(theta),
      r * std::cos(theta);
  L(2, 2) = real;
  Eigen::Matrix3d Q;  // a fixed non-orthogonal mixing so that every entry of A is affected by T
  Q << 1, 0.3, -0.2, 0.1, 1, 0.4, -0.3, 0.2, 1;
  const Eigen::Matrix3d T = t.asDiagonal() * Q;
  return T * L * T.inverse();
}

TEST(LyapunovWarnings, StableBadlyScaledSystemGivesNoSolvabilityWarning) {
  // |λ| = 0.97 and 0.9: min |1 − λ_i λ_j| = 1 − 0.97² ≈ 0.059, far from singular. State scaled over
  // 5 decades: ‖A‖_F ~ 1e4 (the former rule, 1e-8 ‖A‖_F², warned here).
  const Eigen::MatrixXd A = scaledSystem(0.97, 0.3, 0.9, Eigen::Vector3d(1.0, 1e4, 1e-1));
  ASSERT_GT(1e-8 * A.squaredNorm(), 1.0 - 0.97 * 0.97);  // the case that used to warn
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(3, 3);
  const LyapunovResult r = solveDiscreteLyapunov(A, Q, LyapunovOptions{});
  EXPECT_FALSE(hasCode(r, "ill_conditioned")) << r.summary();
  EXPECT_NEAR(r.min_block_separation, 1.0 - 0.97 * 0.97, 1e-9);
}

TEST(LyapunovWarnings, NearlySingularSteinEquationWarnsInWords) {
  // λ = 1 − 5e-11: 1 − λ² ≈ 1e-10, within 1e-8 of singular.
  Eigen::Matrix2d A;
  A << 1.0 - 5e-11, 0.0, 0.0, 0.5;
  const LyapunovResult r = solveDiscreteLyapunov(A, Eigen::Matrix2d::Identity(), LyapunovOptions{});
  ASSERT_TRUE(hasCode(r, "ill_conditioned")) << r.summary();
  for (const auto& w : r.warnings) {
    EXPECT_EQ(w.message.find("solveDiscreteLyapunov"), std::string::npos) << w.message;
    if (w.code == "ill_conditioned") {
      EXPECT_NE(w.message.find("Stein equation"), std::string::npos) << w.message;
    }
  }
}

TEST(LyapunovWarnings, NearlySingularLyapunovEquationWarnsOnlyWhenNear) {
  // Continuous pair −ζω ± iω, ω = 100: λ + λ̄ = −2ζω against ρ = ω. ζ = 1e-9 → 2e-7 ≤ 1e-8 · 100: near.
  // ζ = 1e-3 → 0.2: lightly damped but not near; scaled by 1e4, still no warning.
  for (double zeta : {1e-9, 1e-3}) {
    const double w = 100.0;
    Eigen::Matrix2d L;
    L << -zeta * w, -w, w, -zeta * w;
    Eigen::Matrix2d T;
    T << 1.0, 0.2, 0.0, 1e4;
    const Eigen::Matrix2d A = T * L * T.inverse();
    const LyapunovResult r = solveContinuousLyapunov(A, Eigen::Matrix2d::Identity(), LyapunovOptions{});
    EXPECT_EQ(hasCode(r, "ill_conditioned"), zeta < 1e-6) << zeta << "\n" << r.summary();
    for (const auto& x : r.warnings)
      EXPECT_EQ(x.message.find("solveContinuousLyapunov"), std::string::npos) << x.message;
  }
}

}  // namespace
}  // namespace snaprom
