#include "linalg/rank_selection.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace snaprom {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  std::ostringstream os;
  os.precision(8);
  os << v;
  return os.str();
}

void checkBeta(double beta, const char* who) {
  if (!(beta > 0.0 && beta <= 1.0))
    throw InputError(std::string(who) + ": beta = " + num(beta) + " must be in (0, 1]");
}

// Marchenko–Pastur density in the variable θ ∈ [0, π] with x = a + (b − a)(1 − cos θ)/2, which removes
// the square-root endpoint behaviour: f(x) dx = ((b−a)/2)² sin²θ / (2πβ x) dθ.
struct MpIntegrand {
  double a, b, beta;
  double operator()(double th) const {
    const double c = std::cos(th);
    const double x = a + 0.5 * (b - a) * (1.0 - c);
    const double w = 0.25 * (b - a) * (b - a);
    if (a == 0.0) return w * 2.0 * (1.0 + c) / (b * 2.0 * kPi * beta);  // sin²θ / x = 2(1 + cos θ)/b
    return w * (1.0 - c) * (1.0 + c) / (2.0 * kPi * beta * x);
  }
};

double simpson(double l, double r, double fl, double fm, double fr) {
  return (r - l) / 6.0 * (fl + 4.0 * fm + fr);
}

// Adaptive Simpson with Richardson correction; tol absolute.
double adaptive(const MpIntegrand& f, double l, double r, double fl, double fm, double fr, double whole,
                double tol, int depth) {
  const double m = 0.5 * (l + r), lm = 0.5 * (l + m), rm = 0.5 * (m + r);
  const double flm = f(lm), frm = f(rm);
  const double left = simpson(l, m, fl, flm, fm), right = simpson(m, r, fm, frm, fr);
  const double delta = left + right - whole;
  if (depth <= 0 || std::abs(delta) <= 15.0 * tol) return left + right + delta / 15.0;
  return adaptive(f, l, m, fl, flm, fm, left, 0.5 * tol, depth - 1) +
         adaptive(f, m, r, fm, frm, fr, right, 0.5 * tol, depth - 1);
}

double integrate(const MpIntegrand& f, double l, double r) {
  if (r <= l) return 0.0;
  const double fl = f(l), fr = f(r), fm = f(0.5 * (l + r));
  return adaptive(f, l, r, fl, fm, fr, simpson(l, r, fl, fm, fr), 1e-13, 30);
}

}  // namespace

double gavishDonohoLambda(double beta) {
  checkBeta(beta, "gavishDonohoLambda");
  return std::sqrt(2.0 * (beta + 1.0) +
                   8.0 * beta / ((beta + 1.0) + std::sqrt(beta * beta + 14.0 * beta + 1.0)));
}

double marchenkoPasturMedian(double beta) {
  checkBeta(beta, "marchenkoPasturMedian");
  const double sb = std::sqrt(beta);
  const MpIntegrand f{(1.0 - sb) * (1.0 - sb), (1.0 + sb) * (1.0 + sb), beta};
  // Bisection on θ for CDF(θ) = 1/2 (the CDF is increasing in θ). The total mass is 1 analytically;
  // normalising by the computed total removes the quadrature's global error.
  const double total = integrate(f, 0.0, kPi);
  double lo = 0.0, hi = kPi;
  for (int it = 0; it < 64 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (integrate(f, 0.0, mid) / total < 0.5)
      lo = mid;
    else
      hi = mid;
  }
  const double th = 0.5 * (lo + hi);
  return f.a + 0.5 * (f.b - f.a) * (1.0 - std::cos(th));
}

double gavishDonohoOmega(double beta) {
  return gavishDonohoLambda(beta) / std::sqrt(marchenkoPasturMedian(beta));
}

double gavishDonohoOmegaApprox(double beta) {
  checkBeta(beta, "gavishDonohoOmegaApprox");
  return 0.56 * beta * beta * beta - 0.95 * beta * beta + 1.82 * beta + 1.43;
}

void RankSelectionOptions::validate() const {
  if (fixed_rank < 0) throw OptionError("fixed_rank", std::to_string(fixed_rank), "must be >= 0");
  if (!(energy_fraction > 0.0 && energy_fraction <= 1.0))
    throw OptionError("energy_fraction", num(energy_fraction), "must be in (0, 1]");
  if (rule == Rule::kGavishDonohoKnownNoise && !(noise_sigma > 0.0 && std::isfinite(noise_sigma)))
    throw OptionError("noise_sigma", num(noise_sigma), "must be finite and > 0 for the known-noise rule");
  if (!(hsv_fraction >= 0.0 && hsv_fraction < 1.0))
    throw OptionError("hsv_fraction", num(hsv_fraction), "must be in [0, 1)");
  if (!(beta_value >= 0.0 && beta_value <= 1.0))
    throw OptionError("beta_value", num(beta_value), "must be in [0, 1] (0: from `beta`)");
  if (min_rank < 0) throw OptionError("min_rank", std::to_string(min_rank), "must be >= 0");
  if (max_rank < 0) throw OptionError("max_rank", std::to_string(max_rank), "must be >= 0 (0 = no cap)");
  if (max_rank > 0 && max_rank < min_rank)
    throw OptionError("max_rank", std::to_string(max_rank),
                      "must be >= min_rank = " + std::to_string(min_rank));
}

std::string RankSelection::summary() const {
  std::ostringstream os;
  os << "rank " << rank << " by " << rule;
  if (threshold > 0) os << " (threshold " << threshold << ", beta " << beta << ")";
  os << ", energy kept " << energy_kept;
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "]: " << w.message;
  return os.str();
}

RankSelection selectRank(const Eigen::Ref<const Eigen::VectorXd>& sigma, Eigen::Index m, Eigen::Index n,
                         const RankSelectionOptions& options) {
  options.validate();
  using R = RankSelectionOptions::Rule;
  const Eigen::Index p = sigma.size(), kmin = std::min(m, n), kmax = std::max(m, n);
  if (m < 1 || n < 1)
    throw InputError("selectRank: matrix size " + std::to_string(m) + " x " + std::to_string(n));
  if (p > kmin)
    throw InputError("selectRank: " + std::to_string(p) + " singular values given for a " +
                     std::to_string(m) + " x " + std::to_string(n) + " matrix (at most " +
                     std::to_string(kmin) + ")");
  for (Eigen::Index i = 0; i < p; ++i) {
    if (!std::isfinite(sigma(i)) || sigma(i) < 0.0)
      throw InputError("selectRank: singular value " + std::to_string(i) + " = " + num(sigma(i)) +
                       " is negative or not finite");
    if (i > 0 && sigma(i) > sigma(i - 1))
      throw InputError("selectRank: singular values are not decreasing at index " + std::to_string(i) + " (" +
                       num(sigma(i - 1)) + " < " + num(sigma(i)) + ")");
  }
  RankSelection res;
  res.beta = options.beta_value > 0.0                           ? options.beta_value
             : options.beta == RankSelectionOptions::Beta::kOne ? 1.0
                                                                : double(kmin) / double(kmax);
  auto countAbove = [&](double tau) {
    Eigen::Index r = 0;
    while (r < p && sigma(r) > tau) ++r;
    return r;
  };
  const bool partial = p < kmin;
  Eigen::Index r = 0;
  switch (options.rule) {
    case R::kFixed:
      res.rule = "fixed";
      r = options.fixed_rank;
      if (r > p) {
        res.warnings.push_back({"rank_clamped", "rank selection: the fixed rank " + std::to_string(r) +
                                                    " exceeds the " + std::to_string(p) +
                                                    " singular values available; using " +
                                                    std::to_string(p)});
        r = p;
      }
      break;
    case R::kEnergy: {
      res.rule = "energy";
      const double total = sigma.squaredNorm();
      double acc = 0.0;
      while (r < p && acc < options.energy_fraction * total) acc += sigma(r) * sigma(r), ++r;
      if (partial)
        res.warnings.push_back(
            {"partial_spectrum", "rank selection: the energy fraction is measured over the " +
                                     std::to_string(p) + " leading singular values only (of " +
                                     std::to_string(kmin) + ")"});
      break;
    }
    case R::kGavishDonohoKnownNoise:
      res.rule = "gavish_donoho_known";
      res.threshold = gavishDonohoLambda(res.beta) * std::sqrt(double(kmax)) * options.noise_sigma;
      r = countAbove(res.threshold);
      if (partial && r == p)
        res.warnings.push_back({"threshold_below_available",
                                "rank selection: all " + std::to_string(p) +
                                    " singular values computed exceed the Gavish-Donoho threshold " +
                                    num(res.threshold) + "; the rank may be larger"});
      break;
    case R::kGavishDonohoUnknownNoise: {
      res.rule = "gavish_donoho_unknown";
      if (partial)
        throw InputError("selectRank: the unknown-noise Gavish-Donoho rule needs all " +
                         std::to_string(kmin) + " singular values (median), got " + std::to_string(p));
      std::vector<double> v(sigma.data(), sigma.data() + p);
      std::sort(v.begin(), v.end());
      const double median =
          p % 2 ? v[std::size_t(p / 2)] : 0.5 * (v[std::size_t(p / 2 - 1)] + v[std::size_t(p / 2)]);
      res.threshold = gavishDonohoOmega(res.beta) * median;
      r = countAbove(res.threshold);
      break;
    }
    case R::kHsvFraction:
      res.rule = "hsv_fraction";
      res.threshold = p > 0 ? options.hsv_fraction * sigma(0) : 0.0;
      r = countAbove(res.threshold);
      break;
  }
  const Eigen::Index lo = std::min(options.min_rank, p);
  if (r < lo) {
    res.warnings.push_back({"raised_to_min_rank", "rank selection: the " + res.rule + " rule gave rank " +
                                                      std::to_string(r) + ", raised to the minimum " +
                                                      std::to_string(lo)});
    r = lo;
  }
  if (options.max_rank > 0 && r > options.max_rank) {
    res.warnings.push_back({"capped_at_max_rank", "rank selection: the " + res.rule + " rule gave rank " +
                                                      std::to_string(r) + ", capped at the maximum " +
                                                      std::to_string(options.max_rank)});
    r = options.max_rank;
  }
  res.rank = r;
  const double total = sigma.squaredNorm();
  res.energy_kept = total > 0 ? sigma.head(r).squaredNorm() / total : 0.0;
  return res;
}

}  // namespace snaprom
