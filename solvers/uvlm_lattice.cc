#include "solvers/uvlm_lattice.h"

#include <cmath>

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Eigen::Vector3d segmentVelocity(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b) {
  // docs/plant.md §2.1: v = (r1×r2)/(4π|r1×r2|²) · r0·(r1/|r1| − r2/|r2|)
  const Eigen::Vector3d r1 = p - a, r2 = p - b, r0 = b - a;
  const Eigen::Vector3d c = r1.cross(r2);
  const double c2 = c.squaredNorm();
  const double r02 = r0.squaredNorm();
  if (c2 < 1e-10 * r02 * r02) return Eigen::Vector3d::Zero();
  const double n1 = r1.norm(), n2 = r2.norm();
  const double k = r0.dot(r1 / n1 - r2 / n2) / (4.0 * kPi * c2);
  return k * c;
}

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
  // Each ring is the sum of its four segments; adjacent rings of a row/strip share segments, so the
  // segment upwash is evaluated once per unique segment (≈ half the kernel calls) and combined as
  // ring(r,j) = Sp(r,j) − Sp(r+1,j) + Ch(r,j+1) − Ch(r,j), with Sp the spanwise segment
  // (x_r,y_j)→(x_r,y_{j+1}) and Ch the chordwise one (x_r,y_e)→(x_{r+1},y_e).
  auto ringsOnLines = [&](const Eigen::VectorXd& front, const Eigen::VectorXd& rear_last, int rows,
                          const Eigen::Vector3d& p, Eigen::MatrixXd& sp, Eigen::MatrixXd& chd,
                          Eigen::VectorXd& xl) {
    xl.resize(rows + 1);
    xl.head(rows) = front;
    xl[rows] = rear_last[rows - 1];
    sp.resize(rows + 1, Ny);
    chd.resize(rows, Ny + 1);
    for (int r = 0; r <= rows; ++r)
      for (int j = 0; j < Ny; ++j)
        sp(r, j) = segmentVelocity(p, {xl[r], L.y_edge[j], 0.0}, {xl[r], L.y_edge[j + 1], 0.0}).z();
    for (int r = 0; r < rows; ++r) {
      // a ring's rear edge is the next ring's front edge except for the last row
      const double xr = r + 1 < rows ? xl[r + 1] : rear_last[rows - 1];
      for (int e = 0; e <= Ny; ++e)
        chd(r, e) = segmentVelocity(p, {xl[r], L.y_edge[e], 0.0}, {xr, L.y_edge[e], 0.0}).z();
    }
  };
  // Row-parallel: every entry is an independent, identically ordered sum (thread-count invariant).
#pragma omp parallel
  {
    Eigen::MatrixXd sp, chd;
    Eigen::VectorXd xl;
#pragma omp for schedule(static)
    for (Eigen::Index k = 0; k < K; ++k) {
      const int i = static_cast<int>(k / Ny), j = static_cast<int>(k % Ny);
      const Eigen::Vector3d p(L.colloc_x[i], L.y_mid[j], 0.0);
      ringsOnLines(L.ring_front, L.ring_rear, M, p, sp, chd, xl);
      for (int r = 0; r < M; ++r)
        for (int jj = 0; jj < Ny; ++jj)
          L.Ab(k, L.bound(r, jj)) = sp(r, jj) - sp(r + 1, jj) + chd(r, jj + 1) - chd(r, jj);
      ringsOnLines(L.wake_front, L.wake_rear, Mw, p, sp, chd, xl);
      for (int r = 0; r < Mw; ++r)
        for (int jj = 0; jj < Ny; ++jj)
          L.Aw(k, L.wake(r, jj)) = sp(r, jj) - sp(r + 1, jj) + chd(r, jj + 1) - chd(r, jj);
    }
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
