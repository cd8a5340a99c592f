#include "solvers/wing_nonlinear.h"

#include <cmath>
#include <vector>

#include "core/error.h"

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d ringVelocity(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  return segmentVelocity(p, a, b) + segmentVelocity(p, b, c) + segmentVelocity(p, c, d) +
         segmentVelocity(p, d, a);
}
}  // namespace

// Vertex grid (M + M_w + 1) × (N_y + 1) in the wind frame: rows 0..M−1 bound-ring fronts, row M
// the shed line (TE + ε V dt along the freestream), rows M+1.. the wake-row rear edges.
struct WingNonlinear::Geometry {
  int rows = 0, cols = 0;
  std::vector<Eigen::Vector3d> vert;
  std::vector<Eigen::Vector3d> colloc, normal;  // K
  Eigen::VectorXd w;                            // K, (V∞ − ζ̇)·n
  Eigen::Vector3d zb;                           // body normal direction R_α e_z
  double alpha = 0.0;
  const Eigen::Vector3d& at(int r, int e) const { return vert[static_cast<size_t>(r) * cols + e]; }
};

WingNonlinear::WingNonlinear(const WingConfig& cfg, double speed) : lin_(cfg, speed) {}

WingNonlinear::Geometry WingNonlinear::geometry(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                                const Eigen::Ref<const Eigen::VectorXd>& u, double Fs_dot,
                                                double Fas_dot) const {
  const WingConfig& c = lin_.cfg_;
  const UvlmLattice& L = lin_.lat_;
  const ModalStructure& st = lin_.str_;
  const int M = L.M, Ny = L.Ny, Mw = L.Mw, nm = c.modes;
  const double V = lin_.V_, dt = lin_.dt_, ch = c.chord, s = c.semi_span;
  const double x_ea = c.x_ea * ch, x_ref = c.x_ref * ch, xh = c.hinge;
  Geometry g;
  g.alpha = c.alpha0_deg * kPi / 180.0 + u[kAlpha];
  const double ca = std::cos(g.alpha), sa = std::sin(g.alpha);
  g.zb = Eigen::Vector3d(sa, 0.0, ca);
  // section state at span y: h, θ and their rates (mode side by sign of y)
  auto section = [&](double y, double& h, double& th, double& hd, double& thd) {
    h = th = hd = thd = 0.0;
    const double eta = std::abs(y);
    const int off = y > 0.0 ? 0 : nm;
    if (y == 0.0) return;
    for (int m = 0; m < nm; ++m) {
      const double hm = st.bending(m, eta), tm = st.twist(m, eta);
      h += hm * q[off + m];
      th += tm * q[off + m];
      hd += hm * v[off + m];
      thd += tm * v[off + m];
    }
  };
  auto chi = [&](double y) {
    const double ay = std::abs(y);
    return (ay >= c.morph_inner * s && ay <= c.morph_outer * s) ? 1.0 : 0.0;
  };
  auto camber = [&](double x, double y, double& zm, double& slope, double& zmdot) {
    const double xi = x / ch;
    const double F = u[kMorphSym] + (y > 0 ? 1.0 : (y < 0 ? -1.0 : 0.0)) * u[kMorphAsym];
    const double Fd = Fs_dot + (y > 0 ? 1.0 : (y < 0 ? -1.0 : 0.0)) * Fas_dot;
    const double gg = xi > xh ? (xi - xh) * (xi - xh) / (1.0 - xh) : 0.0;
    const double gp = xi > xh ? 2.0 * (xi - xh) / (1.0 - xh) : 0.0;
    zm = -ch * gg * chi(y) * F;
    slope = -gp * chi(y) * F;
    zmdot = -ch * gg * chi(y) * Fd;
  };
  // body (x, y) → wind frame; also velocity (no α̇: α is an incidence input) and normal
  auto map = [&](double x, double y, Eigen::Vector3d* vel, Eigen::Vector3d* nrm) {
    double h, th, hd, thd, zm, slope, zmd;
    section(y, h, th, hd, thd);
    camber(x, y, zm, slope, zmd);
    const double dx = x - x_ea, ct = std::cos(th), st_ = std::sin(th);
    const double xs = x_ea + dx * ct + zm * st_, zs = h - dx * st_ + zm * ct;  // exact θ about EA
    const Eigen::Vector3d P(x_ref + (xs - x_ref) * ca + zs * sa, y, -(xs - x_ref) * sa + zs * ca);
    if (vel) {
      const double vx = thd * (-dx * st_ + zm * ct) + zmd * st_;
      const double vz = hd + thd * (-dx * ct - zm * st_) + zmd * ct;
      const Eigen::Vector3d ve(vx * ca + vz * sa, 0.0, -vx * sa + vz * ca);
      const Eigen::Vector3d omega(-u[kRollRate], u[kPitchRate], -u[kYawRate]);
      *vel = ve + omega.cross(P - Eigen::Vector3d(x_ref, 0.0, 0.0));
    }
    if (nrm) {
      const double nx0 = -slope, nz0 = 1.0;  // camber normal (−dz/dx, 1)
      const double nx1 = nx0 * ct + nz0 * st_, nz1 = -nx0 * st_ + nz0 * ct;
      *nrm = Eigen::Vector3d(nx1 * ca + nz1 * sa, 0.0, -nx1 * sa + nz1 * ca).normalized();
    }
    return P;
  };
  g.rows = M + Mw + 1;
  g.cols = Ny + 1;
  g.vert.resize(static_cast<size_t>(g.rows) * g.cols);
  const Eigen::Vector3d ex(1.0, 0.0, 0.0);
  for (int e = 0; e <= Ny; ++e) {
    const double y = L.y_edge[e];
    for (int r = 0; r < M; ++r)
      g.vert[static_cast<size_t>(r) * g.cols + e] = map(L.ring_front[r], y, nullptr, nullptr);
    const Eigen::Vector3d te = map(ch, y, nullptr, nullptr);
    const double shed = L.ring_rear[M - 1] - ch;  // ε V dt
    g.vert[static_cast<size_t>(M) * g.cols + e] = te + shed * ex;
    for (int l = 0; l < Mw; ++l)
      g.vert[static_cast<size_t>(M + 1 + l) * g.cols + e] = te + (L.wake_rear[l] - ch) * ex;
  }
  const Eigen::Index K = L.K;
  g.colloc.resize(static_cast<size_t>(K));
  g.normal.resize(static_cast<size_t>(K));
  g.w.resize(K);
  const Eigen::Vector3d Vinf(V, 0.0, 0.0);
  (void)dt;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < Ny; ++j) {
      const Eigen::Index k = L.bound(i, j);
      Eigen::Vector3d vel, n;
      g.colloc[static_cast<size_t>(k)] = map(L.colloc_x[i], L.y_mid[j], &vel, &n);
      g.normal[static_cast<size_t>(k)] = n;
      g.w[k] = (Vinf - vel).dot(n);
    }
  return g;
}

WingNonlinear::Loads WingNonlinear::loads(const Geometry& g, const Eigen::Ref<const Eigen::VectorXd>& gb,
                                          const Eigen::Ref<const Eigen::VectorXd>& gw,
                                          const Eigen::Ref<const Eigen::VectorXd>& u,
                                          const Eigen::Ref<const Eigen::VectorXd>& gdot) const {
  const WingConfig& c = lin_.cfg_;
  const UvlmLattice& L = lin_.lat_;
  const ModalStructure& st = lin_.str_;
  const int M = L.M, Ny = L.Ny, Mw = L.Mw, nm = c.modes;
  const double rho = c.density, V = lin_.V_, ch = c.chord;
  const double x_ea = c.x_ea * ch, x_ref = c.x_ref * ch;
  const Eigen::Vector3d ref(x_ref, 0.0, 0.0), Vinf(V, 0.0, 0.0);
  const Eigen::Vector3d omega(-u[kRollRate], u[kPitchRate], -u[kYawRate]);
  auto gamma = [&](int r, int j) -> double {  // ring strengths over the vertex grid rows
    if (j < 0 || j >= Ny) return 0.0;
    if (r < M) return gb[L.bound(r, j)];
    return gw[L.wake(r - M, j)];
  };
  auto vind = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int r = 0; r < M + Mw; ++r)
      for (int j = 0; j < Ny; ++j) {
        const double G = gamma(r, j);
        if (G != 0.0)
          v += G * ringVelocity(p, g.at(r, j), g.at(r, j + 1), g.at(r + 1, j + 1), g.at(r + 1, j));
      }
    return v;
  };
  // Loaded bound segments: spanwise (front edge of row r) and chordwise (rows r→r+1 at edge e).
  struct Seg {
    Eigen::Vector3d a, b;
    double G, xb, yb;  // strength, body position for the modal projection
  };
  std::vector<Seg> segs;
  for (int r = 0; r < M; ++r)
    for (int j = 0; j < Ny; ++j)
      segs.push_back({g.at(r, j), g.at(r, j + 1), gamma(r, j) - (r > 0 ? gamma(r - 1, j) : 0.0),
                      L.ring_front[r], L.y_mid[j]});
  for (int r = 0; r < M; ++r)
    for (int e = 0; e <= Ny; ++e)
      segs.push_back({g.at(r, e), g.at(r + 1, e), gamma(r, e - 1) - gamma(r, e),
                      0.5 * (L.ring_front[r] + std::min(L.ring_rear[r], ch)), L.y_edge[e]});
  Loads out;
  out.Q = Eigen::VectorXd::Zero(2 * nm);
  auto project = [&](const Eigen::Vector3d& F, const Eigen::Vector3d& P, double xb, double yb) {
    out.force += F;
    const Eigen::Vector3d r = P - ref;
    out.pitch += r.z() * F.x() - r.x() * F.z();
    out.roll += -P.y() * F.z();
    if (nm == 0 || yb == 0.0) return;
    const double fz = F.dot(g.zb), eta = std::abs(yb);
    const int off = yb > 0.0 ? 0 : nm;
    for (int m = 0; m < nm; ++m) out.Q[off + m] += fz * (st.bending(m, eta) - (xb - x_ea) * st.twist(m, eta));
  };
  const size_t ns = segs.size();
  std::vector<Eigen::Vector3d> F(ns), P(ns);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < static_cast<long>(ns); ++i) {
    const Seg& sg = segs[static_cast<size_t>(i)];
    P[static_cast<size_t>(i)] = 0.5 * (sg.a + sg.b);
    if (sg.G == 0.0) {
      F[static_cast<size_t>(i)].setZero();
      continue;
    }
    const Eigen::Vector3d& p = P[static_cast<size_t>(i)];
    const Eigen::Vector3d vrel = Vinf - omega.cross(p - ref) + vind(p);
    F[static_cast<size_t>(i)] = rho * sg.G * vrel.cross(sg.b - sg.a);
  }
  for (size_t i = 0; i < ns; ++i) project(F[i], P[i], segs[i].xb, segs[i].yb);
  // unsteady term ρ A^u Γ̇ n at the clipped-ring centroid
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < Ny; ++j) {
      const Eigen::Index k = L.bound(i, j);
      const double rear = std::min(L.ring_rear[i], ch);
      const double Au = (rear - L.ring_front[i]) * L.dy[j];
      const double xu = 0.5 * (L.ring_front[i] + rear);
      const Eigen::Vector3d Pc = 0.5 * (g.at(i, j) + g.at(i, j + 1)) +
                                 (xu - L.ring_front[i]) / (L.colloc_x[i] - L.ring_front[i]) *
                                     (g.colloc[static_cast<size_t>(k)] - 0.5 * (g.at(i, j) + g.at(i, j + 1)));
      project(rho * Au * gdot[k] * g.normal[static_cast<size_t>(k)], Pc, xu, L.y_mid[j]);
    }
  return out;
}

Eigen::VectorXd WingNonlinear::step(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& uk,
                                    const Eigen::Ref<const Eigen::VectorXd>& uk1) const {
  const WingStateLayout& Ly = lin_.lay_;
  if (x.size() != Ly.nx || uk.size() != 6 || uk1.size() != 6)
    throw InputError("WingNonlinear::step: x has " + std::to_string(x.size()) +
                     " entries (n_x = " + std::to_string(Ly.nx) + "), inputs need 6");
  const UvlmLattice& L = lin_.lat_;
  const double dt = lin_.dt_;
  const Eigen::Index nq = Ly.nq, K = Ly.K, Kw = Ly.Kw, Ny = L.Ny;
  const auto q = x.segment(Ly.q, nq), v = x.segment(Ly.v, nq), a = x.segment(Ly.a, nq);
  const auto gw = x.segment(Ly.wake, Kw), gb = x.segment(Ly.bound, K);
  Eigen::VectorXd gwn(Kw);
  gwn.head(Ny) = gb.tail(Ny);
  gwn.tail(Kw - Ny) = gw.head(Kw - Ny);
  const Eigen::VectorXd qs = q + dt * v + 0.25 * dt * dt * a;
  const Eigen::VectorXd vs = v + 0.5 * dt * a;
  const Geometry g =
      geometry(qs, vs, uk1, (uk1[kMorphSym] - uk[kMorphSym]) / dt, (uk1[kMorphAsym] - uk[kMorphAsym]) / dt);
  // AIC with the current normals: A_b (K × K), A_w Γ_w (K)
  Eigen::MatrixXd Ab(K, K);
  Eigen::VectorXd rhs(K);
  const int M = L.M, Mw = L.Mw;
#pragma omp parallel for schedule(static)
  for (Eigen::Index k = 0; k < K; ++k) {
    const Eigen::Vector3d& p = g.colloc[static_cast<size_t>(k)];
    const Eigen::Vector3d& n = g.normal[static_cast<size_t>(k)];
    for (int r = 0; r < M; ++r)
      for (int j = 0; j < Ny; ++j)
        Ab(k, L.bound(r, static_cast<int>(j))) =
            n.dot(ringVelocity(p, g.at(r, j), g.at(r, j + 1), g.at(r + 1, j + 1), g.at(r + 1, j)));
    double sw = 0.0;
    for (int l = 0; l < Mw; ++l)
      for (int j = 0; j < Ny; ++j) {
        const double G = gwn[L.wake(l, j)];
        if (G != 0.0)
          sw += G * n.dot(ringVelocity(p, g.at(M + l, j), g.at(M + l, j + 1), g.at(M + l + 1, j + 1),
                                       g.at(M + l + 1, j)));
      }
    rhs[k] = -sw - g.w[k];
  }
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(Ab);
  const Eigen::VectorXd gstar = lu.solve(rhs);
  Eigen::VectorXd an = Eigen::VectorXd::Zero(nq);
  if (nq > 0) {
    const Eigen::MatrixXd Ga = -lu.solve(0.25 * dt * dt * lin_.Wq_ + 0.5 * dt * lin_.Wv_);
    const Loads ld = loads(g, gstar, gwn, uk1, (gstar - gb) / dt);
    const Eigen::VectorXd& om = lin_.omega_;
    Eigen::MatrixXd Ms = Eigen::MatrixXd::Identity(nq, nq);
    Ms.diagonal() += dt * lin_.cfg_.damping_ratio * om + 0.25 * dt * dt * om.cwiseAbs2();
    Ms -= (lin_.QG_ + lin_.Qd_) * Ga;
    const Eigen::VectorXd b =
        -(2.0 * lin_.cfg_.damping_ratio) * om.cwiseProduct(vs) - om.cwiseAbs2().cwiseProduct(qs) + ld.Q;
    an = Ms.partialPivLu().solve(b);
    Eigen::VectorXd xn(Ly.nx);
    xn.segment(Ly.bound, K) = gstar + Ga * an;
    xn.segment(Ly.q, nq) = qs + 0.25 * dt * dt * an;
    xn.segment(Ly.v, nq) = vs + 0.5 * dt * an;
    xn.segment(Ly.a, nq) = an;
    xn.segment(Ly.wake, Kw) = gwn;
    xn.segment(Ly.sigma, 3) = lin_.S_ * gb;
    return xn;
  }
  Eigen::VectorXd xn(Ly.nx);
  xn.segment(Ly.bound, K) = gstar;
  xn.segment(Ly.wake, Kw) = gwn;
  xn.segment(Ly.sigma, 3) = lin_.S_ * gb;
  return xn;
}

Eigen::VectorXd WingNonlinear::output(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& uk) const {
  const WingStateLayout& Ly = lin_.lay_;
  const WingConfig& c = lin_.cfg_;
  const Eigen::Index nq = Ly.nq, K = Ly.K;
  const Geometry g = geometry(x.segment(Ly.q, nq), x.segment(Ly.v, nq), uk, 0.0, 0.0);
  // Γ̇_k is not in the state; the unsteady load uses the σ memory as in the linear plant.
  const Eigen::VectorXd gb = x.segment(Ly.bound, K);
  const Loads ld = loads(g, gb, x.segment(Ly.wake, Ly.Kw), uk, Eigen::VectorXd::Zero(K));
  const Eigen::Vector3d su = (lin_.S_ * gb - x.segment(Ly.sigma, 3)) / lin_.dt_;  // lift, pitch-arm, roll-arm
  const double qinf = lin_.dynamicPressure(), S = 2.0 * c.semi_span * c.chord, bw = 2.0 * c.semi_span;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(WingPlant::kNumOutputs);
  if (nq > 0) {  // a rigid wing has no deflection (and row() of its empty C_q offsets a null pointer)
    y.head(1) = lin_.Cq_.row(kEta1) * x.segment(Ly.q, nq);
    y[kTipDeflection] = lin_.Cq_.row(kTipDeflection).dot(x.segment(Ly.q, nq));
  }
  y[kLift] = (ld.force.z() + su[0] * g.zb.z()) / (qinf * S);
  y[kDrag] = (ld.force.x() + su[0] * g.zb.x()) / (qinf * S);
  y[kPitchMoment] = (ld.pitch - su[1] * g.zb.z()) / (qinf * S * c.chord);
  y[kRollMoment] = (ld.roll - su[2]) / (qinf * S * bw);
  return y;
}

Eigen::VectorXd WingNonlinear::steadyState(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  const WingStateLayout& Ly = lin_.lay_;
  const UvlmLattice& L = lin_.lat_;
  const Eigen::Index nq = Ly.nq, K = Ly.K, Ny = L.Ny;
  const int M = L.M, Mw = L.Mw;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(Ly.nx);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nq);
  for (int it = 0; it < 100; ++it) {
    const Eigen::VectorXd q = x.segment(Ly.q, nq);
    const Geometry g = geometry(q, zero, u, 0.0, 0.0);
    Eigen::MatrixXd A(K, K);
#pragma omp parallel for schedule(static)
    for (Eigen::Index k = 0; k < K; ++k) {
      const Eigen::Vector3d& p = g.colloc[static_cast<size_t>(k)];
      const Eigen::Vector3d& n = g.normal[static_cast<size_t>(k)];
      for (int r = 0; r < M; ++r)
        for (int j = 0; j < Ny; ++j)
          A(k, L.bound(r, j)) =
              n.dot(ringVelocity(p, g.at(r, j), g.at(r, j + 1), g.at(r + 1, j + 1), g.at(r + 1, j)));
      for (int j = 0; j < Ny; ++j) {  // steady wake folded onto the TE ring (docs/plant.md §2.6)
        double sw = 0.0;
        for (int l = 0; l < Mw; ++l)
          sw += n.dot(ringVelocity(p, g.at(M + l, j), g.at(M + l, j + 1), g.at(M + l + 1, j + 1),
                                   g.at(M + l + 1, j)));
        A(k, L.bound(M - 1, j)) += sw;
      }
    }
    const Eigen::VectorXd gb = A.partialPivLu().solve(-g.w);
    x.segment(Ly.bound, K) = gb;
    for (int l = 0; l < Mw; ++l) x.segment(Ly.wake + l * Ny, Ny) = gb.tail(Ny);
    x.segment(Ly.sigma, 3) = lin_.S_ * gb;
    if (nq == 0) return x;
    const Loads ld = loads(g, gb, x.segment(Ly.wake, Ly.Kw), u, Eigen::VectorXd::Zero(K));
    const Eigen::VectorXd qn = ld.Q.cwiseQuotient(lin_.omega_.cwiseAbs2());
    const double dq = (qn - q).norm();
    x.segment(Ly.q, nq) = qn;
    if (dq <= 1e-12 * (1.0 + qn.norm())) return x;
  }
  throw NumericalError("WingNonlinear::steadyState: static fixed point did not converge at V = " +
                       std::to_string(lin_.speed()) + " m/s (beyond static divergence?)");
}

Trajectory WingNonlinear::simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                                   const Eigen::Ref<const Eigen::VectorXd>& x0) const {
  if (U.rows() != 6 || U.cols() < 1) throw InputError("WingNonlinear::simulate: inputs must be 6 x (T+1)");
  Trajectory t;
  const Eigen::Index n = U.cols();
  t.u = U;
  t.x.resize(nx(), n);
  t.y.resize(WingPlant::kNumOutputs, n);
  if (x0.size() == 0)
    t.x.col(0).setZero();
  else
    t.x.col(0) = x0;
  for (Eigen::Index k = 0; k < n; ++k) {
    t.y.col(k) = output(t.x.col(k), U.col(k));
    if (k + 1 < n) t.x.col(k + 1) = step(t.x.col(k), U.col(k), U.col(k + 1));
  }
  return t;
}

}  // namespace snaprom
