#include "solvers/theodorsen.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "solvers/modal_structure.h"

namespace snaprom {
namespace {

using cd = std::complex<double>;
const cd I(0.0, 1.0);

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::complex<double> theodorsenFunction(double k) {
  if (!(k > 0.0)) throw OptionError("k", num(k), "reduced frequency must be > 0");
  const cd H1(std::cyl_bessel_j(1.0, k), -std::cyl_neumann(1.0, k));  // H^(2) = J − iY
  const cd H0(std::cyl_bessel_j(0.0, k), -std::cyl_neumann(0.0, k));
  return H1 / (H1 + I * H0);
}

Eigen::Matrix2cd theodorsenSectionMatrix(double k, double rho, double b, double a) {
  const cd C = theodorsenFunction(k);
  const double pr = M_PI * rho * b * b;
  // L = πρb²ω² {h[−1 + 2C i/k] + bθ[i/k + a + 2C/k² + 2C(½ − a) i/k]}
  const cd Lh = pr * (-1.0 + 2.0 * C * I / k);
  const cd Lt = pr * b * (I / k + a + 2.0 * C / (k * k) + 2.0 * C * (0.5 - a) * I / k);
  // M = πρb²ω² b {h[−a + 2(a + ½)C i/k] + bθ[−(½ − a) i/k + (⅛ + a²) + 2(a + ½)C(1/k² + (½ − a) i/k)]}
  const cd Mh = pr * b * (-a + 2.0 * (a + 0.5) * C * I / k);
  const cd Mt =
      pr * b * b *
      (-(0.5 - a) * I / k + (0.125 + a * a) + 2.0 * (a + 0.5) * C * (1.0 / (k * k) + (0.5 - a) * I / k));
  Eigen::Matrix2cd A;
  A << -Lh, -Lt, Mh, Mt;
  return A;
}

void KMethodOptions::validate() const {
  if (!(k_min > 0.0)) throw OptionError("k_min", num(k_min), "must be > 0");
  if (!(k_max > k_min)) throw OptionError("k_max", num(k_max), "must be > k_min");
  if (k_points < 10) throw OptionError("k_points", std::to_string(k_points), "must be >= 10");
  if (!(tolerance > 0.0)) throw OptionError("tolerance", num(tolerance), "must be > 0");
}

std::string KMethodResult::summary() const {
  if (!found) return "k-method: no flutter crossing in the scanned k range";
  return "k-method flutter: V = " + num(speed) + ", omega = " + num(frequency) + " rad/s, k = " + num(k) +
         " (branch " + std::to_string(branch) + ")";
}

KMethodResult kMethodFlutter(const Eigen::Ref<const Eigen::MatrixXd>& M,
                             const Eigen::Ref<const Eigen::MatrixXd>& K, double b,
                             const AeroMatrixFunction& aero, const KMethodOptions& opt) {
  opt.validate();
  const Eigen::Index n = M.rows();
  if (M.cols() != n || K.rows() != n || K.cols() != n)
    throw InputError("kMethodFlutter: M is " + std::to_string(M.rows()) + "x" + std::to_string(M.cols()) +
                     ", K is " + std::to_string(K.rows()) + "x" + std::to_string(K.cols()) +
                     "; expected equal square matrices");
  if (!(b > 0.0)) throw OptionError("semi_chord", num(b), "must be > 0");
  const Eigen::MatrixXcd Kinv = Eigen::MatrixXd(K).partialPivLu().inverse().cast<cd>();
  auto eig = [&](double k) {
    const Eigen::MatrixXcd S = Kinv * (M.cast<cd>() + aero(k));
    Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(S, false);
    return Eigen::VectorXcd(es.eigenvalues());
  };
  KMethodResult r;
  r.branches.resize(static_cast<std::size_t>(n));
  std::vector<Eigen::VectorXcd> Zs;  // tracked eigenvalues per scan point
  std::vector<double> ks;
  Eigen::VectorXcd prev;
  for (int i = 0; i < opt.k_points; ++i) {
    const double k = opt.k_max * std::pow(opt.k_min / opt.k_max, i / (opt.k_points - 1.0));
    Eigen::VectorXcd z = eig(k);
    if (i > 0) {  // greedy nearest matching to the previous point keeps branches continuous
      Eigen::VectorXcd ordered(n);
      std::vector<bool> used(static_cast<std::size_t>(n), false);
      for (Eigen::Index j = 0; j < n; ++j) {
        Eigen::Index best = -1;
        double bd = 1e300;
        for (Eigen::Index m = 0; m < n; ++m)
          if (!used[static_cast<std::size_t>(m)] && std::abs(z(m) - prev(j)) < bd) {
            bd = std::abs(z(m) - prev(j));
            best = m;
          }
        used[static_cast<std::size_t>(best)] = true;
        ordered(j) = z(best);
      }
      z = ordered;
    }
    prev = z;
    Zs.push_back(z);
    ks.push_back(k);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!(z(j).real() > 0.0)) continue;
      const double w = 1.0 / std::sqrt(z(j).real());
      auto& br = r.branches[static_cast<std::size_t>(j)];
      br.k.push_back(k);
      br.frequency.push_back(w);
      br.speed.push_back(w * b / k);
      br.damping.push_back(z(j).imag() / z(j).real());
    }
  }
  auto gOf = [](cd z) { return z.imag() / z.real(); };
  double bestV = 1e300;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (std::size_t i = 1; i < Zs.size(); ++i) {
      const cd z0 = Zs[i - 1](j), z1 = Zs[i](j);
      if (!(z0.real() > 0.0 && z1.real() > 0.0)) continue;
      if (!(gOf(z0) < 0.0 && gOf(z1) >= 0.0)) continue;
      // Bisection in k, following the branch by nearest eigenvalue to the linear interpolant.
      double ka = ks[i - 1], kb = ks[i];
      cd za = z0, zb = z1;
      while (std::abs(ka - kb) > opt.tolerance * ka) {
        const double km = 0.5 * (ka + kb);
        const Eigen::VectorXcd z = eig(km);
        const cd guess = 0.5 * (za + zb);
        Eigen::Index best = 0;
        for (Eigen::Index m = 1; m < n; ++m)
          if (std::abs(z(m) - guess) < std::abs(z(best) - guess)) best = m;
        if (gOf(z(best)) < 0.0) {
          ka = km;
          za = z(best);
        } else {
          kb = km;
          zb = z(best);
        }
      }
      const double kf = 0.5 * (ka + kb), w = 1.0 / std::sqrt(0.5 * (za.real() + zb.real()));
      if (w * b / kf < bestV) {
        bestV = w * b / kf;
        r.found = true;
        r.speed = bestV;
        r.frequency = w;
        r.k = kf;
        r.branch = static_cast<int>(j);
      }
      break;  // first crossing of this branch
    }
  }
  if (!r.found)
    r.warnings.push_back(
        {"no_flutter", "no g = 0 crossing for k in [" + num(opt.k_min) + ", " + num(opt.k_max) + "]"});
  return r;
}

KMethodResult theodorsenTypicalSectionFlutter(const TypicalSectionConfig& cfg, const KMethodOptions& opt) {
  cfg.validate();
  const double b = cfg.semi_chord, rho = cfg.density;
  const double m = cfg.mu * M_PI * rho * b * b, Iea = m * cfg.r2 * b * b, S = m * cfg.x_theta * b;
  Eigen::Matrix2d M, K;  // on [h_down, θ]: z_cg = −h_down − x_θ b θ, so the coupling is +S_θ
  M << m, S, S, Iea;
  K << m * std::pow(cfg.sigma * cfg.omega_theta, 2), 0.0, 0.0, Iea * cfg.omega_theta * cfg.omega_theta;
  return kMethodFlutter(
      M, K, b, [&](double k) { return Eigen::MatrixXcd(theodorsenSectionMatrix(k, rho, b, cfg.a)); }, opt);
}

void StripTheoryModel::validate() const {
  const Eigen::Index np = weights.size(), nq = M.rows();
  if (np == 0) throw InputError("strip model: no quadrature points");
  if (H.rows() != np || Theta.rows() != np || H.cols() != nq || Theta.cols() != nq || M.cols() != nq ||
      K.rows() != nq || K.cols() != nq)
    throw InputError("strip model: inconsistent sizes (weights " + std::to_string(np) + ", H " +
                     std::to_string(H.rows()) + "x" + std::to_string(H.cols()) + ", Theta " +
                     std::to_string(Theta.rows()) + "x" + std::to_string(Theta.cols()) + ", M " +
                     std::to_string(M.rows()) + "x" + std::to_string(M.cols()) + ")");
  if (!(semi_chord > 0.0)) throw OptionError("semi_chord", num(semi_chord), "must be > 0");
}

KMethodResult stripTheoryFlutter(const StripTheoryModel& sm, double density, const KMethodOptions& opt) {
  sm.validate();
  if (!(density > 0.0)) throw OptionError("density", num(density), "must be > 0");
  const Eigen::Index nq = sm.M.rows(), np = sm.weights.size();
  // Constant section ⇒ A(k) = Σ_ij A_s,ij(k) ∫ T_iᵀ T_j: four real projections, assembled once.
  const Eigen::MatrixXd Th = -sm.H;  // h_down
  const Eigen::MatrixXd W = sm.weights.asDiagonal();
  const Eigen::MatrixXd Phh = Th.transpose() * W * Th, Pht = Th.transpose() * W * sm.Theta,
                        Pth = sm.Theta.transpose() * W * Th, Ptt = sm.Theta.transpose() * W * sm.Theta;
  (void)np;
  (void)nq;
  return kMethodFlutter(
      sm.M, sm.K, sm.semi_chord,
      [&](double k) {
        const Eigen::Matrix2cd A = theodorsenSectionMatrix(k, density, sm.semi_chord, sm.a);
        return Eigen::MatrixXcd(A(0, 0) * Phh.cast<cd>() + A(0, 1) * Pht.cast<cd>() +
                                A(1, 0) * Pth.cast<cd>() + A(1, 1) * Ptt.cast<cd>());
      },
      opt);
}

void CantileverRitzBeam::validate() const {
  auto positive = [](const char* f, double v) {
    if (!(v > 0.0)) throw OptionError(f, num(v), "must be > 0");
  };
  positive("semi_span", semi_span);
  positive("chord", chord);
  positive("EI", EI);
  positive("GJ", GJ);
  positive("mass", mass);
  positive("pitch_inertia", pitch_inertia);
  if (ritz_bending < 1 || ritz_bending > 12)
    throw OptionError("ritz_bending", std::to_string(ritz_bending), "must be in [1, 12]");
  if (ritz_torsion < 1) throw OptionError("ritz_torsion", std::to_string(ritz_torsion), "must be >= 1");
  if (quadrature_points < 200)
    throw OptionError("quadrature_points", std::to_string(quadrature_points),
                      "must be >= 200 (docs/plant.md §2.2)");
}

StripTheoryModel cantileverRitzModel(const CantileverRitzBeam& bm) {
  bm.validate();
  const int Nb = bm.ritz_bending, Nt = bm.ritz_torsion, np = bm.quadrature_points;
  RitzBeamSpec spec;  // docs/plant.md §2.2 basis and M, K (z_cg = h − dθ), shared with the wing's modes
  spec.semi_span = bm.semi_span;
  spec.EI = bm.EI;
  spec.GJ = bm.GJ;
  spec.mass = bm.mass;
  spec.pitch_inertia = bm.pitch_inertia;
  spec.cg_offset = (bm.x_cg - bm.x_ea) * bm.chord;
  spec.bending = Nb;
  spec.torsion = Nt;
  spec.quadrature_points = np;
  RitzBeamIntegrals R = ritzBeamIntegrals(spec);
  StripTheoryModel m;
  m.weights = std::move(R.weights);
  m.H = Eigen::MatrixXd::Zero(np, Nb + Nt);
  m.Theta = Eigen::MatrixXd::Zero(np, Nb + Nt);
  m.H.leftCols(Nb) = R.Phi;
  m.Theta.rightCols(Nt) = R.Psi;
  m.M = std::move(R.M);
  m.K = std::move(R.K);
  m.semi_chord = 0.5 * bm.chord;
  m.a = (bm.x_ea * bm.chord - 0.5 * bm.chord) / (0.5 * bm.chord);
  return m;
}

Eigen::VectorXd naturalFrequencies(const StripTheoryModel& model) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(model.K, model.M);
  return es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace snaprom
