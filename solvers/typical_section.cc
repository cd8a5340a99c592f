#include "solvers/typical_section.h"

#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"

namespace snaprom {
namespace {

// Upwash at x of a unit point vortex at x0 (docs/plant.md §3).
double unitUpwash(double x, double x0) {
  return -1.0 / (2.0 * M_PI * (x - x0));
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void TypicalSectionConfig::validate() const {
  auto positive = [](const char* f, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) throw OptionError(f, num(v), "must be finite and > 0");
  };
  positive("semi_chord", semi_chord);
  if (panels < 1) throw OptionError("panels", std::to_string(panels), "must be >= 1");
  if (wake_panels < 2) throw OptionError("wake_panels", std::to_string(wake_panels), "must be >= 2");
  if (!(shed_offset >= 0.0 && shed_offset <= 1.0))
    throw OptionError("shed_offset", num(shed_offset), "must be in [0, 1]");
  positive("density", density);
  if (!cfl_one) positive("dt", dt);
  if (!(a > -1.0 && a < 1.0)) throw OptionError("a", num(a), "must be in (-1, 1) (EA on the chord)");
  positive("mu", mu);
  positive("r2", r2);
  positive("sigma", sigma);
  positive("omega_theta", omega_theta);
  if (!(damping_ratio >= 0.0)) throw OptionError("damping_ratio", num(damping_ratio), "must be >= 0");
  if (!(hinge > 0.0 && hinge < 1.0)) throw OptionError("hinge", num(hinge), "must be in (0, 1)");
  if (!std::isfinite(x_ref)) throw OptionError("x_ref", num(x_ref), "must be finite");
  if (!std::isfinite(x_theta)) throw OptionError("x_theta", num(x_theta), "must be finite");
}

double TypicalSectionConfig::sampleTime(double speed) const {
  return cfl_one ? chord() / panels / speed : dt;
}

nlohmann::json TypicalSectionConfig::toJson() const {
  return {{"semi_chord", semi_chord},
          {"panels", panels},
          {"wake_panels", wake_panels},
          {"shed_offset", shed_offset},
          {"katz_plotkin_shedding", katz_plotkin_shedding},
          {"far_last", far_last},
          {"density", density},
          {"dt", dt},
          {"cfl_one", cfl_one},
          {"a", a},
          {"x_theta", x_theta},
          {"mu", mu},
          {"r2", r2},
          {"sigma", sigma},
          {"omega_theta", omega_theta},
          {"damping_ratio", damping_ratio},
          {"rigid", rigid},
          {"flap", flap == FlapShape::plain ? "plain" : "morph"},
          {"hinge", hinge},
          {"x_ref", x_ref}};
}

TypicalSectionConfig TypicalSectionConfig::fromJson(const nlohmann::json& j) {
  TypicalSectionConfig c;
  if (!j.is_object()) throw OptionError("typical_section", j.dump(), "must be a JSON object");
  for (auto& [k, v] : j.items()) {
    try {
      if (k == "semi_chord")
        c.semi_chord = v.get<double>();
      else if (k == "panels")
        c.panels = v.get<int>();
      else if (k == "wake_panels")
        c.wake_panels = v.get<int>();
      else if (k == "shed_offset")
        c.shed_offset = v.get<double>();
      else if (k == "katz_plotkin_shedding")
        c.katz_plotkin_shedding = v.get<bool>();
      else if (k == "far_last")
        c.far_last = v.get<bool>();
      else if (k == "density")
        c.density = v.get<double>();
      else if (k == "dt")
        c.dt = v.get<double>();
      else if (k == "cfl_one")
        c.cfl_one = v.get<bool>();
      else if (k == "a")
        c.a = v.get<double>();
      else if (k == "x_theta")
        c.x_theta = v.get<double>();
      else if (k == "mu")
        c.mu = v.get<double>();
      else if (k == "r2")
        c.r2 = v.get<double>();
      else if (k == "sigma")
        c.sigma = v.get<double>();
      else if (k == "omega_theta")
        c.omega_theta = v.get<double>();
      else if (k == "damping_ratio")
        c.damping_ratio = v.get<double>();
      else if (k == "rigid")
        c.rigid = v.get<bool>();
      else if (k == "hinge")
        c.hinge = v.get<double>();
      else if (k == "x_ref")
        c.x_ref = v.get<double>();
      else if (k == "flap") {
        const auto s = v.get<std::string>();
        if (s == "plain")
          c.flap = FlapShape::plain;
        else if (s == "morph")
          c.flap = FlapShape::morph;
        else
          throw OptionError("typical_section.flap", s, "expected plain or morph");
      } else {
        throw OptionError("typical_section." + k, v.dump(), "unknown key");
      }
    } catch (const nlohmann::json::exception&) {
      throw OptionError("typical_section." + k, v.dump(), "wrong JSON type");
    }
  }
  c.validate();
  return c;
}

std::vector<std::string> TypicalSection::inputNames() {
  return {"alpha", "beta"};
}
std::vector<std::string> TypicalSection::outputNames() {
  return {"h", "theta", "CL", "Cm"};
}

std::vector<std::string> TypicalSection::stateNames() const {
  std::vector<std::string> n = {"h", "theta", "hdot", "thetadot", "hddot", "thetaddot"};
  for (int l = 0; l < cfg_.wake_panels; ++l) n.push_back("gw_" + std::to_string(l));
  for (int i = 0; i < cfg_.panels; ++i) n.push_back("gb_" + std::to_string(i));
  n.push_back("sigma_L");
  n.push_back("sigma_m");
  return n;
}

TypicalSection::TypicalSection(const TypicalSectionConfig& cfg, double speed) : cfg_(cfg), V_(speed) {
  cfg_.validate();
  if (!(speed > 0.0) || !std::isfinite(speed))
    throw OptionError("speed", num(speed), "must be finite and > 0");
  dt_ = cfg_.sampleTime(V_);
  const int M = cfg_.panels, Mw = cfg_.wake_panels;
  const double b = cfg_.semi_chord, c = 2.0 * b, rho = cfg_.density, dx = c / M;
  const double x_ea = b * (1.0 + cfg_.a), x_h = cfg_.hinge * c, x_ref = cfg_.x_ref * c;

  // Structure (docs/plant.md §3): m ḧ − S_θ θ̈ + k_h h = L, −S_θ ḧ + I_ea θ̈ + k_θ θ = M_ea.
  const double m = cfg_.mu * M_PI * rho * b * b, Iea = m * cfg_.r2 * b * b, Sth = m * cfg_.x_theta * b;
  const double kh = m * std::pow(cfg_.sigma * cfg_.omega_theta, 2), kth = Iea * std::pow(cfg_.omega_theta, 2);
  Ms_ << m, -Sth, -Sth, Iea;
  Ks_ << kh, 0.0, 0.0, kth;
  Cs_ << 2.0 * cfg_.damping_ratio * std::sqrt(kh * m), 0.0, 0.0,
      2.0 * cfg_.damping_ratio * std::sqrt(kth * Iea);

  // Lattice: vortex of panel i at x_i + Δx/4, collocation at x_i + 3Δx/4, TE ring rear at c + off.
  const double off = cfg_.katz_plotkin_shedding ? cfg_.shed_offset * V_ * dt_ : 0.25 * dx;
  Eigen::VectorXd xv(M), xc(M), rear(M), Au(M), xu(M);
  for (int i = 0; i < M; ++i) {
    xv(i) = i * dx + 0.25 * dx;
    xc(i) = i * dx + 0.75 * dx;
  }
  for (int i = 0; i < M; ++i) {
    rear(i) = i + 1 < M ? xv(i + 1) : c + off;
    const double r = std::min(rear(i), c);
    Au(i) = r - xv(i);  // ring length clipped to the chord (per unit span)
    xu(i) = 0.5 * (xv(i) + r);
  }
  Eigen::MatrixXd Ab(M, M), Aw(M, Mw);
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < M; ++i) Ab(j, i) = unitUpwash(xc(j), xv(i)) - unitUpwash(xc(j), rear(i));
    for (int l = 0; l < Mw; ++l) {
      const double front = c + off + l * V_ * dt_;
      const bool semi_infinite = cfg_.far_last && l == Mw - 1;
      Aw(j, l) = unitUpwash(xc(j), front) - (semi_infinite ? 0.0 : unitUpwash(xc(j), front + V_ * dt_));
    }
  }
  // γ = Dch Γ_b (docs/plant.md §2.4 γ_i = Γ_i − Γ_{i−1}).
  Eigen::MatrixXd Dch = Eigen::MatrixXd::Identity(M, M);
  for (int i = 1; i < M; ++i) Dch(i, i - 1) = -1.0;
  // Modal displacement of q = [h, θ]: z = h − (x − x_ea)θ.
  auto Phi = [&](const Eigen::VectorXd& x) {
    Eigen::MatrixXd P(2, x.size());
    P.row(0).setOnes();
    P.row(1) = -(x.array() - x_ea).matrix().transpose();
    return P;
  };
  const Eigen::MatrixXd QG = rho * V_ * Phi(xv) * Dch;                 // quasi-steady generalised force
  const Eigen::MatrixXd Qd = (rho / dt_) * Phi(xu) * Au.asDiagonal();  // unsteady, × (Γ_k+1 − Γ_k)
  // Upwash operators (docs/plant.md §3): V(α+θ) − ḣ + (x − x_ea)θ̇ + 1(x>x_h)[Vβ + (x − x_h)β̇] (plain flap),
  // V g'β + c g β̇ (morph).
  Eigen::MatrixXd Wq = Eigen::MatrixXd::Zero(M, 2), Wv(M, 2), Wu = Eigen::MatrixXd::Zero(M, 2),
                  Wud = Eigen::MatrixXd::Zero(M, 2);
  for (int j = 0; j < M; ++j) {
    Wq(j, 1) = V_;
    Wv(j, 0) = -1.0;
    Wv(j, 1) = xc(j) - x_ea;
    Wu(j, 0) = V_;
    const double xi = xc(j) / c, xih = cfg_.hinge;
    if (xc(j) > x_h) {
      if (cfg_.flap == FlapShape::plain) {
        Wu(j, 1) = V_;
        Wud(j, 1) = xc(j) - x_h;
      } else {
        Wu(j, 1) = V_ * 2.0 * (xi - xih) / (1.0 - xih);
        Wud(j, 1) = c * (xi - xih) * (xi - xih) / (1.0 - xih);
      }
    }
  }
  // σ weights: S = P_u diag(ρ A^u), rows lift and moment about x_ref.
  Eigen::MatrixXd S(2, M);
  S.row(0) = rho * Au.transpose();
  S.row(1) = -(rho * Au.array() * (xu.array() - x_ref)).matrix().transpose();

  // Descriptor (docs/plant.md §2.5).
  const Eigen::Index nx = cfg_.stateSize(), iq = 0, iv = 2, ia = 4, iw = 6, ib = 6 + Mw, is = 6 + Mw + M;
  auto& E = desc_.E;
  auto& F = desc_.F;
  E.setZero(nx, nx);
  F.setZero(nx, nx);
  desc_.G.setZero(nx, 2);
  desc_.H.setZero(nx, 2);
  const Eigen::Matrix2d I2 = Eigen::Matrix2d::Identity();
  const double h = dt_;
  if (cfg_.rigid) {
    E.block(iq, iq, 6, 6).setIdentity();  // q = v = a = 0 from k = 1 on (and in the steady state)
  } else {
    E.block(iq, iq, 2, 2) = I2;
    E.block(iq, ia, 2, 2) = -0.25 * h * h * I2;
    F.block(iq, iq, 2, 2) = I2;
    F.block(iq, iv, 2, 2) = h * I2;
    F.block(iq, ia, 2, 2) = 0.25 * h * h * I2;
    E.block(iv, iv, 2, 2) = I2;
    E.block(iv, ia, 2, 2) = -0.5 * h * I2;
    F.block(iv, iv, 2, 2) = I2;
    F.block(iv, ia, 2, 2) = 0.5 * h * I2;
    E.block(ia, iq, 2, 2) = Ks_;
    E.block(ia, iv, 2, 2) = Cs_;
    E.block(ia, ia, 2, 2) = Ms_;
    E.block(ia, ib, 2, M) = -(QG + Qd);
    F.block(ia, ib, 2, M) = -Qd;
  }
  // Wake shift register: first ring takes the TE bound ring, rows shift, the oldest is discarded.
  E.block(iw, iw, Mw, Mw).setIdentity();
  F(iw, ib + M - 1) = 1.0;
  for (int l = 1; l < Mw; ++l) F(iw + l, iw + l - 1) = 1.0;
  // No penetration at k+1: A_b Γ_b + A_w Γ_w + W_q q + W_v v = −(W_u + W_ud/dt) u_{k+1} + (W_ud/dt) u_k.
  E.block(ib, ib, M, M) = Ab;
  E.block(ib, iw, M, Mw) = Aw;
  E.block(ib, iq, M, 2) = Wq;
  E.block(ib, iv, M, 2) = Wv;
  desc_.G.block(ib, 0, M, 2) = Wud / h;
  desc_.H.block(ib, 0, M, 2) = -(Wu + Wud / h);
  E.block(is, is, 2, 2) = I2;
  F.block(is, ib, 2, M) = S;

  // Outputs: C_L = [ρVΣγ + (SΓ_k − σ_k)_L/dt]/(q∞c), C_m = [−Σ f^qs(x_v − x_ref) + (SΓ_k − σ_k)_m/dt]/(q∞c²).
  const double qinf = 0.5 * rho * V_ * V_;
  C_.setZero(4, nx);
  C_(0, iq) = 1.0;
  C_(1, iq + 1) = 1.0;
  C_.block(2, ib, 1, M) =
      (rho * V_ * Eigen::RowVectorXd(Eigen::RowVectorXd::Ones(M) * Dch) + S.row(0) / h) / (qinf * c);
  C_(2, is) = -1.0 / (h * qinf * c);
  C_.block(3, ib, 1, M) =
      (-rho * V_ * Eigen::RowVectorXd((xv.array() - x_ref).matrix().transpose() * Dch) + S.row(1) / h) /
      (qinf * c * c);
  C_(3, is + 1) = -1.0 / (h * qinf * c * c);

  Eigen::PartialPivLU<Eigen::MatrixXd> lu(E);
  lin_.A = lu.solve(F);
  lin_.B = lu.solve(desc_.G);
  lin_.R = lu.solve(desc_.H);
  lin_.C = C_;
  lin_.D = Eigen::MatrixXd::Zero(4, 2);
  lin_.P = Eigen::MatrixXd::Zero(4, 2);
}

Trajectory TypicalSection::simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                                    const Eigen::Ref<const Eigen::VectorXd>& x0) const {
  if (U.rows() != kNumInputs)
    throw InputError("typical section inputs: " + std::to_string(U.rows()) +
                     " rows, expected 2 (alpha, beta)");
  if (U.cols() < 1) throw InputError("typical section inputs: no samples");
  const Eigen::Index n = nx();
  if (x0.size() != 0 && x0.size() != n)
    throw InputError("typical section x0: " + std::to_string(x0.size()) +
                     " entries, expected n_x = " + std::to_string(n));
  Trajectory t;
  t.u = U;
  t.x.resize(n, U.cols());
  if (x0.size() == 0)
    t.x.col(0).setZero();
  else
    t.x.col(0) = x0;
  for (Eigen::Index k = 0; k + 1 < U.cols(); ++k)
    t.x.col(k + 1) = lin_.A * t.x.col(k) + lin_.B * U.col(k) + lin_.R * U.col(k + 1);
  t.y = C_ * t.x;
  return t;
}

Eigen::VectorXd TypicalSection::steadyState(const Eigen::Ref<const Eigen::VectorXd>& u) const {
  if (u.size() != kNumInputs)
    throw InputError("steadyState: u has " + std::to_string(u.size()) + " entries, expected 2");
  const Eigen::MatrixXd EF = desc_.E - desc_.F;
  return EF.fullPivLu().solve((desc_.G + desc_.H) * u);
}

Eigen::MatrixXd TypicalSection::staticGain() const {
  const Eigen::MatrixXd EF = desc_.E - desc_.F;
  return C_ * EF.fullPivLu().solve(desc_.G + desc_.H);
}

Eigen::VectorXcd TypicalSection::eigenvalues() const {
  Eigen::EigenSolver<Eigen::MatrixXd> es(lin_.A, false);
  return es.eigenvalues();
}

void TypicalSectionFlutterOptions::validate() const {
  if (!(v_min > 0.0)) throw OptionError("v_min", num(v_min), "must be > 0");
  if (!(v_max > v_min)) throw OptionError("v_max", num(v_max), "must be > v_min");
  if (!(v_step > 0.0)) throw OptionError("v_step", num(v_step), "must be > 0");
  if (!(tolerance > 0.0)) throw OptionError("tolerance", num(tolerance), "must be > 0");
}

std::string TypicalSectionFlutterResult::summary() const {
  if (!found) return "typical section: no flutter in the search interval";
  return "typical section flutter: V = " + num(speed) + " m/s, omega = " + num(frequency) + " rad/s";
}

namespace {
// Largest continuous growth rate Re s among oscillatory roots, and its frequency.
std::pair<double, double> criticalRoot(const TypicalSectionConfig& cfg, double V) {
  TypicalSection p(cfg, V);
  const Eigen::VectorXcd lam = p.eigenvalues();
  double g = -1e300, w = 0.0;
  for (Eigen::Index i = 0; i < lam.size(); ++i) {
    const double ang = std::abs(std::arg(lam(i)));
    if (ang < 1e-9 || ang > M_PI - 0.05 || std::abs(lam(i)) < 1e-12) continue;
    const double gr = std::log(std::abs(lam(i))) / p.dt();
    if (gr > g) {
      g = gr;
      w = ang / p.dt();
    }
  }
  return {g, w};
}
}  // namespace

TypicalSectionFlutterResult typicalSectionFlutter(const TypicalSectionConfig& cfg,
                                                  const TypicalSectionFlutterOptions& opt) {
  opt.validate();
  TypicalSectionFlutterResult r;
  double vlo = opt.v_min, glo = criticalRoot(cfg, vlo).first;
  for (double v = opt.v_min + opt.v_step; v <= opt.v_max + 1e-12; v += opt.v_step) {
    const double g = criticalRoot(cfg, v).first;
    if (glo < 0.0 && g >= 0.0) {
      double a = vlo, b = v;
      while (b - a > opt.tolerance) {
        const double mid = 0.5 * (a + b);
        (criticalRoot(cfg, mid).first < 0.0 ? a : b) = mid;
      }
      r.found = true;
      r.speed = 0.5 * (a + b);
      r.frequency = criticalRoot(cfg, r.speed).second;
      return r;
    }
    vlo = v;
    glo = g;
  }
  return r;
}

}  // namespace snaprom
