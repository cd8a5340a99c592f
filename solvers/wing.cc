#include "solvers/wing.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// y += α A x by column axpys: coefficient-wise Eigen expressions only, so no BLAS gemv call (whose
// thread start-up dominates the small per-step products on a loaded machine). Serial on purpose:
// the per-step products are memory-bound, and on the shared 2-core machine an OpenMP split of
// A_w Γ_w measured 4–7× slower than one thread (bench/plant_bench.cc). Zero entries of x (an
// empty wake) are skipped.
void addMatVec(const Eigen::MatrixXd& A, const Eigen::Ref<const Eigen::VectorXd>& x,
               Eigen::Ref<Eigen::VectorXd> y, double alpha = 1.0) {
  const Eigen::Index n = A.cols();
  if (A.rows() == 0) return;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double xj = alpha * x[j];
    if (xj != 0.0) y += xj * A.col(j);
  }
}

// y += α Aᵀ x by column dot products (serial, no BLAS call, for the reasons of addMatVec).
void addMatTVec(const Eigen::MatrixXd& A, const Eigen::Ref<const Eigen::VectorXd>& x,
                Eigen::Ref<Eigen::VectorXd> y, double alpha = 1.0) {
  if (A.rows() == 0) return;
  for (Eigen::Index j = 0; j < A.cols(); ++j) y[j] += alpha * A.col(j).dot(x);
}

double sgn(double y) {
  return y > 0.0 ? 1.0 : (y < 0.0 ? -1.0 : 0.0);
}

// D_chᵀ applied to a panel-weight column block: (D_chᵀ Y)(i,j) = Y(i,j) − Y(i+1,j), with
// γ = D_ch Γ, γ_{i,j} = Γ_{i,j} − Γ_{i−1,j} (PLANT.md §2.4).
Eigen::MatrixXd chordDiffTransposed(const Eigen::MatrixXd& Y, int M, int Ny) {
  Eigen::MatrixXd Z = Y;
  for (int i = 0; i + 1 < M; ++i)
    for (int j = 0; j < Ny; ++j) Z.row(i * Ny + j) -= Y.row((i + 1) * Ny + j);
  return Z;
}
}  // namespace

WingPlant::WingPlant(const WingConfig& cfg, double speed) : cfg_(cfg), V_(speed) {
  cfg_.validate();
  dt_ = cfg_.sampleTime(speed);
  assemble();
}

std::vector<std::string> WingPlant::inputNames() {
  return {"alpha", "p", "q", "r", "F_s", "F_as"};
}
std::vector<std::string> WingPlant::outputNames() {
  return {"eta1", "CL", "Cm", "CD", "Cl", "tip"};
}

std::vector<std::string> WingPlant::stateNames() const {
  std::vector<std::string> n;
  n.reserve(static_cast<size_t>(lay_.nx));
  const int nm = cfg_.modes;
  for (const char* b : {"q", "v", "a"})
    for (int side = 0; side < 2; ++side)
      for (int m = 0; m < nm; ++m) n.push_back(std::string(b) + (side ? "_L" : "_R") + std::to_string(m + 1));
  for (int l = 0; l < lat_.Mw; ++l)
    for (int j = 0; j < lat_.Ny; ++j) n.push_back("gw_" + std::to_string(l) + "_" + std::to_string(j));
  for (int i = 0; i < lat_.M; ++i)
    for (int j = 0; j < lat_.Ny; ++j) n.push_back("gb_" + std::to_string(i) + "_" + std::to_string(j));
  for (const char* s : {"sigma_L", "sigma_m", "sigma_l"}) n.push_back(s);
  return n;
}

void WingPlant::assemble() {
  const double rho = cfg_.density, V = V_, dt = dt_, c = cfg_.chord, s = cfg_.semi_span;
  const double alpha0 = cfg_.alpha0_deg * kDeg;
  {
    ScopedTimer t(timings_, "lattice");
    lat_ = buildLattice(cfg_, V, dt);
  }
  {
    ScopedTimer t(timings_, "structure");
    str_ = buildModalStructure(cfg_);
  }
  ScopedTimer t(timings_, "operators");
  const int M = lat_.M, Ny = lat_.Ny, nm = cfg_.modes;
  const Eigen::Index K = lat_.K, nq = 2 * nm;
  lay_.nq = nq;
  lay_.K = K;
  lay_.Kw = lat_.Kw;
  lay_.q = 0;
  lay_.v = nq;
  lay_.a = 2 * nq;
  lay_.wake = 3 * nq;
  lay_.bound = lay_.wake + lat_.Kw;
  lay_.sigma = lay_.bound + K;
  lay_.nx = lay_.sigma + 3;

  omega_.resize(nq);
  omega_ << str_.omega, str_.omega;

  // Panel geometry (PLANT.md §2.1, §2.4).
  const double x_ea = cfg_.x_ea * c, x_ref = cfg_.x_ref * c;
  Eigen::VectorXd xc(K), yc(K), xbv(K), xu(K), Au(K), dyk(K);
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < Ny; ++j) {
      const Eigen::Index k = lat_.bound(i, j);
      xc[k] = lat_.colloc_x[i];
      yc[k] = lat_.y_mid[j];
      dyk[k] = lat_.dy[j];
      xbv[k] = lat_.ring_front[i];
      const double rear = std::min(lat_.ring_rear[i], c);
      xu[k] = 0.5 * (lat_.ring_front[i] + rear);
      Au[k] = (rear - lat_.ring_front[i]) * lat_.dy[j];
    }

  // Modal displacement Φ_m(x, y) = h_m(|y|) − (x − x_ea) θ_m(|y|) on the mode's half (§2.2).
  Eigen::MatrixXd Phic = Eigen::MatrixXd::Zero(K, nq), Phibv = Phic, Phiu = Phic, Thc = Phic;
  for (Eigen::Index k = 0; k < K; ++k) {
    const double eta = std::abs(yc[k]);
    const Eigen::Index off = yc[k] > 0.0 ? 0 : nm;
    for (int m = 0; m < nm; ++m) {
      const double h = str_.bending(m, eta), th = str_.twist(m, eta);
      Phic(k, off + m) = h - (xc[k] - x_ea) * th;
      Phibv(k, off + m) = h - (xbv[k] - x_ea) * th;
      Phiu(k, off + m) = h - (xu[k] - x_ea) * th;
      Thc(k, off + m) = th;
    }
  }

  // Upwash operators (PLANT.md §2.3).
  Wq_ = V * Thc;
  Wv_ = -Phic;
  Wu_.setZero(K, kNumInputs);
  Wud_.setZero(K, kNumInputs);
  const double xh = cfg_.hinge;
  for (Eigen::Index k = 0; k < K; ++k) {
    const double xi = xc[k] / c, ay = std::abs(yc[k]);
    const double chi = (ay >= cfg_.morph_inner * s && ay <= cfg_.morph_outer * s) ? 1.0 : 0.0;
    const double g = xi > xh ? (xi - xh) * (xi - xh) / (1.0 - xh) : 0.0;
    const double gp = xi > xh ? 2.0 * (xi - xh) / (1.0 - xh) : 0.0;
    Wu_(k, kAlpha) = V;
    Wu_(k, kRollRate) = yc[k];
    Wu_(k, kPitchRate) = xc[k] - x_ref;
    Wu_(k, kYawRate) = -alpha0 * yc[k];
    Wu_(k, kMorphSym) = V * gp * chi;
    Wu_(k, kMorphAsym) = V * gp * chi * sgn(yc[k]);
    Wud_(k, kMorphSym) = c * g * chi;
    Wud_(k, kMorphAsym) = c * g * chi * sgn(yc[k]);
  }

  // Trim (PLANT.md §2.6).
  const Eigen::MatrixXd Afold = foldedAic(lat_);
  Eigen::PartialPivLU<Eigen::MatrixXd> luFold(Afold);
  trim_.gamma0 = luFold.solve(Eigen::VectorXd::Constant(K, -V * alpha0));
  trim_.gamma0_te = trim_.gamma0.segment((M - 1) * static_cast<Eigen::Index>(Ny), Ny);
  Eigen::VectorXd gam0 = trim_.gamma0;  // γ0 = D_ch Γ0
  for (int i = M - 1; i >= 1; --i) gam0.segment(i * Ny, Ny) -= trim_.gamma0.segment((i - 1) * Ny, Ny);
  const double qinf = dynamicPressure(), Sref = 2.0 * s * c, bw = 2.0 * s;
  trim_.CL = rho * V * lat_.dy.dot(trim_.gamma0_te) / (qinf * Sref);
  trim_.CLalpha_rigid = alpha0 != 0.0 ? trim_.CL / alpha0 : 0.0;

  // Trefftz-plane induced drag D = Γ_TEᵀ T Γ_TE (PLANT.md §2.6).
  Eigen::MatrixXd WT = Eigen::MatrixXd::Zero(Ny, Ny);
  for (int j = 0; j < Ny; ++j)
    for (int jj = 0; jj < Ny; ++jj)
      WT(j, jj) = -1.0 / (2.0 * kPi * (lat_.y_mid[j] - lat_.y_edge[jj])) +
                  1.0 / (2.0 * kPi * (lat_.y_mid[j] - lat_.y_edge[jj + 1]));
  const Eigen::MatrixXd T = -(rho / 2.0) * lat_.dy.asDiagonal() * WT;
  const Eigen::MatrixXd Tsym = 0.5 * (T + T.transpose());
  trim_.CDi = trim_.gamma0_te.dot(T * trim_.gamma0_te) / (qinf * Sref);
  trim_.span_efficiency = trim_.CDi > 0.0 ? trim_.CL * trim_.CL / (kPi * (bw * bw / Sref) * trim_.CDi) : 0.0;

  // Generalised forces (PLANT.md §2.4).
  const Eigen::VectorXd wqs = rho * V * dyk;  // f^qs per unit γ
  QG_ = chordDiffTransposed(wqs.asDiagonal() * Phibv, M, Ny).transpose();
  Qd_ = (Phiu.transpose() * (rho / dt * Au).asDiagonal());
  Qr_ = -Phibv.transpose() * (rho * yc.cwiseProduct(dyk).cwiseProduct(gam0));

  S_.resize(3, K);  // σ weights of f^u: lift, pitch (x^u − x_ref), roll (ȳ)
  S_.row(0) = (rho * Au).transpose();
  S_.row(1) = (rho * Au.cwiseProduct(xu.array().matrix() - Eigen::VectorXd::Constant(K, x_ref))).transpose();
  S_.row(2) = (rho * Au.cwiseProduct(yc)).transpose();

  luAb_.compute(lat_.Ab);
  {  // A_b⁻¹ with one refinement step, applied per step by addMatVec (PLANT.md §2.5 step 3)
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(K, K);
    AbInv_ = luAb_.solve(I);
    AbInv_ += luAb_.solve(I - lat_.Ab * AbInv_);
  }
  Ga_ = -luAb_.solve(0.25 * dt * dt * Wq_ + 0.5 * dt * Wv_);
  if (nq > 0) {
    Eigen::MatrixXd Ms = Eigen::MatrixXd::Identity(nq, nq);
    Ms.diagonal() += dt * cfg_.damping_ratio * omega_ + 0.25 * dt * dt * omega_.cwiseAbs2();
    Ms -= (QG_ + Qd_) * Ga_;
    luStruct_.compute(Ms);
    MsInv_ = luStruct_.inverse();
  }

  // Output rows (PLANT.md §2.6), y = Cq q + Cg Γ_b + Cs σ + D u.
  Cq_ = Eigen::MatrixXd::Zero(kNumOutputs, nq);
  Cg_ = Eigen::MatrixXd::Zero(kNumOutputs, K);
  Cs_ = Eigen::MatrixXd::Zero(kNumOutputs, 3);
  D_ = Eigen::MatrixXd::Zero(kNumOutputs, kNumInputs);
  if (nm > 0) {
    Cq_(kEta1, 0) = 0.5;
    Cq_(kEta1, nm) = 0.5;
    for (int m = 0; m < nm; ++m) {
      const double ht = str_.bending(m, s);
      Cq_(kTipDeflection, m) = 0.5 * ht;
      Cq_(kTipDeflection, nm + m) = 0.5 * ht;
    }
  }
  const double nL = 1.0 / (qinf * Sref), nM = nL / c, nl = nL / bw;
  Eigen::MatrixXd Wout(K, 3);  // γ weights of the quasi-steady load: lift, −moment arm, −ȳ
  Wout.col(0) = wqs;
  Wout.col(1) = -wqs.cwiseProduct(xbv - Eigen::VectorXd::Constant(K, x_ref));
  Wout.col(2) = -wqs.cwiseProduct(yc);
  const Eigen::MatrixXd CqsG = chordDiffTransposed(Wout, M, Ny).transpose();  // 3 × K on Γ_b
  Cg_.row(kLift) = nL * (CqsG.row(0) + S_.row(0) / dt);
  Cg_.row(kPitchMoment) = nM * (CqsG.row(1) - S_.row(1) / dt);
  Cg_.row(kRollMoment) = nl * (CqsG.row(2) - S_.row(2) / dt);
  const Eigen::VectorXd cd = 2.0 * nL * (Tsym * trim_.gamma0_te);
  Cg_.row(kDrag).segment((M - 1) * static_cast<Eigen::Index>(Ny), Ny) = cd.transpose();
  Cs_(kLift, 0) = -nL / dt;
  Cs_(kPitchMoment, 1) = nM / dt;
  Cs_(kRollMoment, 2) = nl / dt;
  // Yaw-rate term −ρ r ȳ Δy γ0 of f^qs: D ≠ 0 only in column r.
  const Eigen::VectorXd fr = -rho * yc.cwiseProduct(dyk).cwiseProduct(gam0);
  D_(kLift, kYawRate) = nL * fr.sum();
  D_(kPitchMoment, kYawRate) = -nM * fr.dot(xbv - Eigen::VectorXd::Constant(K, x_ref));
  D_(kRollMoment, kYawRate) = -nl * fr.dot(yc);
}

void WingPlant::step(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& uk,
                     const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> xn) const {
  const WingStateLayout& L = lay_;
  if (x.size() != L.nx || xn.size() != L.nx || uk.size() != kNumInputs || uk1.size() != kNumInputs)
    throw InputError("WingPlant::step: x has " + std::to_string(x.size()) +
                     " entries (n_x = " + std::to_string(L.nx) + "), u has " + std::to_string(uk.size()) +
                     "/" + std::to_string(uk1.size()) + " (n_u = 6)");
  const double dt = dt_;
  const Eigen::Index nq = L.nq, K = L.K, Kw = L.Kw, Ny = lat_.Ny;
  const auto q = x.segment(L.q, nq), v = x.segment(L.v, nq), a = x.segment(L.a, nq);
  const auto gw = x.segment(L.wake, Kw), gb = x.segment(L.bound, K);
  // 1. wake shift (Kutta: first row takes the TE bound row)
  Eigen::VectorXd gwn(Kw);
  gwn.head(Ny) = gb.tail(Ny);
  gwn.tail(Kw - Ny) = gw.head(Kw - Ny);
  // 2. Newmark predictor
  const Eigen::VectorXd qs = q + dt * v + 0.25 * dt * dt * a;
  const Eigen::VectorXd vs = v + 0.5 * dt * a;
  // 3. predicted bound circulation
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(K);
  addMatVec(lat_.Aw, gwn, rhs, -1.0);
  addMatVec(Wq_, qs, rhs, -1.0);
  addMatVec(Wv_, vs, rhs, -1.0);
  addMatVec(Wu_, uk1, rhs, -1.0);
  addMatVec(Wud_, (uk1 - uk) / dt, rhs, -1.0);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(K);
  addMatVec(AbInv_, rhs, g);
  Eigen::VectorXd an(nq);
  if (nq > 0) {
    // 4. n_q × n_q Newmark system
    Eigen::VectorXd b =
        -(2.0 * cfg_.damping_ratio) * omega_.cwiseProduct(vs) - omega_.cwiseAbs2().cwiseProduct(qs);
    addMatVec(QG_, g, b);
    addMatVec(Qd_, g - gb, b);
    b += Qr_ * uk1[kYawRate];
    an.setZero();
    addMatVec(MsInv_, b, an);
  }
  // 5. correct
  Eigen::VectorXd sig = Eigen::VectorXd::Zero(3);
  addMatVec(S_, gb, sig);
  xn.segment(L.bound, K) = g;
  addMatVec(Ga_, an, xn.segment(L.bound, K));
  xn.segment(L.q, nq) = qs + 0.25 * dt * dt * an;
  xn.segment(L.v, nq) = vs + 0.5 * dt * an;
  xn.segment(L.a, nq) = an;
  xn.segment(L.wake, Kw) = gwn;
  xn.segment(L.sigma, 3) = sig;
}

Eigen::VectorXd WingPlant::step(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& uk,
                                const Eigen::Ref<const Eigen::VectorXd>& uk1) const {
  Eigen::VectorXd xn(lay_.nx);
  step(x, uk, uk1, xn);
  return xn;
}

Eigen::VectorXd WingPlant::applyA(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(kNumInputs);
  return step(x, z, z);
}

void WingPlant::adjointStep(const Eigen::Ref<const Eigen::VectorXd>& p, Eigen::Ref<Eigen::VectorXd> out,
                            Eigen::VectorXd* bt, Eigen::VectorXd* rt) const {
  const WingStateLayout& L = lay_;
  if (p.size() != L.nx || out.size() != L.nx)
    throw InputError("WingPlant::adjointStep: p has " + std::to_string(p.size()) + " entries, out " +
                     std::to_string(out.size()) + " (n_x = " + std::to_string(L.nx) + ")");
  const double dt = dt_;
  const Eigen::Index nq = L.nq, K = L.K, Kw = L.Kw, Ny = lat_.Ny;
  // Adjoints of the step's intermediates, in reverse order of step() (suffix _b = adjoint).
  // 5. x_{k+1} = [q* + ¼dt² a, v* + ½dt a, a, Γ_w,k+1, g + G_a a, S Γ_b,k]
  Eigen::VectorXd qs_b = p.segment(L.q, nq), vs_b = p.segment(L.v, nq);
  Eigen::VectorXd an_b = p.segment(L.a, nq) + 0.25 * dt * dt * qs_b + 0.5 * dt * vs_b;
  const Eigen::VectorXd g_b0 = p.segment(L.bound, K);
  Eigen::VectorXd gwn_b = p.segment(L.wake, Kw);
  Eigen::VectorXd gb_b = Eigen::VectorXd::Zero(K);
  addMatTVec(S_, p.segment(L.sigma, 3), gb_b);
  addMatTVec(Ga_, g_b0, an_b);
  Eigen::VectorXd g_b = g_b0;
  // 4. a_{k+1} = M_s⁻¹ b, b = −2ZΩ v* − Ω² q* + Q_Γ g + Q_d (g − Γ_b,k) + Q_r r_{k+1}
  Eigen::VectorXd b_b = Eigen::VectorXd::Zero(nq);
  if (nq > 0) {
    addMatTVec(MsInv_, an_b, b_b);
    vs_b -= (2.0 * cfg_.damping_ratio) * omega_.cwiseProduct(b_b);
    qs_b -= omega_.cwiseAbs2().cwiseProduct(b_b);
    addMatTVec(QG_, b_b, g_b);
    addMatTVec(Qd_, b_b, g_b);
    addMatTVec(Qd_, b_b, gb_b, -1.0);
  }
  // 3. g = A_b⁻¹ rhs, rhs = −A_w Γ_w,k+1 − W_q q* − W_v v* − W_u u_{k+1} − W_ud (u_{k+1} − u_k)/dt
  Eigen::VectorXd rhs_b = Eigen::VectorXd::Zero(K);
  addMatTVec(AbInv_, g_b, rhs_b);
  addMatTVec(lat_.Aw, rhs_b, gwn_b, -1.0);
  addMatTVec(Wq_, rhs_b, qs_b, -1.0);
  addMatTVec(Wv_, rhs_b, vs_b, -1.0);
  if (bt) {
    bt->setZero(kNumInputs);
    addMatTVec(Wud_, rhs_b, *bt, 1.0 / dt);
  }
  if (rt) {
    rt->setZero(kNumInputs);
    addMatTVec(Wu_, rhs_b, *rt, -1.0);
    addMatTVec(Wud_, rhs_b, *rt, -1.0 / dt);
    if (nq > 0) (*rt)[kYawRate] += Qr_.dot(b_b);
  }
  // 2. q* = q + dt v + ¼dt² a, v* = v + ½dt a;  1. Γ_w,k+1 = [Γ_b,TE; Γ_w head]
  gb_b.tail(Ny) += gwn_b.head(Ny);
  out.segment(L.q, nq) = qs_b;
  out.segment(L.v, nq) = dt * qs_b + vs_b;
  out.segment(L.a, nq) = 0.25 * dt * dt * qs_b + 0.5 * dt * vs_b;
  out.segment(L.wake, Kw - Ny) = gwn_b.tail(Kw - Ny);
  out.segment(L.wake + Kw - Ny, Ny).setZero();
  out.segment(L.bound, K) = gb_b;
  out.segment(L.sigma, 3).setZero();
}

Eigen::VectorXd WingPlant::applyAdjoint(const Eigen::Ref<const Eigen::VectorXd>& p) const {
  Eigen::VectorXd out(lay_.nx);
  adjointStep(p, out);
  return out;
}

Eigen::VectorXd WingPlant::output(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& uk,
                                  const Eigen::Ref<const Eigen::VectorXd>& /*uk1: P = 0*/) const {
  if (x.size() != lay_.nx || uk.size() != kNumInputs)
    throw InputError("WingPlant::output: x has " + std::to_string(x.size()) + " entries (n_x = " +
                     std::to_string(lay_.nx) + "), u has " + std::to_string(uk.size()) + " (n_u = 6)");
  Eigen::VectorXd y = Eigen::VectorXd::Zero(kNumOutputs);
  addMatVec(Cg_, x.segment(lay_.bound, lay_.K), y);
  addMatVec(Cs_, x.segment(lay_.sigma, 3), y);
  addMatVec(Cq_, x.segment(lay_.q, lay_.nq), y);
  addMatVec(D_, uk, y);
  return y;
}

Trajectory WingPlant::simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                               const Eigen::Ref<const Eigen::VectorXd>& x0, bool store_states) const {
  if (U.rows() != kNumInputs || U.cols() < 1)
    throw InputError("WingPlant::simulate: inputs are " + std::to_string(U.rows()) + " x " +
                     std::to_string(U.cols()) + ", expected 6 x (T+1) with T+1 >= 1");
  if (x0.size() != 0 && x0.size() != lay_.nx)
    throw InputError("WingPlant::simulate: x0 has " + std::to_string(x0.size()) +
                     " entries, expected n_x = " + std::to_string(lay_.nx));
  Trajectory tr;
  const Eigen::Index n = U.cols();
  tr.u = U;
  tr.y.resize(kNumOutputs, n);
  Eigen::VectorXd x = x0.size() == 0 ? Eigen::VectorXd::Zero(lay_.nx) : Eigen::VectorXd(x0);
  Eigen::VectorXd xn(lay_.nx);
  if (store_states) tr.x.resize(lay_.nx, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    if (store_states) tr.x.col(k) = x;
    const Eigen::Index k1 = std::min(k + 1, n - 1);
    tr.y.col(k) = output(x, U.col(k), U.col(k1));
    if (k + 1 < n) {
      step(x, U.col(k), U.col(k + 1), xn);
      x.swap(xn);
    }
  }
  return tr;
}

Eigen::VectorXd WingPlant::steadyState(const Eigen::Ref<const Eigen::VectorXd>& u0) const {
  if (u0.size() != kNumInputs)
    throw InputError("WingPlant::steadyState: u0 has " + std::to_string(u0.size()) + " entries, expected 6");
  const Eigen::Index K = lay_.K, nq = lay_.nq, M = lat_.M, Ny = lat_.Ny;
  // [A_fold  W_q ; −Q_Γ  Ω²] [Γ_b; q] = [−W_u u0; Q_r r0]  (Γ_w rows = Γ_TE, v = a = 0)
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(K + nq, K + nq);
  Z.topLeftCorner(K, K) = foldedAic(lat_);
  Z.topRightCorner(K, nq) = Wq_;
  Z.bottomLeftCorner(nq, K) = -QG_;
  Z.bottomRightCorner(nq, nq) = omega_.cwiseAbs2().asDiagonal();
  Eigen::VectorXd rhs(K + nq);
  rhs.head(K) = -Wu_ * u0;
  rhs.tail(nq) = Qr_ * u0[kYawRate];
  const Eigen::VectorXd sol = Z.partialPivLu().solve(rhs);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(lay_.nx);
  x.segment(lay_.q, nq) = sol.tail(nq);
  x.segment(lay_.bound, K) = sol.head(K);
  for (int l = 0; l < lat_.Mw; ++l) x.segment(lay_.wake + l * Ny, Ny) = sol.segment((M - 1) * Ny, Ny);
  x.segment(lay_.sigma, 3) = S_ * sol.head(K);
  return x;
}

Eigen::MatrixXd WingPlant::staticGain() const {
  Eigen::MatrixXd G(kNumOutputs, kNumInputs);
  for (int i = 0; i < kNumInputs; ++i) {
    const Eigen::VectorXd u = Eigen::VectorXd::Unit(kNumInputs, i);
    G.col(i) = output(steadyState(u), u, u);
  }
  return G;
}

Eigen::MatrixXd WingPlant::outputMatrix() const {
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(kNumOutputs, lay_.nx);
  C.middleCols(lay_.q, lay_.nq) = Cq_;
  C.middleCols(lay_.bound, lay_.K) = Cg_;
  C.middleCols(lay_.sigma, 3) = Cs_;
  return C;
}

WingPlant::Descriptor WingPlant::descriptor(Eigen::Index max_states) const {
  const WingStateLayout& L = lay_;
  if (L.nx > max_states)
    throw InputError("WingPlant: n_x = " + std::to_string(L.nx) +
                     " exceeds the dense-operator limit max_states = " + std::to_string(max_states) +
                     "; use step()/applyA() instead");
  const double dt = dt_;
  const Eigen::Index n = L.nx, nq = L.nq, K = L.K, Kw = L.Kw, Ny = lat_.Ny;
  Descriptor d;
  d.E = Eigen::MatrixXd::Zero(n, n);
  d.F = Eigen::MatrixXd::Zero(n, n);
  d.G = Eigen::MatrixXd::Zero(n, kNumInputs);
  d.H = Eigen::MatrixXd::Zero(n, kNumInputs);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nq, nq);
  // Newmark rows (PLANT.md §2.5)
  d.E.block(L.q, L.q, nq, nq) = I;
  d.E.block(L.q, L.a, nq, nq) = -0.25 * dt * dt * I;
  d.F.block(L.q, L.q, nq, nq) = I;
  d.F.block(L.q, L.v, nq, nq) = dt * I;
  d.F.block(L.q, L.a, nq, nq) = 0.25 * dt * dt * I;
  d.E.block(L.v, L.v, nq, nq) = I;
  d.E.block(L.v, L.a, nq, nq) = -0.5 * dt * I;
  d.F.block(L.v, L.v, nq, nq) = I;
  d.F.block(L.v, L.a, nq, nq) = 0.5 * dt * I;
  // modal equation rows
  d.E.block(L.a, L.q, nq, nq) = omega_.cwiseAbs2().asDiagonal();
  d.E.block(L.a, L.v, nq, nq) = (2.0 * cfg_.damping_ratio * omega_).asDiagonal();
  d.E.block(L.a, L.a, nq, nq) = I;
  d.E.block(L.a, L.bound, nq, K) = -(QG_ + Qd_);
  d.F.block(L.a, L.bound, nq, K) = -Qd_;
  d.H.block(L.a, kYawRate, nq, 1) = Qr_;
  // wake shift: Γ_w,k+1 = C_w Γ_w,k + C_b Γ_b,k
  d.E.block(L.wake, L.wake, Kw, Kw).setIdentity();
  d.F.block(L.wake, L.bound + K - Ny, Ny, Ny).setIdentity();
  d.F.block(L.wake + Ny, L.wake, Kw - Ny, Kw - Ny).setIdentity();
  // no penetration at k+1
  d.E.block(L.bound, L.bound, K, K) = lat_.Ab;
  d.E.block(L.bound, L.wake, K, Kw) = lat_.Aw;
  d.E.block(L.bound, L.q, K, nq) = Wq_;
  d.E.block(L.bound, L.v, K, nq) = Wv_;
  d.H.middleRows(L.bound, K) = -(Wu_ + Wud_ / dt);
  d.G.middleRows(L.bound, K) = Wud_ / dt;
  // unsteady-load memory σ_{k+1} = S Γ_b,k
  d.E.block(L.sigma, L.sigma, 3, 3).setIdentity();
  d.F.block(L.sigma, L.bound, 3, K) = S_;
  return d;
}

LinearModel WingPlant::explicitOperators(Eigen::Index max_states) const {
  const Descriptor d = descriptor(max_states);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(d.E);
  LinearModel m;
  // One step of iterative refinement (residual in double precision) per operator.
  auto solve = [&](const Eigen::MatrixXd& rhs) {
    Eigen::MatrixXd X = lu.solve(rhs);
    X += lu.solve(rhs - d.E * X);
    return X;
  };
  m.A = solve(d.F);
  m.B = solve(d.G);
  m.R = solve(d.H);
  m.C = outputMatrix();
  m.D = D_;
  m.P = Eigen::MatrixXd::Zero(kNumOutputs, kNumInputs);
  m.dt = dt_;
  return m;
}

LinearModel predictorRemoved(const LinearModel& m) {
  if (m.R.rows() != m.A.rows() || m.R.cols() != m.B.cols())
    throw InputError("predictorRemoved: R is " + std::to_string(m.R.rows()) + " x " +
                     std::to_string(m.R.cols()) + ", expected n_x x n_u");
  LinearModel h;
  h.A = m.A;
  h.B = m.A * m.R + m.B;
  h.R = Eigen::MatrixXd::Zero(m.R.rows(), m.R.cols());
  h.C = m.C;
  h.D = m.C * m.R + m.D;
  h.P = m.P.size() ? m.P : Eigen::MatrixXd::Zero(m.C.rows(), m.B.cols());
  h.dt = m.dt;
  return h;
}

}  // namespace snaprom
