#include "solvers/wing.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.h"

namespace snaprom {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// y[0..R) += Σ_j (α x_j) A[0..R, j] over the columns j of an R-row block (column stride m), with
// the R partial sums held in registers. Each entry is summed in column order j = 0, 1, … exactly as
// the column-axpy loop `y += (α x_j) A.col(j)` does, so the result is the same bit for bit.
template <int R>
inline void rowBlockAxpy(const double* A, Eigen::Index m, Eigen::Index n, const double* x, double* y,
                         double alpha) {
  double acc[R];
  for (int r = 0; r < R; ++r) acc[r] = y[r];
  for (Eigen::Index j = 0; j < n; ++j) {
    const double xj = alpha * x[j];
    if (xj == 0.0) continue;
    const double* a = A + j * m;
    for (int r = 0; r < R; ++r) acc[r] += xj * a[r];
  }
  for (int r = 0; r < R; ++r) y[r] = acc[r];
}

// Y += α A[:, j_begin..j_end) X[j_begin..j_end): column panels of ~128 KiB stream A in memory order
// (large A_w is bandwidth-bound); within a panel the row blocks of 32/8/1 keep their partial sums
// in registers (1.7× faster than column axpys at K = 64). Each entry is summed in column order
// whatever the blocking, so every column of Y gets exactly the arithmetic of one matrix-vector
// product: a batch of runs is bit-identical to one run at a time.
void addMatVecColumns(const Eigen::MatrixXd& A, const Eigen::Ref<const Eigen::MatrixXd>& X,
                      Eigen::Ref<Eigen::MatrixXd> Y, double alpha, Eigen::Index j_begin, Eigen::Index j_end) {
  const Eigen::Index m = A.rows(), nb = X.cols();
  const Eigen::Index panel = std::max<Eigen::Index>(8, 16384 / m);
  for (Eigen::Index j0 = j_begin; j0 < j_end; j0 += panel) {
    const Eigen::Index nj = std::min(panel, j_end - j0);
    const double* Ap = A.data() + j0 * m;
    Eigen::Index i0 = 0;
    auto blocks = [&](auto width) {
      constexpr int R = decltype(width)::value;
      for (; i0 + R <= m; i0 += R)
        for (Eigen::Index c = 0; c < nb; ++c)
          rowBlockAxpy<R>(Ap + i0, m, nj, X.col(c).data() + j0, Y.col(c).data() + i0, alpha);
    };
    blocks(std::integral_constant<int, 32>());
    blocks(std::integral_constant<int, 8>());
    blocks(std::integral_constant<int, 1>());
  }
}

// Products with fewer entries than this run serially: below it an OpenMP fork/join costs more than
// it saves (the REF wing's A_w is 64 × 480; on the loaded shared machine a split of that product
// measured 4–7× slower than one thread). Above it (the stress wings' A_w, 39–205 MB) the product is
// memory-bandwidth bound.
constexpr Eigen::Index kParallelEntries = Eigen::Index(1) << 21;  // 16 MiB of doubles
// Large products are summed in this many column slices, each into its own partial result, and the
// partials are added in slice order: a fixed association, so the result does not depend on how
// many threads share the slices (it differs from the serial column order only by round-off).
constexpr Eigen::Index kColumnSlices = 16;

bool parallelProduct(Eigen::Index entries) {
#ifdef _OPENMP
  return entries >= kParallelEntries && !omp_in_parallel() && omp_get_max_threads() > 1;
#else
  (void)entries;
  return false;
#endif
}

// Y += α A X. Plain loops only, so no BLAS gemm/gemv call (whose thread start-up dominates the small
// per-step products on a loaded machine). Zero entries of X (an empty wake) are skipped.
void addMatVec(const Eigen::MatrixXd& A, const Eigen::Ref<const Eigen::MatrixXd>& X,
               Eigen::Ref<Eigen::MatrixXd> Y, double alpha = 1.0) {
  const Eigen::Index m = A.rows(), n = A.cols();
  if (m == 0) return;
  if (A.size() < kParallelEntries) {
    addMatVecColumns(A, X, Y, alpha, 0, n);
    return;
  }
  std::vector<Eigen::MatrixXd> part(static_cast<std::size_t>(kColumnSlices));
  const Eigen::Index width = (n + kColumnSlices - 1) / kColumnSlices;
#pragma omp parallel for schedule(dynamic, 1) if (parallelProduct(A.size()))
  for (Eigen::Index s = 0; s < kColumnSlices; ++s) {
    Eigen::MatrixXd& P = part[static_cast<std::size_t>(s)];
    P.setZero(m, X.cols());
    addMatVecColumns(A, X, P, alpha, std::min(n, s * width), std::min(n, (s + 1) * width));
  }
  for (const auto& P : part) Y += P;
}

// a · x over m entries in a fixed order (8 interleaved partial sums, then a fixed reduction), so the
// value does not depend on the alignment of the data as Eigen's vectorised dot does.
inline double fixedOrderDot(const double* a, const double* x, Eigen::Index m) {
  double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  Eigen::Index i = 0;
  for (; i + 8 <= m; i += 8)
    for (int r = 0; r < 8; ++r) s[r] += a[i + r] * x[i + r];
  double t = ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
  for (; i < m; ++i) t += a[i] * x[i];
  return t;
}

// Y += α Aᵀ X by column dot products (no BLAS call, for the reasons of addMatVec). Each entry is one
// fixed-order dot product, so splitting the columns over threads (large A only) changes no bit.
void addMatTVec(const Eigen::MatrixXd& A, const Eigen::Ref<const Eigen::MatrixXd>& X,
                Eigen::Ref<Eigen::MatrixXd> Y, double alpha = 1.0) {
  const Eigen::Index m = A.rows(), n = A.cols(), nb = X.cols();
  if (m == 0) return;
#pragma omp parallel for schedule(dynamic, 256) if (parallelProduct(A.size()))
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index c = 0; c < nb; ++c)
      Y(j, c) += alpha * fixedOrderDot(A.data() + j * m, X.col(c).data(), m);
}

double sgn(double y) {
  return y > 0.0 ? 1.0 : (y < 0.0 ? -1.0 : 0.0);
}

// D_chᵀ applied to a panel-weight column block: (D_chᵀ Y)(i,j) = Y(i,j) − Y(i+1,j), with
// γ = D_ch Γ, γ_{i,j} = Γ_{i,j} − Γ_{i−1,j} (docs/plant.md §2.4).
Eigen::MatrixXd chordDiffTransposed(const Eigen::MatrixXd& Y, int M, int Ny) {
  Eigen::MatrixXd Z = Y;
  if (Y.cols() == 0) return Z;  // a rigid wing: row(k) of an empty matrix offsets a null pointer (UB)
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

  // Panel geometry (docs/plant.md §2.1, §2.4).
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

  // Upwash operators (docs/plant.md §2.3).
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

  // Trim (docs/plant.md §2.6).
  const Eigen::MatrixXd Afold = foldedAic(lat_);
  Eigen::PartialPivLU<Eigen::MatrixXd> luFold(Afold);
  trim_.gamma0 = luFold.solve(Eigen::VectorXd::Constant(K, -V * alpha0));
  trim_.gamma0_te = trim_.gamma0.segment((M - 1) * static_cast<Eigen::Index>(Ny), Ny);
  Eigen::VectorXd gam0 = trim_.gamma0;  // γ0 = D_ch Γ0
  for (int i = M - 1; i >= 1; --i) gam0.segment(i * Ny, Ny) -= trim_.gamma0.segment((i - 1) * Ny, Ny);
  const double qinf = dynamicPressure(), Sref = 2.0 * s * c, bw = 2.0 * s;
  trim_.CL = rho * V * lat_.dy.dot(trim_.gamma0_te) / (qinf * Sref);
  trim_.CLalpha_rigid = alpha0 != 0.0 ? trim_.CL / alpha0 : 0.0;

  // Trefftz-plane induced drag D = Γ_TEᵀ T Γ_TE (docs/plant.md §2.6).
  Eigen::MatrixXd WT = Eigen::MatrixXd::Zero(Ny, Ny);
  for (int j = 0; j < Ny; ++j)
    for (int jj = 0; jj < Ny; ++jj)
      WT(j, jj) = -1.0 / (2.0 * kPi * (lat_.y_mid[j] - lat_.y_edge[jj])) +
                  1.0 / (2.0 * kPi * (lat_.y_mid[j] - lat_.y_edge[jj + 1]));
  const Eigen::MatrixXd T = -(rho / 2.0) * lat_.dy.asDiagonal() * WT;
  const Eigen::MatrixXd Tsym = 0.5 * (T + T.transpose());
  trim_.CDi = trim_.gamma0_te.dot(T * trim_.gamma0_te) / (qinf * Sref);
  trim_.span_efficiency = trim_.CDi > 0.0 ? trim_.CL * trim_.CL / (kPi * (bw * bw / Sref) * trim_.CDi) : 0.0;

  // Generalised forces (docs/plant.md §2.4).
  const Eigen::VectorXd wqs = rho * V * dyk;  // f^qs per unit γ
  QG_ = chordDiffTransposed(wqs.asDiagonal() * Phibv, M, Ny).transpose();
  Qd_ = (Phiu.transpose() * (rho / dt * Au).asDiagonal());
  Qr_ = -Phibv.transpose() * (rho * yc.cwiseProduct(dyk).cwiseProduct(gam0));

  S_.resize(3, K);  // σ weights of f^u: lift, pitch (x^u − x_ref), roll (ȳ)
  S_.row(0) = (rho * Au).transpose();
  S_.row(1) = (rho * Au.cwiseProduct(xu.array().matrix() - Eigen::VectorXd::Constant(K, x_ref))).transpose();
  S_.row(2) = (rho * Au.cwiseProduct(yc)).transpose();

  luAb_.compute(lat_.Ab);
  {  // A_b⁻¹ with one refinement step, applied per step by addMatVec (docs/plant.md §2.5 step 3)
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(K, K);
    AbInv_ = luAb_.solve(I);
    AbInv_ += luAb_.solve(I - lat_.Ab * AbInv_);
  }
  // (A rigid wing has no columns here: Eigen's LU solve permutes rows of the empty right-hand side
  // through a null pointer, UB.)
  Ga_ = nq > 0 ? Eigen::MatrixXd(-luAb_.solve(0.25 * dt * dt * Wq_ + 0.5 * dt * Wv_)) : Eigen::MatrixXd(K, 0);
  if (nq > 0) {
    Eigen::MatrixXd Ms = Eigen::MatrixXd::Identity(nq, nq);
    Ms.diagonal() += dt * cfg_.damping_ratio * omega_ + 0.25 * dt * dt * omega_.cwiseAbs2();
    Ms -= (QG_ + Qd_) * Ga_;
    luStruct_.compute(Ms);
    MsInv_ = luStruct_.inverse();
  }

  // Output rows (docs/plant.md §2.6), y = Cq q + Cg Γ_b + Cs σ + D u.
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
  if (x.size() != lay_.nx || xn.size() != lay_.nx || uk.size() != kNumInputs || uk1.size() != kNumInputs)
    throw InputError("WingPlant::step: x has " + std::to_string(x.size()) +
                     " entries (n_x = " + std::to_string(lay_.nx) + "), u has " + std::to_string(uk.size()) +
                     "/" + std::to_string(uk1.size()) + " (n_u = 6)");
  stepBatch(x, uk, uk1, xn);
}

void WingPlant::stepBatch(const Eigen::Ref<const Eigen::MatrixXd>& X,
                          const Eigen::Ref<const Eigen::MatrixXd>& Uk,
                          const Eigen::Ref<const Eigen::MatrixXd>& Uk1,
                          Eigen::Ref<Eigen::MatrixXd> Xn) const {
  const WingStateLayout& L = lay_;
  const Eigen::Index nb = X.cols();
  if (X.rows() != L.nx || Xn.rows() != L.nx || Uk.rows() != kNumInputs || Uk1.rows() != kNumInputs ||
      Xn.cols() != nb || Uk.cols() != nb || Uk1.cols() != nb)
    throw InputError("WingPlant::stepBatch: X is " + std::to_string(X.rows()) + " x " + std::to_string(nb) +
                     ", X_next " + std::to_string(Xn.rows()) + " x " + std::to_string(Xn.cols()) + ", U_k " +
                     std::to_string(Uk.rows()) + " x " + std::to_string(Uk.cols()) + ", U_k+1 " +
                     std::to_string(Uk1.rows()) + " x " + std::to_string(Uk1.cols()) +
                     " (expected n_x = " + std::to_string(L.nx) + " and n_u = 6 rows, equal columns)");
  const double dt = dt_;
  const Eigen::Index nq = L.nq, K = L.K, Kw = L.Kw, Ny = lat_.Ny;
  const auto gb = X.middleRows(L.bound, K);
  Eigen::MatrixXd gwn(Kw, nb), qs(nq, nb), vs(nq, nb), du(kNumInputs, nb);
  for (Eigen::Index c = 0; c < nb; ++c) {
    const auto x = X.col(c);
    // 1. wake shift (Kutta: first row takes the TE bound row)
    gwn.col(c).head(Ny) = x.segment(L.bound + K - Ny, Ny);
    gwn.col(c).tail(Kw - Ny) = x.segment(L.wake, Kw - Ny);
    // 2. Newmark predictor
    qs.col(c) = x.segment(L.q, nq) + dt * x.segment(L.v, nq) + 0.25 * dt * dt * x.segment(L.a, nq);
    vs.col(c) = x.segment(L.v, nq) + 0.5 * dt * x.segment(L.a, nq);
    du.col(c) = (Uk1.col(c) - Uk.col(c)) / dt;
  }
  // 3. predicted bound circulation
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(K, nb);
  addMatVec(lat_.Aw, gwn, rhs, -1.0);
  addMatVec(Wq_, qs, rhs, -1.0);
  addMatVec(Wv_, vs, rhs, -1.0);
  addMatVec(Wu_, Uk1, rhs, -1.0);
  addMatVec(Wud_, du, rhs, -1.0);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(K, nb);
  addMatVec(AbInv_, rhs, g);
  Eigen::MatrixXd an = Eigen::MatrixXd::Zero(nq, nb);
  if (nq > 0) {
    // 4. n_q × n_q Newmark system
    Eigen::MatrixXd b(nq, nb);
    for (Eigen::Index c = 0; c < nb; ++c)
      b.col(c) = -(2.0 * cfg_.damping_ratio) * omega_.cwiseProduct(vs.col(c)) -
                 omega_.cwiseAbs2().cwiseProduct(qs.col(c));
    addMatVec(QG_, g, b);
    addMatVec(Qd_, g - gb, b);
    for (Eigen::Index c = 0; c < nb; ++c) b.col(c) += Qr_ * Uk1(kYawRate, c);
    addMatVec(MsInv_, b, an);
  }
  // 5. correct (X is read completely before Xn is written: they may alias)
  Eigen::MatrixXd sig = Eigen::MatrixXd::Zero(3, nb);
  addMatVec(S_, gb, sig);
  Xn.middleRows(L.bound, K) = g;
  addMatVec(Ga_, an, Xn.middleRows(L.bound, K));
  for (Eigen::Index c = 0; c < nb; ++c) {
    Xn.col(c).segment(L.q, nq) = qs.col(c) + 0.25 * dt * dt * an.col(c);
    Xn.col(c).segment(L.v, nq) = vs.col(c) + 0.5 * dt * an.col(c);
  }
  Xn.middleRows(L.a, nq) = an;
  Xn.middleRows(L.wake, Kw) = gwn;
  Xn.middleRows(L.sigma, 3) = sig;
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
  if (p.size() != lay_.nx || out.size() != lay_.nx)
    throw InputError("WingPlant::adjointStep: p has " + std::to_string(p.size()) + " entries, out " +
                     std::to_string(out.size()) + " (n_x = " + std::to_string(lay_.nx) + ")");
  Eigen::MatrixXd btm, rtm;
  adjointStepBatch(p, out, bt ? &btm : nullptr, rt ? &rtm : nullptr);
  if (bt) *bt = btm.col(0);
  if (rt) *rt = rtm.col(0);
}

void WingPlant::adjointStepBatch(const Eigen::Ref<const Eigen::MatrixXd>& P, Eigen::Ref<Eigen::MatrixXd> Out,
                                 Eigen::MatrixXd* Bt, Eigen::MatrixXd* Rt) const {
  const WingStateLayout& L = lay_;
  const Eigen::Index nb = P.cols();
  if (P.rows() != L.nx || Out.rows() != L.nx || Out.cols() != nb)
    throw InputError("WingPlant::adjointStepBatch: P is " + std::to_string(P.rows()) + " x " +
                     std::to_string(nb) + ", Out " + std::to_string(Out.rows()) + " x " +
                     std::to_string(Out.cols()) + " (expected n_x = " + std::to_string(L.nx) +
                     " rows, equal columns)");
  const double dt = dt_;
  const Eigen::Index nq = L.nq, K = L.K, Kw = L.Kw, Ny = lat_.Ny;
  // Adjoints of the step's intermediates, in reverse order of stepBatch() (suffix _b = adjoint).
  // 5. x_{k+1} = [q* + ¼dt² a, v* + ½dt a, a, Γ_w,k+1, g + G_a a, S Γ_b,k]
  Eigen::MatrixXd qs_b = P.middleRows(L.q, nq), vs_b = P.middleRows(L.v, nq);
  Eigen::MatrixXd an_b = P.middleRows(L.a, nq) + 0.25 * dt * dt * qs_b + 0.5 * dt * vs_b;
  Eigen::MatrixXd g_b = P.middleRows(L.bound, K);
  Eigen::MatrixXd gwn_b = P.middleRows(L.wake, Kw);
  Eigen::MatrixXd gb_b = Eigen::MatrixXd::Zero(K, nb);
  addMatTVec(S_, P.middleRows(L.sigma, 3), gb_b);
  addMatTVec(Ga_, g_b, an_b);
  // 4. a_{k+1} = M_s⁻¹ b, b = −2ZΩ v* − Ω² q* + Q_Γ g + Q_d (g − Γ_b,k) + Q_r r_{k+1}
  Eigen::MatrixXd b_b = Eigen::MatrixXd::Zero(nq, nb);
  if (nq > 0) {
    addMatTVec(MsInv_, an_b, b_b);
    vs_b -= (2.0 * cfg_.damping_ratio) * omega_.asDiagonal() * b_b;
    qs_b -= omega_.cwiseAbs2().asDiagonal() * b_b;
    addMatTVec(QG_, b_b, g_b);
    addMatTVec(Qd_, b_b, g_b);
    addMatTVec(Qd_, b_b, gb_b, -1.0);
  }
  // 3. g = A_b⁻¹ rhs, rhs = −A_w Γ_w,k+1 − W_q q* − W_v v* − W_u u_{k+1} − W_ud (u_{k+1} − u_k)/dt
  Eigen::MatrixXd rhs_b = Eigen::MatrixXd::Zero(K, nb);
  addMatTVec(AbInv_, g_b, rhs_b);
  addMatTVec(lat_.Aw, rhs_b, gwn_b, -1.0);
  addMatTVec(Wq_, rhs_b, qs_b, -1.0);
  addMatTVec(Wv_, rhs_b, vs_b, -1.0);
  if (Bt) {
    Bt->setZero(kNumInputs, nb);
    addMatTVec(Wud_, rhs_b, *Bt, 1.0 / dt);
  }
  if (Rt) {
    Rt->setZero(kNumInputs, nb);
    addMatTVec(Wu_, rhs_b, *Rt, -1.0);
    addMatTVec(Wud_, rhs_b, *Rt, -1.0 / dt);
    if (nq > 0) Rt->row(kYawRate) += Qr_.transpose() * b_b;
  }
  // 2. q* = q + dt v + ¼dt² a, v* = v + ½dt a;  1. Γ_w,k+1 = [Γ_b,TE; Γ_w head]. P is read completely
  // above, so Out may alias it.
  gb_b.bottomRows(Ny) += gwn_b.topRows(Ny);
  Out.middleRows(L.q, nq) = qs_b;
  Out.middleRows(L.v, nq) = dt * qs_b + vs_b;
  Out.middleRows(L.a, nq) = 0.25 * dt * dt * qs_b + 0.5 * dt * vs_b;
  Out.middleRows(L.wake, Kw - Ny) = gwn_b.bottomRows(Kw - Ny);
  Out.middleRows(L.wake + Kw - Ny, Ny).setZero();
  Out.middleRows(L.bound, K) = gb_b;
  Out.middleRows(L.sigma, 3).setZero();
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
  // Newmark rows (docs/plant.md §2.5)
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
