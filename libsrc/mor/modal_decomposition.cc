#include "mor/modal_decomposition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/parallel_for.h"

#ifdef EIGEN_USE_LAPACKE
// Eigen bundles the LAPACKE declarations (Eigen/src/misc/lapacke.h) when EIGEN_USE_LAPACKE is set.
#define SNAPROM_MOR_HAVE_LAPACKE 1
#endif

namespace snaprom {

using cd = std::complex<double>;

bool lapackEigenAvailable() {
#ifdef SNAPROM_MOR_HAVE_LAPACKE
  return true;
#else
  return false;
#endif
}

namespace {

#ifdef SNAPROM_MOR_HAVE_LAPACKE
// dgeev with right eigenvectors only. A conjugate pair comes as consecutive eigenvalues, Im > 0
// first, with v = vr(:, j) ± i vr(:, j+1); every vector has unit 2-norm (LAPACK dgeev documentation).
void lapackEigen(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::VectorXcd& lambda, Eigen::MatrixXcd& V) {
  const lapack_int n = static_cast<lapack_int>(A.rows());
  Eigen::MatrixXd a = A, vr(n, n);
  Eigen::VectorXd wr(n), wi(n);
  double dummy = 0;
  const lapack_int info =
      LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', n, a.data(), std::max<lapack_int>(1, n), wr.data(), wi.data(),
                    &dummy, 1, vr.data(), std::max<lapack_int>(1, n));
  if (info != 0)
    throw NumericalError("modal decomposition: LAPACK dgeev failed (info = " + std::to_string(info) + ")");
  lambda.resize(n);
  V.resize(n, n);
  for (lapack_int j = 0; j < n; ++j) {
    if (wi(j) == 0.0 || j + 1 >= n) {
      lambda(j) = cd(wr(j), wi(j));
      V.col(j) = vr.col(j).cast<cd>();
      continue;
    }
    lambda(j) = cd(wr(j), wi(j));
    lambda(j + 1) = cd(wr(j + 1), wi(j + 1));
    V.col(j).real() = vr.col(j);
    V.col(j).imag() = vr.col(j + 1);
    V.col(j + 1) = V.col(j).conjugate();
    ++j;
  }
}
#endif

}  // namespace

void ModalDecompositionOptions::validate() const {
  if (!(real_tol >= 0)) throw OptionError("modal.real_tol", std::to_string(real_tol), "must be ≥ 0");
  if (!(cond_warning > 1))
    throw OptionError("modal.cond_warning", std::to_string(cond_warning), "must be > 1");
}

ModalDecomposition modalDecomposition(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const ModalDecompositionOptions& opt) {
  opt.validate();
  if (A.rows() != A.cols())
    throw InputError("modal decomposition: A is " + std::to_string(A.rows()) + " × " +
                     std::to_string(A.cols()) + ", expected square");
  const Eigen::Index n = A.rows();
  ModalDecomposition md;
  const bool lapack = lapackEigenAvailable() && opt.backend != EigenBackend::eigen;
  if (opt.backend == EigenBackend::lapack && !lapackEigenAvailable())
    throw OptionError("modal.backend", "lapack", "this build has no LAPACKE; use eigen or automatic");
#ifdef SNAPROM_MOR_HAVE_LAPACKE
  if (lapack && n > 0) lapackEigen(A, md.lambda, md.V);
#endif
  if (!lapack || n == 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, true);
    if (es.info() != Eigen::Success) throw NumericalError("modal decomposition: eigen solver failed");
    md.lambda = es.eigenvalues();
    md.V = es.eigenvectors();
  }
  md.conjugate.assign(n, -1);
  std::vector<char> isReal(n, 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::abs(md.lambda(i).imag()) <= opt.real_tol * std::max(1.0, std::abs(md.lambda(i)))) {
      isReal[i] = 1;
      md.lambda(i) = cd(md.lambda(i).real(), 0.0);
      md.conjugate[i] = i;
      // Real eigenvector: rotate the largest entry onto the real axis.
      Eigen::Index k;
      md.V.col(i).cwiseAbs().maxCoeff(&k);
      const cd ph = md.V(k, i) / std::abs(md.V(k, i));
      Eigen::VectorXd v = (md.V.col(i) / ph).real();
      md.V.col(i) = (v / v.norm()).cast<cd>();
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (md.conjugate[i] >= 0 || md.lambda(i).imag() <= 0) continue;
    Eigen::Index best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (md.conjugate[j] >= 0 || md.lambda(j).imag() >= 0) continue;
      const double d = std::abs(md.lambda(j) - std::conj(md.lambda(i)));
      if (d < bd) {
        bd = d;
        best = j;
      }
    }
    if (best < 0) throw NumericalError("modal decomposition: eigenvalue without conjugate partner");
    md.conjugate[i] = best;
    md.conjugate[best] = i;
    md.lambda(best) = std::conj(md.lambda(i));
    md.V.col(best) = md.V.col(i).conjugate();
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (md.conjugate[i] < 0) throw NumericalError("modal decomposition: unpaired complex eigenvalue");
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(md.V);
  md.W = lu.inverse().transpose();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (isReal[i])
      md.W.col(i) = md.W.col(i).real().cast<cd>();
    else if (md.lambda(i).imag() > 0)
      md.W.col(md.conjugate[i]) = md.W.col(i).conjugate();
  }
  if (n > 0) {
    // κ₁(V) = ‖V‖₁ ‖V⁻¹‖₁ with V⁻¹ = Wᵀ already formed: O(n²) instead of an SVD (n⁻¹κ₂ ≤ κ₁ ≤ nκ₂).
    md.cond_V = md.V.cwiseAbs().colwise().sum().maxCoeff() * md.W.cwiseAbs().colwise().sum().maxCoeff();
    md.biorthogonality_error =
        (md.W.transpose() * md.V - Eigen::MatrixXcd::Identity(n, n)).cwiseAbs().maxCoeff();
  }
  if (md.cond_V > opt.cond_warning)
    md.warnings.push_back({"ill_conditioned_eigenvectors",
                           "cond₁(V) = " + std::to_string(md.cond_V) + ": A is (nearly) defective"});
  for (Eigen::Index i = 0; i < n; ++i) {
    if (isReal[i])
      md.modes.push_back(Mode{i, -1, md.lambda(i)});
    else if (md.lambda(i).imag() > 0)
      md.modes.push_back(Mode{i, md.conjugate[i], md.lambda(i)});
  }
  std::stable_sort(md.modes.begin(), md.modes.end(), [](const Mode& a, const Mode& b) {
    if (std::abs(a.lambda) != std::abs(b.lambda)) return std::abs(a.lambda) < std::abs(b.lambda);
    return a.lambda.real() < b.lambda.real();
  });
  return md;
}

std::vector<ModalDecomposition> modalDecompositions(const std::vector<StateSpace>& pts,
                                                    const ModalDecompositionOptions& opt) {
  std::vector<ModalDecomposition> md(pts.size());
  const bool serial = lapackEigenAvailable() && opt.backend != EigenBackend::eigen;
  const auto one = [&](std::size_t k) { md[k] = modalDecomposition(pts[k].A, opt); };
  if (serial) {
    for (std::size_t k = 0; k < pts.size(); ++k) one(k);
  } else {
    parallelFor(pts.size(), one);  // exceptions leave the OpenMP region through core/parallel_for.h
  }
  return md;
}

void modeBases(const ModalDecomposition& md, const Mode& m, Eigen::MatrixXd& Vm, Eigen::MatrixXd& Wm) {
  const Eigen::Index n = md.V.rows();
  if (!m.isPair()) {
    Vm = md.V.col(m.first).real();
    Wm = md.W.col(m.first).real();
    return;
  }
  Vm.resize(n, 2);
  Wm.resize(n, 2);
  Vm.col(0) = md.V.col(m.first).real();
  Vm.col(1) = md.V.col(m.first).imag();
  Wm.col(0) = 2.0 * md.W.col(m.first).real();
  Wm.col(1) = -2.0 * md.W.col(m.first).imag();
}

RealModalForm realModalForm(const StateSpace& g, const ModalDecomposition& md) {
  const Eigen::Index n = g.nx();
  RealModalForm f;
  f.T.resize(n, n);
  f.Tinv.resize(n, n);
  f.modes = md.modes;
  Eigen::Index off = 0;
  Eigen::MatrixXd Am = Eigen::MatrixXd::Zero(n, n);
  for (const Mode& m : md.modes) {
    Eigen::MatrixXd Vm, Wm;
    modeBases(md, m, Vm, Wm);
    f.offset.push_back(off);
    f.T.middleCols(off, m.size()) = Vm;
    f.Tinv.middleRows(off, m.size()) = Wm.transpose();
    if (m.isPair()) {
      Am(off, off) = m.lambda.real();
      Am(off, off + 1) = m.lambda.imag();
      Am(off + 1, off) = -m.lambda.imag();
      Am(off + 1, off + 1) = m.lambda.real();
    } else {
      Am(off, off) = m.lambda.real();
    }
    off += m.size();
  }
  f.system = StateSpace{Am, f.Tinv * g.B, g.C * f.T, g.D, g.dt};
  return f;
}

PoleResidue poleResidue(const StateSpace& g, const ModalDecomposition& md,
                        const std::vector<Eigen::Index>& indices0, bool with_d) {
  std::vector<Eigen::Index> idx = indices0;
  if (idx.empty())
    for (const Mode& m : md.modes) {
      idx.push_back(m.first);
      if (m.isPair()) idx.push_back(m.second);
    }
  PoleResidue p;
  p.dt = g.dt;
  const Eigen::Index k = static_cast<Eigen::Index>(idx.size());
  p.lambda.resize(k);
  p.c.resize(g.ny(), k);
  p.b.resize(k, g.nu());
  const Eigen::MatrixXcd Bc = g.B.cast<cd>(), Cc = g.C.cast<cd>();
  for (Eigen::Index a = 0; a < k; ++a) {
    p.lambda(a) = md.lambda(idx[a]);
    p.c.col(a) = Cc * md.V.col(idx[a]);
    p.b.row(a) = md.W.col(idx[a]).transpose() * Bc;
  }
  p.D = with_d ? g.D : Eigen::MatrixXd::Zero(g.ny(), g.nu());
  return p;
}

PoleResidue poleResidueOfMode(const StateSpace& g, const ModalDecomposition& md, const Mode& m) {
  std::vector<Eigen::Index> idx{m.first};
  if (m.isPair()) idx.push_back(m.second);
  return poleResidue(g, md, idx, false);
}

PoleResidue shifted(const PoleResidue& p, double sigma) {
  PoleResidue s = p;
  if (p.dt == 0.0) {
    s.lambda.array() -= sigma;
  } else {
    s.lambda /= (1.0 + sigma);
    s.b /= (1.0 + sigma);
  }
  return s;
}

PoleResidue difference(const PoleResidue& p1, const PoleResidue& p2) {
  if (p1.c.rows() != p2.c.rows() || p1.b.cols() != p2.b.cols() || p1.dt != p2.dt)
    throw InputError("difference of pole–residue systems with different n_y, n_u or dt");
  PoleResidue d;
  d.dt = p1.dt;
  const Eigen::Index k1 = p1.lambda.size(), k2 = p2.lambda.size();
  d.lambda.resize(k1 + k2);
  d.lambda << p1.lambda, p2.lambda;
  d.c.resize(p1.c.rows(), k1 + k2);
  d.c << p1.c, -p2.c;
  d.b.resize(k1 + k2, p1.b.cols());
  d.b << p1.b, p2.b;
  d.D = p1.D - p2.D;
  return d;
}

double h2Norm(const PoleResidue& p) {
  const Eigen::Index k = p.lambda.size();
  const bool cont = p.dt == 0.0;
  for (Eigen::Index a = 0; a < k; ++a) {
    if (cont && !(p.lambda(a).real() < 0)) return std::numeric_limits<double>::infinity();
    if (!cont && !(std::abs(p.lambda(a)) < 1)) return std::numeric_limits<double>::infinity();
  }
  double dn = p.D.size() ? p.D.squaredNorm() : 0.0;
  if (cont && dn > 0) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXcd Gc = p.c.adjoint() * p.c;                // c_aᴴ c_b
  const Eigen::MatrixXcd Gb = p.b.conjugate() * p.b.transpose();  // b_aᴴ b_b
  cd sum = 0;
  for (Eigen::Index b = 0; b < k; ++b)
    for (Eigen::Index a = 0; a < k; ++a) {
      const cd den =
          cont ? -(std::conj(p.lambda(a)) + p.lambda(b)) : (1.0 - std::conj(p.lambda(a)) * p.lambda(b));
      sum += Gc(a, b) * Gb(a, b) / den;
    }
  return std::sqrt(std::max(0.0, sum.real() + (cont ? 0.0 : dn)));
}

double h2NormBandLimited(const PoleResidue& p, double band) {
  if (p.dt != 0.0) throw InputError("band-limited H2: continuous-time systems only");
  if (!(band > 0) || !std::isfinite(band))
    throw OptionError("band", std::to_string(band), "must be finite and > 0 rad/s");
  const Eigen::Index k = p.lambda.size();
  for (Eigen::Index a = 0; a < k; ++a)
    if (!(p.lambda(a).real() < 0)) return std::numeric_limits<double>::infinity();
  const cd j(0.0, 1.0);
  // J(λ) = ∫_{−W}^{W} dω/(jω − λ) = −j (Log(jW − λ) − Log(−jW − λ)); Re(±jW − λ) > 0 for stable λ,
  // so the principal logarithm is continuous along the path.
  Eigen::VectorXcd J(k);
  for (Eigen::Index a = 0; a < k; ++a)
    J(a) = -j * (std::log(j * band - p.lambda(a)) - std::log(-j * band - p.lambda(a)));
  const Eigen::MatrixXcd Gc = p.c.adjoint() * p.c;                // c_aᴴ c_b
  const Eigen::MatrixXcd Gb = p.b.conjugate() * p.b.transpose();  // b_aᴴ b_b
  cd sum = 0;
  for (Eigen::Index b = 0; b < k; ++b)
    for (Eigen::Index a = 0; a < k; ++a)  // ∫ conj(1/(jω − λ_a)) / (jω − λ_b) dω by partial fractions
      sum += Gc(a, b) * Gb(a, b) * (std::conj(J(a)) + J(b)) / (-std::conj(p.lambda(a)) - p.lambda(b));
  if (p.D.size() && p.D.squaredNorm() > 0) {
    for (Eigen::Index b = 0; b < k; ++b) {
      const cd tr = p.c.col(b).transpose() * p.D.cast<cd>() * p.b.row(b).transpose();  // tr(Dᵀ c_b b_bᵀ)
      sum += 2.0 * (tr * J(b)).real();
    }
    sum += 2.0 * band * p.D.squaredNorm();
  }
  return std::sqrt(std::max(0.0, sum.real() / (2 * M_PI)));
}

double h2NormBandLimited(const StateSpace& g, double band) {
  return h2NormBandLimited(poleResidue(g, modalDecomposition(g.A)), band);
}

Eigen::VectorXd modalCosts(const PoleResidue& p) {
  const Eigen::Index k = p.lambda.size();
  const bool cont = p.dt == 0.0;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(k);
  const Eigen::MatrixXcd Bb = p.b * p.b.adjoint();  // b_a b_bᴴ
  const Eigen::MatrixXcd Cc = p.c.adjoint() * p.c;  // (c_aᴴ c_b)
  for (Eigen::Index a = 0; a < k; ++a) {
    cd s = 0;
    for (Eigen::Index b = 0; b < k; ++b) {
      const cd P = cont ? -Bb(a, b) / (p.lambda(a) + std::conj(p.lambda(b)))
                        : Bb(a, b) / (1.0 - p.lambda(a) * std::conj(p.lambda(b)));
      s += P * Cc(b, a);  // c_bᴴ c_a
    }
    v(a) = s.real();
  }
  return v;
}

StateSpace toStateSpace(const PoleResidue& p) {
  const Eigen::Index k = p.lambda.size(), ny = p.c.rows(), nu = p.b.cols();
  StateSpace g;
  g.dt = p.dt;
  g.A = Eigen::MatrixXd::Zero(k, k);
  g.B.resize(k, nu);
  g.C.resize(ny, k);
  g.D = p.D.size() ? p.D : Eigen::MatrixXd::Zero(ny, nu);
  for (Eigen::Index a = 0; a < k;) {
    const cd l = p.lambda(a);
    if (l.imag() == 0.0) {
      g.A(a, a) = l.real();
      g.B.row(a) = p.b.row(a).real();
      g.C.col(a) = p.c.col(a).real();
      ++a;
      continue;
    }
    if (a + 1 >= k || std::abs(p.lambda(a + 1) - std::conj(l)) > 1e-12 * std::max(1.0, std::abs(l)))
      throw InputError("pole–residue system: complex pole without adjacent conjugate partner");
    const cd lp = l.imag() > 0 ? l : p.lambda(a + 1);
    const Eigen::Index ip = l.imag() > 0 ? a : a + 1;
    g.A(a, a) = lp.real();
    g.A(a, a + 1) = lp.imag();
    g.A(a + 1, a) = -lp.imag();
    g.A(a + 1, a + 1) = lp.real();
    g.C.col(a) = p.c.col(ip).real();
    g.C.col(a + 1) = p.c.col(ip).imag();
    g.B.row(a) = 2.0 * p.b.row(ip).real();
    g.B.row(a + 1) = -2.0 * p.b.row(ip).imag();
    a += 2;
  }
  return g;
}

}  // namespace snaprom
