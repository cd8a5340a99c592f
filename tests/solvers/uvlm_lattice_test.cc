// docs/plant.md §2.1 lattice / Biot–Savart and the steady checks V1 (C_Lα table) and V12 (induced drag).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "solvers/uvlm_lattice.h"
#include "solvers/wing.h"

namespace snaprom {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(UvlmBiotSavart, LongSegmentApproachesInfiniteLine) {
  // |v| = 1/(2π d) for an infinite line; a segment of half-length L gives (1/(2πd)) L/√(L²+d²).
  const double d = 0.3, L = 1e4;
  const Eigen::Vector3d v = segmentVelocity({0, 0, d}, {0, -L, 0}, {0, L, 0});
  EXPECT_NEAR(v.norm(), 1.0 / (2.0 * kPi * d) * L / std::sqrt(L * L + d * d), 1e-12);
  // Right-hand rule: v ∝ dl × r with dl = e_y and r = e_z (segment to point), i.e. +e_x.
  EXPECT_GT(v.x(), 0.0);
  // Point on the segment line: cut-off gives exactly zero.
  EXPECT_EQ(segmentVelocity({0, 5, 0}, {0, -1, 0}, {0, 1, 0}).norm(), 0.0);
}

TEST(UvlmBiotSavart, RingAtItsCentreMatchesSquareLoop) {
  // Square ring of side a: |v| at the centre = 2√2/(π a).
  const double a = 0.5;
  const Eigen::Vector3d p(0, 0, 0), A(-a / 2, -a / 2, 0), B(-a / 2, a / 2, 0), C(a / 2, a / 2, 0),
      D(a / 2, -a / 2, 0);
  const Eigen::Vector3d v = segmentVelocity(p, A, B) + segmentVelocity(p, B, C) + segmentVelocity(p, C, D) +
                            segmentVelocity(p, D, A);
  EXPECT_NEAR(std::abs(v.z()), 2.0 * std::sqrt(2.0) / (kPi * a), 1e-12);
  // LE-left → LE-right → TE-right → TE-left with x aft: the ring induces downwash inside.
  EXPECT_LT(v.z(), 0.0);
}

TEST(UvlmLattice, GeometryAndThreadCountInvariance) {
  const WingConfig c;
  omp_set_num_threads(1);
  const UvlmLattice one = buildLattice(c, 30.0, 0.006);
  omp_set_num_threads(2);
  const UvlmLattice two = buildLattice(c, 30.0, 0.006);
  EXPECT_EQ(one.K, 64);
  EXPECT_EQ(one.Kw, 480);
  EXPECT_NEAR(one.ring_rear[3], c.chord + 0.25 * 30.0 * 0.006, 1e-15);  // ε V dt shed offset
  EXPECT_NEAR(one.wake_rear[0] - one.wake_front[0], 30.0 * 0.006, 1e-15);
  EXPECT_NEAR(one.wake_rear[29] - one.wake_front[29], 200.0 * c.semi_span, 1e-9);  // far_last
  // Bit-identical regardless of thread count (STYLE.md §7).
  EXPECT_TRUE((one.Ab.array() == two.Ab.array()).all());
  EXPECT_TRUE((one.Aw.array() == two.Aw.array()).all());
}

double clAlpha(double AR, int M, int N) {
  WingConfig c;
  c.modes = 0;  // rigid
  c.semi_span = AR * c.chord / 2.0;
  c.chord_panels = M;
  c.span_panels = N;
  return WingPlant(c, 20.0).trim().CLalpha_rigid;
}

TEST(UvlmSteady, V1ClAlphaTable) {
  // docs/plant.md §5 V1 [P]: (M, N per half) = (4,8), (8,16), (16,32), then Helmbold.
  const double AR[] = {4.0, 20.0 / 3.0, 10.0, 20.0};
  const double table[4][4] = {{3.7652, 3.6909, 3.6520, 3.8832},
                              {4.5197, 4.4417, 4.4000, 4.6749},
                              {5.0018, 4.9254, 4.8833, 5.1510},
                              {5.5830, 5.5183, 5.4786, 5.6862}};
  const int mesh[3][2] = {{4, 8}, {8, 16}, {16, 32}};
  for (int a = 0; a < 4; ++a) {
    const double A = AR[a];
    const double helmbold = 2.0 * kPi * A / (2.0 + std::sqrt(A * A + 4.0));
    EXPECT_NEAR(helmbold, table[a][3], 1e-4) << "AR " << A;
    double prev = 1e9;
    for (int m = 0; m < 3; ++m) {
      const double cla = clAlpha(A, mesh[m][0], mesh[m][1]);
      // regression ≤ 1e-3 relative (docs/plant.md), the table has 5 significant digits
      EXPECT_NEAR(cla / table[a][m], 1.0, 1e-3) << "AR " << A << " mesh " << m << " CLa " << cla;
      EXPECT_LT(cla, prev) << "monotone decrease with refinement";
      EXPECT_GE(cla / helmbold, 0.90);
      EXPECT_LE(cla / helmbold, 1.0);
      prev = cla;
    }
  }
}

TEST(UvlmSteady, V12InducedDrag) {
  const WingConfig c;  // REF
  const WingTrim t = WingPlant(c, 20.0).trim();
  const double a0 = c.alpha0_deg * kPi / 180.0;
  // [P]: CD_i/α² = 0.9367, e = 1.041 (4 significant digits).
  EXPECT_NEAR(t.CDi / (a0 * a0), 0.9367, 0.00005 + 1e-3 * 0.9367);
  EXPECT_NEAR(t.span_efficiency, 1.041, 0.0005 + 1e-3);
  EXPECT_GT(t.CDi, 0.0);
  // e ∈ [0.95, 1.05] at N ≥ 16 per half; (4,32) gives 0.995 [P].
  for (int N : {16, 32}) {
    WingConfig f = c;
    f.modes = 0;
    f.span_panels = N;
    const double e = WingPlant(f, 20.0).trim().span_efficiency;
    EXPECT_GE(e, 0.95) << "N = " << N;
    EXPECT_LE(e, 1.05) << "N = " << N;
    if (N == 32) {
      EXPECT_NEAR(e, 0.995, 0.0005 + 1e-3);
    }
  }
}

}  // namespace
}  // namespace snaprom
