// Eigen-analysis and flutter search of the wing plant over V (docs/plant.md §5 V6, V7).
#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <sstream>

#include <Spectra/GenEigsSolver.h>

#include "core/error.h"
#include "solvers/wing.h"

namespace snaprom {

WingEigenResult eigenAnalysis(const WingPlant& plant) {
  WingEigenResult r;
  r.speed = plant.speed();
  r.dt = plant.dt();
  const LinearModel m = plant.explicitOperators();
  Eigen::EigenSolver<Eigen::MatrixXd> es(m.A, false);
  if (es.info() != Eigen::Success) throw NumericalError("eigenAnalysis: eigenvalues of A did not converge");
  const Eigen::VectorXcd lam = es.eigenvalues();
  std::vector<Eigen::Index> idx(static_cast<size_t>(lam.size()));
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(),
            [&](Eigen::Index a, Eigen::Index b) { return std::abs(lam[a]) > std::abs(lam[b]); });
  r.lambda.resize(lam.size());
  r.s.resize(lam.size());
  double best = -1e300;
  for (size_t i = 0; i < idx.size(); ++i) {
    const std::complex<double> l = lam[idx[i]];
    r.lambda[static_cast<Eigen::Index>(i)] = l;
    const std::complex<double> s =
        std::abs(l) > 1e-300 ? std::log(l) / r.dt : std::complex<double>(-1e300, 0.0);
    r.s[static_cast<Eigen::Index>(i)] = s;
    if (std::abs(s.imag()) > 1.0 && s.real() > best) {
      best = s.real();
      r.critical_growth = s.real();
      r.critical_frequency = std::abs(s.imag());
      r.critical_damping = -s.real() / std::abs(s);
    }
  }
  r.spectral_radius = lam.size() ? std::abs(r.lambda[0]) : 0.0;
  return r;
}

std::string WingEigenResult::summary() const {
  std::ostringstream os;
  os << "V = " << speed << " m/s, dt = " << dt << " s: spectral radius " << spectral_radius
     << "; least-damped oscillatory root " << critical_frequency << " rad/s ("
     << critical_frequency / (2.0 * 3.14159265358979323846) << " Hz), zeta = " << critical_damping;
  return os.str();
}

namespace {
// Spectra operator concept (rows, cols, perform_op) over the structured step with u = 0.
class StepOperator {
 public:
  using Scalar = double;
  explicit StepOperator(const WingPlant& p) : p_(p), u_(Eigen::VectorXd::Zero(6)) {}
  Eigen::Index rows() const { return p_.nx(); }
  Eigen::Index cols() const { return p_.nx(); }
  void perform_op(const double* in, double* out) const {
    Eigen::Map<const Eigen::VectorXd> x(in, p_.nx());
    Eigen::Map<Eigen::VectorXd> y(out, p_.nx());
    p_.step(x, u_, u_, y);
  }

 private:
  const WingPlant& p_;
  Eigen::VectorXd u_;
};
}  // namespace

Eigen::VectorXcd largestEigenvalues(const WingPlant& plant, int nev) {
  if (nev < 1 || nev > plant.nx() - 3)
    throw OptionError("nev", std::to_string(nev), "must lie in [1, n_x - 3]");
  StepOperator op(plant);
  const Eigen::Index ncv = std::min<Eigen::Index>(plant.nx(), std::max(4 * nev + 20, 40));
  Spectra::GenEigsSolver<StepOperator> es(op, nev, ncv);
  es.init();  // Spectra's fixed-seed start vector: repeatable
  es.compute(Spectra::SortRule::LargestMagn, 5000, 1e-12);
  if (es.info() != Spectra::CompInfo::Successful)
    throw NumericalError("largestEigenvalues: Arnoldi did not converge at V = " +
                         std::to_string(plant.speed()));
  Eigen::VectorXcd lam = es.eigenvalues();
  std::sort(
      lam.data(), lam.data() + lam.size(),
      [](const std::complex<double>& a, const std::complex<double>& b) { return std::abs(a) > std::abs(b); });
  return lam;
}

void FlutterOptions::validate() const {
  if (!(v_min > 0.0)) throw OptionError("v_min", std::to_string(v_min), "must be > 0");
  if (!(v_max > v_min)) throw OptionError("v_max", std::to_string(v_max), "must be > v_min");
  if (!(v_step > 0.0)) throw OptionError("v_step", std::to_string(v_step), "must be > 0");
  if (!(tolerance > 0.0)) throw OptionError("tolerance", std::to_string(tolerance), "must be > 0");
}

namespace {
// max Re s over all roots (the growth rate; > 0 means unstable) and the frequency of that root.
std::pair<double, double> growth(const WingConfig& cfg, double V, bool dense) {
  const WingPlant p(cfg, V);
  const std::complex<double> lam = dense ? eigenAnalysis(p).lambda[0] : largestEigenvalues(p)[0];
  const std::complex<double> s = std::log(lam) / p.dt();
  return {s.real(), std::abs(s.imag())};
}
}  // namespace

FlutterResult flutterSpeed(const WingConfig& cfg, const FlutterOptions& opt) {
  opt.validate();
  cfg.validate();
  FlutterResult r;
  ScopedTimer t(r.timings, "flutter_search");
  double v_prev = opt.v_min;
  auto g_prev = growth(cfg, v_prev, opt.dense);
  r.scan_speed.push_back(v_prev);
  r.scan_growth.push_back(g_prev.first);
  if (g_prev.first > 0.0) {
    r.warnings.push_back({"unstable_at_v_min",
                          "the plant is already unstable at v_min = " + std::to_string(opt.v_min) + " m/s"});
    return r;
  }
  for (double V = opt.v_min + opt.v_step; V <= opt.v_max + 1e-12; V += opt.v_step) {
    const auto g = growth(cfg, V, opt.dense);
    r.scan_speed.push_back(V);
    r.scan_growth.push_back(g.first);
    if (g.first > 0.0) {
      double lo = v_prev, hi = V, glo = g_prev.first, ghi = g.first, fhi = g.second;
      while (hi - lo > opt.tolerance) {
        // regula falsi safeguarded by bisection
        double mid = lo - glo * (hi - lo) / (ghi - glo);
        if (!(mid > lo + 0.1 * (hi - lo) && mid < hi - 0.1 * (hi - lo))) mid = 0.5 * (lo + hi);
        const auto gm = growth(cfg, mid, opt.dense);
        if (gm.first > 0.0) {
          hi = mid;
          ghi = gm.first;
          fhi = gm.second;
        } else {
          lo = mid;
          glo = gm.first;
        }
      }
      r.found = true;
      r.speed = lo - glo * (hi - lo) / (ghi - glo);
      r.frequency = fhi;
      return r;
    }
    v_prev = V;
    g_prev = g;
  }
  r.warnings.push_back(
      {"no_flutter", "no flutter found up to v_max = " + std::to_string(opt.v_max) + " m/s"});
  return r;
}

std::string FlutterResult::summary() const {
  std::ostringstream os;
  if (found)
    os << "flutter at " << speed << " m/s, " << frequency << " rad/s";
  else
    os << "no flutter found";
  for (const auto& w : warnings) os << "; warning " << w.code << ": " << w.message;
  return os.str();
}

}  // namespace snaprom
