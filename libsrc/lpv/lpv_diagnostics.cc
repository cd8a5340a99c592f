#include "lpv/lpv_diagnostics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "core/error.h"

namespace snaprom {

void LpvDiagnosticsOptions::validate() const {
  if (!(stability_tolerance >= 0))
    throw OptionError("stability_tolerance", std::to_string(stability_tolerance), "must be >= 0");
  if (!(jump_warning > 0)) throw OptionError("jump_warning", std::to_string(jump_warning), "must be > 0");
  if (!(angle_warning_deg > 0 && angle_warning_deg <= 90))
    throw OptionError("angle_warning_deg", std::to_string(angle_warning_deg), "must be in (0, 90]");
}

double NeighbourDiagnostics::maxJump() const {
  return relative_jump.empty() ? 0.0 : *std::max_element(relative_jump.begin(), relative_jump.end());
}

Eigen::VectorXd principalAngles(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B) {
  if (A.rows() != B.rows())
    throw InputError("principal angles: subspaces in R^" + std::to_string(A.rows()) + " and R^" +
                     std::to_string(B.rows()));
  const Eigen::MatrixXd Qa =
      Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ() * Eigen::MatrixXd::Identity(A.rows(), A.cols());
  const Eigen::MatrixXd Qb =
      Eigen::HouseholderQR<Eigen::MatrixXd>(B).householderQ() * Eigen::MatrixXd::Identity(B.rows(), B.cols());
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(Qa.transpose() * Qb).singularValues();
  Eigen::VectorXd ang(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) ang(i) = std::acos(std::clamp(s(i), -1.0, 1.0)) * 180.0 / M_PI;
  std::sort(ang.data(), ang.data() + ang.size());
  return ang;
}

namespace {

double relJump(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.size() == 0 || b.size() == 0) return 0.0;
  const double s = std::max(a.norm(), b.norm());
  return s > 0 ? (a - b).norm() / s : 0.0;
}

std::string rhoString(const Eigen::VectorXd& r) {
  std::ostringstream os;
  for (Eigen::Index i = 0; i < r.size(); ++i) os << (i ? ", " : "") << r(i);
  return os.str();
}

}  // namespace

LpvDiagnostics diagnose(const LpvModel& m, const LpvDiagnosticsOptions& o) {
  o.validate();
  m.validate();
  LpvDiagnostics d;
  ScopedTimer timer(d.timings, "diagnose");
  const bool discrete = m.dt > 0;
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    const LocalModel& p = m.points[j];
    PointDiagnostics pd;
    pd.index = static_cast<Eigen::Index>(j);
    pd.rho = m.grid.point(pd.index);
    Eigen::EigenSolver<Eigen::MatrixXd> es(p.F, false);
    if (es.info() != Eigen::Success)
      throw NumericalError("eigenvalues of F at point " + m.pointId(pd.index) + " failed");
    std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + p.nz());
    std::sort(ev.begin(), ev.end(), [](auto x, auto y) {
      return std::abs(x) != std::abs(y) ? std::abs(x) > std::abs(y) : x.imag() > y.imag();
    });
    pd.poles = Eigen::Map<Eigen::VectorXcd>(ev.data(), static_cast<Eigen::Index>(ev.size()));
    pd.continuous_poles = pd.poles;
    if (discrete)
      for (Eigen::Index i = 0; i < pd.poles.size(); ++i)
        pd.continuous_poles(i) = std::log(pd.poles(i)) / m.dt;
    if (discrete) {
      pd.spectral_radius = pd.poles.size() ? std::abs(pd.poles(0)) : 0.0;
      pd.stable = pd.spectral_radius <= 1.0 + o.stability_tolerance;
    } else {
      pd.spectral_radius = -INFINITY;
      for (Eigen::Index i = 0; i < pd.poles.size(); ++i)
        pd.spectral_radius = std::max(pd.spectral_radius, pd.poles(i).real());
      pd.stable = pd.spectral_radius <= o.stability_tolerance;
    }
    if (!pd.stable) {
      std::ostringstream os;
      os << "local model " << m.pointId(pd.index) << " (rho = " << rhoString(pd.rho)
         << ") is unstable: " << (discrete ? "spectral radius " : "max Re(lambda) ") << pd.spectral_radius;
      d.warnings.push_back({"unstable_local_model", os.str()});
    }
    d.all_stable = d.all_stable && pd.stable;
    d.max_spectral_radius = j == 0 ? pd.spectral_radius : std::max(d.max_spectral_radius, pd.spectral_radius);
    d.points.push_back(std::move(pd));
  }
  // Neighbours: points differing in exactly one coordinate, adjacent along that axis.
  const Eigen::MatrixXd& G = m.grid.points();
  const Eigen::Index ng = G.rows(), nr = G.cols();
  for (Eigen::Index a = 0; a < ng; ++a)
    for (Eigen::Index b = a + 1; b < ng; ++b) {
      Eigen::Index diff = -1, ndiff = 0;
      for (Eigen::Index c = 0; c < nr; ++c)
        if (G(a, c) != G(b, c)) {
          diff = c;
          ++ndiff;
        }
      if (ndiff != 1) continue;
      bool adjacent = true;
      for (Eigen::Index k = 0; k < ng && adjacent; ++k) {
        if (k == a || k == b) continue;
        bool same = true;
        for (Eigen::Index c = 0; c < nr; ++c)
          if (c != diff && G(k, c) != G(a, c)) same = false;
        const double lo = std::min(G(a, diff), G(b, diff)), hi = std::max(G(a, diff), G(b, diff));
        if (same && G(k, diff) > lo && G(k, diff) < hi) adjacent = false;
      }
      if (!adjacent) continue;
      const LocalModel &p = m.points[a], &q = m.points[b];
      NeighbourDiagnostics nd;
      nd.a = a;
      nd.b = b;
      const std::pair<const char*, std::pair<const Eigen::MatrixXd*, const Eigen::MatrixXd*>> mats[] = {
          {"F", {&p.F, &q.F}}, {"G", {&p.G, &q.G}}, {"L", {&p.L, &q.L}},
          {"H", {&p.H, &q.H}}, {"D", {&p.D, &q.D}}, {"P", {&p.P, &q.P}}};
      for (const auto& [name, pq] : mats) {
        if (pq.first->size() == 0) continue;
        nd.names.push_back(name);
        nd.relative_jump.push_back(relJump(*pq.first, *pq.second));
        const std::string n(name);
        if (n == "F" || n == "G" || n == "H" || n == "D") {
          const double s = std::max(pq.first->cwiseAbs().maxCoeff(), pq.second->cwiseAbs().maxCoeff());
          if (s > 0)
            nd.max_entry_jump =
                std::max(nd.max_entry_jump, (*pq.first - *pq.second).cwiseAbs().maxCoeff() / s);
          if (nd.relative_jump.back() > o.jump_warning) {
            std::ostringstream os;
            os << name << " jumps by " << 100 * nd.relative_jump.back() << "% (relative Frobenius) between "
               << m.pointId(a) << " and " << m.pointId(b);
            d.warnings.push_back({"large_jump", os.str()});
          }
        }
      }
      const std::pair<const char*, std::pair<const Eigen::VectorXd*, const Eigen::VectorXd*>> vecs[] = {
          {"zbar", {&p.zbar, &q.zbar}}, {"ubar", {&p.ubar, &q.ubar}}, {"ybar", {&p.ybar, &q.ybar}}};
      for (const auto& [name, pq] : vecs) {
        nd.names.push_back(name);
        nd.relative_jump.push_back(relJump(*pq.first, *pq.second));
      }
      if (p.W.size() > 0 && q.W.size() > 0) {
        nd.principal_angles = principalAngles(p.W, q.W);
        const double mx = nd.principal_angles.size() ? nd.principal_angles.maxCoeff() : 0.0;
        d.max_principal_angle_deg = std::max(d.max_principal_angle_deg, mx);
        if (mx > o.angle_warning_deg) {
          std::ostringstream os;
          os << "test spaces of " << m.pointId(a) << " and " << m.pointId(b)
             << " differ by a principal angle of " << mx << " deg";
          d.warnings.push_back({"test_space_angle", os.str()});
        }
      }
      for (std::size_t i = 0; i < nd.names.size(); ++i)
        if (nd.names[i] != "zbar" && nd.names[i] != "ubar" && nd.names[i] != "ybar")
          d.max_relative_jump = std::max(d.max_relative_jump, nd.relative_jump[i]);
      d.neighbours.push_back(std::move(nd));
    }
  return d;
}

std::string LpvDiagnostics::summary() const {
  std::ostringstream os;
  os.precision(4);
  os << "LPV consistency report: " << points.size() << " points, "
     << (all_stable ? "all local models stable" : "UNSTABLE local models") << ", max spectral radius "
     << max_spectral_radius << ", max relative jump between neighbours " << max_relative_jump;
  if (max_principal_angle_deg > 0)
    os << ", max test-space principal angle " << max_principal_angle_deg << " deg";
  os << "\n  point  rho            radius    slowest poles (discrete | continuous)\n";
  for (const auto& p : points) {
    os << "  " << p.index << "\t" << rhoString(p.rho) << "\t" << p.spectral_radius << (p.stable ? "" : " !")
       << "\t";
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(2, p.poles.size()); ++i)
      os << p.poles(i) << " | " << p.continuous_poles(i) << "  ";
    os << "\n";
  }
  for (const auto& n : neighbours) {
    os << "  " << n.a << "-" << n.b << ": ";
    for (std::size_t i = 0; i < n.names.size(); ++i) os << n.names[i] << " " << n.relative_jump[i] << " ";
    if (n.principal_angles.size()) os << "angle " << n.principal_angles.maxCoeff() << " deg";
    os << "\n";
  }
  for (const auto& w : warnings) os << "  warning [" << w.code << "]: " << w.message << "\n";
  return os.str();
}

}  // namespace snaprom
