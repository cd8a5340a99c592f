#include "solvers/uvlm_lattice.h"

#include <cmath>

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Eigen::Vector3d segmentVelocity(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b) {
  // PLANT.md §2.1: v = (r1×r2)/(4π|r1×r2|²) · r0·(r1/|r1| − r2/|r2|)
  const Eigen::Vector3d r1 = p - a, r2 = p - b, r0 = b - a;
  const Eigen::Vector3d c = r1.cross(r2);
  const double c2 = c.squaredNorm();
  const double r02 = r0.squaredNorm();
  if (c2 < 1e-10 * r02 * r02) return Eigen::Vector3d::Zero();
  const double n1 = r1.norm(), n2 = r2.norm();
  const double k = r0.dot(r1 / n1 - r2 / n2) / (4.0 * kPi * c2);
  return k * c;
}

namespace {

// e_z · velocity of the planar ring [xf, xr] × [yl, yr] (LE-left → LE-right → TE-right → TE-left)
// at the planar point p = (px, py, 0). For z = 0 the kernel simplifies only in the cross product;
// the full formula is used so that the kernel is the one written in PLANT.md.
double ringUpwash(double px, double py, double xf, double xr, double yl, double yr) {
  const Eigen::Vector3d p(px, py, 0.0);
  const Eigen::Vector3d a(xf, yl, 0.0), b(xf, yr, 0.0), c(xr, yr, 0.0), d(xr, yl, 0.0);
  return segmentVelocity(p, a, b).z() + segmentVelocity(p, b, c).z() + segmentVelocity(p, c, d).z() +
         segmentVelocity(p, d, a).z();
}

}  // namespace

UvlmLattice buildLattice(const WingConfig& cfg, double V, double dt) {
  UvlmLattice L;
  const int M = cfg.chord_panels, Ny = 2 * cfg.span_panels, Mw = cfg.wake_rows;
  const double c = cfg.chord, s = cfg.semi_span;
  L.M = M;
  L.Ny = Ny;
  L.Mw = Mw;
  L.K = static_cast<Eigen::Index>(M) * Ny;
  L.Kw = static_cast<Eigen::Index>(Mw) * Ny;
  L.x_edge.resize(M + 1);
  for (int i = 0; i <= M; ++i) L.x_edge[i] = c * i / M;
  L.y_edge.resize(Ny + 1);
  for (int j = 0; j <= Ny; ++j)
    L.y_edge[j] = cfg.cosine_spacing ? -s * std::cos(kPi * j / Ny) : -s + 2.0 * s * j / Ny;
  L.y_edge[cfg.span_panels] = 0.0;  // exact centre line (R/L split)
  L.y_mid.resize(Ny);
  L.dy.resize(Ny);
  for (int j = 0; j < Ny; ++j) {
    L.y_mid[j] = 0.5 * (L.y_edge[j] + L.y_edge[j + 1]);
    L.dy[j] = L.y_edge[j + 1] - L.y_edge[j];
  }
  const double shed = c + cfg.shed_offset * V * dt;  // Katz–Plotkin shed-vortex placement
  L.ring_front.resize(M);
  L.ring_rear.resize(M);
  L.colloc_x.resize(M);
  for (int i = 0; i < M; ++i) {
    const double dx = L.x_edge[i + 1] - L.x_edge[i];
    L.ring_front[i] = L.x_edge[i] + 0.25 * dx;
    L.colloc_x[i] = L.x_edge[i] + 0.75 * dx;
  }
  for (int i = 0; i + 1 < M; ++i) L.ring_rear[i] = L.ring_front[i + 1];
  L.ring_rear[M - 1] = shed;
  L.wake_front.resize(Mw);
  L.wake_rear.resize(Mw);
  for (int l = 0; l < Mw; ++l) {
    L.wake_front[l] = shed + l * V * dt;
    L.wake_rear[l] = L.wake_front[l] + V * dt;
  }
  if (cfg.far_last) L.wake_rear[Mw - 1] = L.wake_front[Mw - 1] + cfg.far_length * s;

  L.Ab.resize(L.K, L.K);
  L.Aw.resize(L.K, L.Kw);
  const Eigen::Index K = L.K;
  // Row-parallel: every entry is an independent, identically ordered sum (thread-count invariant).
#pragma omp parallel for schedule(static)
  for (Eigen::Index k = 0; k < K; ++k) {
    const int i = static_cast<int>(k / Ny), j = static_cast<int>(k % Ny);
    const double px = L.colloc_x[i], py = L.y_mid[j];
    for (int i2 = 0; i2 < M; ++i2)
      for (int j2 = 0; j2 < Ny; ++j2)
        L.Ab(k, L.bound(i2, j2)) =
            ringUpwash(px, py, L.ring_front[i2], L.ring_rear[i2], L.y_edge[j2], L.y_edge[j2 + 1]);
    for (int l = 0; l < Mw; ++l)
      for (int j2 = 0; j2 < Ny; ++j2)
        L.Aw(k, L.wake(l, j2)) =
            ringUpwash(px, py, L.wake_front[l], L.wake_rear[l], L.y_edge[j2], L.y_edge[j2 + 1]);
  }
  return L;
}

Eigen::MatrixXd foldedAic(const UvlmLattice& L) {
  Eigen::MatrixXd A = L.Ab;
  for (int l = 0; l < L.Mw; ++l)
    for (int j = 0; j < L.Ny; ++j) A.col(L.bound(L.M - 1, j)) += L.Aw.col(L.wake(l, j));
  return A;
}

}  // namespace snaprom
