#include "mor/state_space.h"

#include <cmath>
#include <string>

#include "core/error.h"

#if defined(__clang__)
// At -O1 (the sanitizer build) clang does not vectorize the omp simd loops below and reports it as a
// warning, an error under SNAPROM_WERROR; the loops are correct unvectorized.
#pragma clang diagnostic ignored "-Wpass-failed"
#endif

#ifdef EIGEN_USE_LAPACKE
// Eigen bundles the LAPACKE declarations (Eigen/src/misc/lapacke.h) when EIGEN_USE_LAPACKE is set.
#define SNAPROM_STATE_SPACE_HAVE_LAPACKE 1
#endif

namespace snaprom {

namespace {
std::string sizeStr(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " × " + std::to_string(m.cols());
}
void checkFinite(const Eigen::MatrixXd& m, const std::string& what) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j)))
        throw InputError(what + ": non-finite entry " + std::to_string(m(i, j)) + " at (" +
                         std::to_string(i) + ", " + std::to_string(j) + ")");
}
}  // namespace

void StateSpace::validate(const std::string& what) {
  if (A.rows() != A.cols()) throw InputError(what + "/A: " + sizeStr(A) + ", expected square");
  if (B.rows() != A.rows())
    throw InputError(what + "/B: " + sizeStr(B) + ", expected " + std::to_string(A.rows()) + " rows (n_x)");
  if (C.cols() != A.rows())
    throw InputError(what + "/C: " + sizeStr(C) + ", expected " + std::to_string(A.rows()) +
                     " columns (n_x)");
  if (D.size() == 0) D = Eigen::MatrixXd::Zero(C.rows(), B.cols());
  if (D.rows() != C.rows() || D.cols() != B.cols())
    throw InputError(what + "/D: " + sizeStr(D) + ", expected " + std::to_string(C.rows()) + " × " +
                     std::to_string(B.cols()) + " (n_y × n_u)");
  if (!(dt >= 0.0) || !std::isfinite(dt))
    throw InputError(what + ": dt = " + std::to_string(dt) + ", expected ≥ 0");
  checkFinite(A, what + "/A");
  checkFinite(B, what + "/B");
  checkFinite(C, what + "/C");
  checkFinite(D, what + "/D");
}

StateSpace fromLinearModel(const LinearModel& m, double dt, const std::string& what) {
  if (m.P.size() > 0 && m.P.norm() > 0)
    throw InputError(what + "/P: output terms in u_{k+1} are not supported by model-based reduction");
  StateSpace g{m.A, m.B, m.C, m.D, dt};
  g.validate(what);
  if (m.R.size() > 0 && m.R.norm() > 0) {
    if (m.R.rows() != g.nx() || m.R.cols() != g.nu())
      throw InputError(what + "/R: " + std::to_string(m.R.rows()) + " × " + std::to_string(m.R.cols()) +
                       ", expected n_x × n_u = " + std::to_string(g.nx()) + " × " + std::to_string(g.nu()));
    if (dt == 0.0) throw InputError(what + "/R: algebraic input terms need a discrete-time model (dt > 0)");
    g.B = m.B + m.A * m.R;
    g.D = g.D + m.C * m.R;
  }
  return g;
}

StateSpace fromLocalModel(const LocalModel& m, double dt) {
  if (m.algebraic()) throw InputError("local model has algebraic terms L, P: not supported here");
  StateSpace g{m.F, m.G, m.H, m.D, dt};
  g.validate("local model");
  return g;
}

StateSpace difference(const StateSpace& g1, const StateSpace& g2) {
  if (g1.nu() != g2.nu() || g1.ny() != g2.ny() || g1.dt != g2.dt)
    throw InputError("difference of systems with n_u " + std::to_string(g1.nu()) + "/" +
                     std::to_string(g2.nu()) + ", n_y " + std::to_string(g1.ny()) + "/" +
                     std::to_string(g2.ny()) + " or different dt");
  const Eigen::Index n1 = g1.nx(), n2 = g2.nx();
  StateSpace e;
  e.dt = g1.dt;
  e.A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  e.A.topLeftCorner(n1, n1) = g1.A;
  e.A.bottomRightCorner(n2, n2) = g2.A;
  e.B.resize(n1 + n2, g1.nu());
  e.B << g1.B, g2.B;
  e.C.resize(g1.ny(), n1 + n2);
  e.C << g1.C, -g2.C;
  e.D = g1.D - g2.D;
  return e;
}

StateSpace shifted(const StateSpace& g, double sigma) {
  StateSpace s = g;
  if (g.continuous()) {
    s.A.diagonal().array() -= sigma;
  } else {
    s.A /= (1.0 + sigma);
    s.B /= (1.0 + sigma);
  }
  return s;
}

StateSpace bilinearToContinuous(const StateSpace& g) {
  const Eigen::Index n = g.nx();
  const Eigen::MatrixXd ApI = g.A + Eigen::MatrixXd::Identity(n, n);
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(ApI);
  const double rc = lu.rcond();
  if (!(rc > 1e-14))
    throw NumericalError("bilinear transform: A + I is singular (rcond " + std::to_string(rc) +
                         "), A has an eigenvalue at z = −1");
  StateSpace c;
  c.dt = 0.0;
  const Eigen::MatrixXd inv = lu.inverse();
  c.A = inv * (g.A - Eigen::MatrixXd::Identity(n, n));
  c.B = std::sqrt(2.0) * (inv * g.B);
  c.C = std::sqrt(2.0) * (g.C * inv);
  c.D = g.D - g.C * (inv * g.B);
  return c;
}

double spectralAbscissaOrRadius(const StateSpace& g) {
  if (g.nx() == 0) return g.continuous() ? -INFINITY : 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(g.A, false);
  const Eigen::VectorXcd ev = es.eigenvalues();
  return g.continuous() ? ev.real().maxCoeff() : ev.cwiseAbs().maxCoeff();
}

FrequencyResponse::FrequencyResponse(const StateSpace& g) : D_(g.D), dt_(g.dt) {
  const Eigen::Index n = g.nx();
  if (n > 0) {
#ifdef SNAPROM_STATE_SPACE_HAVE_LAPACKE
    // Blocked Householder reduction (dgehrd); Qᵀ B and C Q applied from the reflectors (dormhr)
    // without forming Q.
    const lapack_int ni = static_cast<lapack_int>(n), mi = static_cast<lapack_int>(g.nu()),
                     pi = static_cast<lapack_int>(g.ny());
    Eigen::MatrixXd a = g.A;
    Eigen::VectorXd tau(std::max<Eigen::Index>(1, n - 1));
    lapack_int info = LAPACKE_dgehrd(LAPACK_COL_MAJOR, ni, 1, ni, a.data(), ni, tau.data());
    if (info != 0)
      throw NumericalError("frequency response: dgehrd failed (info " + std::to_string(info) + ")");
    Bt_ = g.B;
    Ct_ = g.C;
    if (mi > 0)
      info =
          LAPACKE_dormhr(LAPACK_COL_MAJOR, 'L', 'T', ni, mi, 1, ni, a.data(), ni, tau.data(), Bt_.data(), ni);
    if (info == 0 && pi > 0)
      info = LAPACKE_dormhr(LAPACK_COL_MAJOR, 'R', 'N', pi, ni, 1, ni, a.data(), ni, tau.data(), Ct_.data(),
                            std::max<lapack_int>(1, pi));
    if (info != 0)
      throw NumericalError("frequency response: dormhr failed (info " + std::to_string(info) + ")");
    for (Eigen::Index j = 0; j + 2 < n; ++j) a.col(j).tail(n - j - 2).setZero();
    H_ = a;
#else
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(g.A);
    H_ = hd.matrixH();
    const Eigen::MatrixXd Q = hd.matrixQ();
    Bt_ = Q.transpose() * g.B;
    Ct_ = g.C * Q;
#endif
  } else {
    H_.resize(0, 0);
    Bt_.resize(0, g.B.cols());
    Ct_.resize(g.C.rows(), 0);
  }
  if (D_.size() == 0) D_ = Eigen::MatrixXd::Zero(g.C.rows(), g.B.cols());
}

namespace {

// Σ_j (ar_j + i ai_j)(xr_j + i xi_j) for two right-hand sides at once (one pass over the row of M),
// subtracted from (yr, yi). Compiled for AVX2/FMA and AVX-512 besides the baseline, chosen at load time.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void rowDot2(
    const double* ar, const double* ai, Eigen::Index len, const double* xr0, const double* xi0,
    const double* xr1, const double* xi1, double* y) {
  double s0r = 0, s0i = 0, s1r = 0, s1i = 0;
#pragma omp simd reduction(+ : s0r, s0i, s1r, s1i)
  for (Eigen::Index j = 0; j < len; ++j) {
    s0r += ar[j] * xr0[j] - ai[j] * xi0[j];
    s0i += ar[j] * xi0[j] + ai[j] * xr0[j];
    s1r += ar[j] * xr1[j] - ai[j] * xi1[j];
    s1i += ar[j] * xi1[j] + ai[j] * xr1[j];
  }
  y[0] = s0r, y[1] = s0i, y[2] = s1r, y[3] = s1i;
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void rowDot1(
    const double* ar, const double* ai, Eigen::Index len, const double* xr, const double* xi, double* y) {
  double sr = 0, si = 0;
#pragma omp simd reduction(+ : sr, si)
  for (Eigen::Index j = 0; j < len; ++j) {
    sr += ar[j] * xr[j] - ai[j] * xi[j];
    si += ar[j] * xi[j] + ai[j] * xr[j];
  }
  y[0] = sr, y[1] = si;
}

// One elimination step on rows a (pivot) and b of split complex storage: b −= l a.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void rowUpdate(
    double lr, double li, Eigen::Index len, const double* ar, const double* ai, double* br, double* bi) {
#pragma omp simd
  for (Eigen::Index j = 0; j < len; ++j) {
    const double r = ar[j], i = ai[j];
    br[j] -= lr * r - li * i;
    bi[j] -= lr * i + li * r;
  }
}

}  // namespace

struct FrequencyResponse::Workspace {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Mr, Mi;
  Eigen::MatrixXd Xr, Xi;
};

Eigen::MatrixXcd FrequencyResponse::atPoint(std::complex<double> s) const {
  Workspace ws;
  return solve(s, ws);
}

Eigen::MatrixXcd FrequencyResponse::solve(std::complex<double> s, Workspace& ws) const {
  using C = std::complex<double>;
  using RowMap = Eigen::Map<Eigen::RowVectorXd>;
  const Eigen::Index n = H_.rows(), m = Bt_.cols();
  Eigen::MatrixXcd G = D_.cast<C>();
  if (n == 0) return G;
  // (sI − H) X = B̃ by Gaussian elimination with partial pivoting on the Hessenberg structure, in real
  // arithmetic on split real/imaginary parts (vectorizes; the complex product of std::complex does
  // not). M is row-major (the elimination runs along rows) and only its Hessenberg part is set and
  // read; X is column-major (the back substitution takes dot products down its columns). The
  // workspace is reused across the frequencies of one model.
  auto& Mr = ws.Mr;
  auto& Mi = ws.Mi;
  Mr.resize(n, n);
  Mi.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j0 = i > 0 ? i - 1 : 0;
    Mr.row(i).segment(j0, n - j0) = -H_.row(i).segment(j0, n - j0);
    Mi.row(i).segment(j0, n - j0).setZero();
    Mr(i, i) += s.real();
    Mi(i, i) += s.imag();
  }
  Eigen::MatrixXd& Xr = ws.Xr;
  Eigen::MatrixXd& Xi = ws.Xi;
  Xr = Bt_;
  Xi.setZero(n, m);
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    const Eigen::Index len = n - k;
    RowMap ar(&Mr(k, k), len), ai(&Mi(k, k), len), br(&Mr(k + 1, k), len), bi(&Mi(k + 1, k), len);
    if (std::abs(C(br(0), bi(0))) > std::abs(C(ar(0), ai(0)))) {
      ar.swap(br);
      ai.swap(bi);
      Xr.row(k).swap(Xr.row(k + 1));
      Xi.row(k).swap(Xi.row(k + 1));
    }
    if (br(0) == 0.0 && bi(0) == 0.0) continue;
    const C l = C(br(0), bi(0)) / C(ar(0), ai(0));
    const double lr = l.real(), li = l.imag();
    rowUpdate(lr, li, len, ar.data(), ai.data(), br.data(), bi.data());
    for (Eigen::Index c = 0; c < m; ++c) {
      const double r = Xr(k, c), i = Xi(k, c);
      Xr(k + 1, c) -= lr * r - li * i;
      Xi(k + 1, c) -= lr * i + li * r;
    }
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    if (k + 1 < n) {
      const Eigen::Index len = n - k - 1;
      const double *ar = &Mr(k, k + 1), *ai = &Mi(k, k + 1);
      double y[4];
      Eigen::Index c = 0;
      for (; c + 1 < m; c += 2) {
        rowDot2(ar, ai, len, &Xr(k + 1, c), &Xi(k + 1, c), &Xr(k + 1, c + 1), &Xi(k + 1, c + 1), y);
        Xr(k, c) -= y[0];
        Xi(k, c) -= y[1];
        Xr(k, c + 1) -= y[2];
        Xi(k, c + 1) -= y[3];
      }
      if (c < m) {
        rowDot1(ar, ai, len, &Xr(k + 1, c), &Xi(k + 1, c), y);
        Xr(k, c) -= y[0];
        Xi(k, c) -= y[1];
      }
    }
    const C d(Mr(k, k), Mi(k, k));
    if (d == C(0.0))
      throw NumericalError("frequency response: sI − A is singular at s = (" + std::to_string(s.real()) +
                           ", " + std::to_string(s.imag()) + ")");
    for (Eigen::Index c = 0; c < m; ++c) {
      const C x = C(Xr(k, c), Xi(k, c)) / d;
      Xr(k, c) = x.real();
      Xi(k, c) = x.imag();
    }
  }
  G.real() += Ct_ * Xr;
  G.imag() += Ct_ * Xi;
  return G;
}

Eigen::MatrixXcd FrequencyResponse::at(double omega) const {
  if (dt_ == 0.0) return atPoint(std::complex<double>(0.0, omega));
  return atPoint(std::polar(1.0, omega * dt_));
}

std::vector<Eigen::MatrixXcd> FrequencyResponse::at(const Eigen::Ref<const Eigen::VectorXd>& omega) const {
  std::vector<Eigen::MatrixXcd> g;
  g.reserve(static_cast<std::size_t>(omega.size()));
  Workspace ws;
  for (Eigen::Index q = 0; q < omega.size(); ++q)
    g.push_back(
        solve(dt_ == 0.0 ? std::complex<double>(0.0, omega(q)) : std::polar(1.0, omega(q) * dt_), ws));
  return g;
}

double sigmaMax(const Eigen::Ref<const Eigen::MatrixXcd>& G) {
  if (G.size() == 0) return 0.0;
  if (G.rows() == 1 || G.cols() == 1) return G.norm();
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G);
  return svd.singularValues()(0);
}

double FrequencyResponse::sigmaMax(double omega) const {
  return snaprom::sigmaMax(at(omega));
}

BodeData bode(const StateSpace& g, const Eigen::Ref<const Eigen::VectorXd>& omega) {
  FrequencyResponse fr(g);
  BodeData b;
  b.omega = omega;
  const Eigen::Index ny = g.ny(), nu = g.nu(), nw = omega.size();
  b.magnitude.resize(nw, ny * nu);
  b.phase.resize(nw, ny * nu);
  b.sigma_max.resize(nw, 1);
  for (Eigen::Index k = 0; k < nw; ++k) {
    const Eigen::MatrixXcd G = fr.at(omega(k));
    for (Eigen::Index j = 0; j < nu; ++j)
      for (Eigen::Index i = 0; i < ny; ++i) {
        b.magnitude(k, i + ny * j) = std::abs(G(i, j));
        double ph = std::arg(G(i, j));
        if (k > 0) {
          const double prev = b.phase(k - 1, i + ny * j);
          while (ph - prev > M_PI) ph -= 2 * M_PI;
          while (ph - prev < -M_PI) ph += 2 * M_PI;
        }
        b.phase(k, i + ny * j) = ph;
      }
    if (G.size() == 0) {
      b.sigma_max(k, 0) = 0.0;
    } else {
      Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G);
      b.sigma_max(k, 0) = svd.singularValues()(0);
    }
  }
  return b;
}

Eigen::VectorXd logspace(double lo, double hi, Eigen::Index n) {
  if (!(lo > 0) || !(hi >= lo) || n < 1)
    throw InputError("logspace: need 0 < lo ≤ hi and n ≥ 1, got lo = " + std::to_string(lo) +
                     ", hi = " + std::to_string(hi) + ", n = " + std::to_string(n));
  Eigen::VectorXd w(n);
  if (n == 1) {
    w(0) = lo;
    return w;
  }
  const double a = std::log10(lo), b = std::log10(hi);
  for (Eigen::Index k = 0; k < n; ++k) w(k) = std::pow(10.0, a + (b - a) * double(k) / double(n - 1));
  return w;
}

}  // namespace snaprom
