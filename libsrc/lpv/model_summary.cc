#include "lpv/model_summary.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <complex>
#include <sstream>

namespace snaprom {

ModelSummary summarizeModel(const ModelFileContent& content) {
  const LpvModel& m = content.lpv;
  ModelSummary s;
  s.kind = content.bank.empty() ? "lpv" : "bank";
  s.method = m.method;
  s.order = content.effectiveOrder();
  s.dt = m.dt;
  s.algebraic = m.algebraic();
  s.interpolation = toString(m.interpolation);
  s.out_of_grid = toString(m.out_of_grid);
  s.created_by = content.created_by;
  s.options_json = m.options_json;
  s.has_basis = m.hasBasis();
  s.nx = m.hasBasis() ? m.V.rows() : 0;
  s.nu = m.nu();
  s.ny = m.ny();
  s.parameter_names = m.grid.parameterNames();
  s.channels = content.channels;
  s.warnings = m.warnings;
  const bool discrete = m.dt > 0.0;
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    const LocalModel& p = m.points[j];
    ModelPointSummary ps;
    ps.id = m.pointId(static_cast<Eigen::Index>(j));
    ps.rho = m.grid.point(static_cast<Eigen::Index>(j));
    if (p.W.size() > 0) s.has_test_spaces = true;
    if (p.F.size() > 0) {
      ps.poles = Eigen::EigenSolver<Eigen::MatrixXd>(p.F, false).eigenvalues();
      std::vector<std::complex<double>> v(ps.poles.data(), ps.poles.data() + ps.poles.size());
      std::sort(v.begin(), v.end(), [discrete](const auto& a, const auto& b) {
        return discrete ? std::abs(a) > std::abs(b) : a.real() > b.real();
      });
      for (std::size_t i = 0; i < v.size(); ++i) ps.poles(static_cast<Eigen::Index>(i)) = v[i];
      ps.stability = discrete ? std::abs(v.front()) : v.front().real();
    }
    ps.stable = p.F.size() == 0 || (discrete ? ps.stability < 1.0 : ps.stability < 0.0);
    ps.hsv = p.hsv;
    ps.diagnostics = p.diagnostics;
    if (!ps.stable) {
      std::ostringstream os;
      os << "point " << ps.id << ": local model unstable ("
         << (discrete ? "spectral radius " : "largest real part of the poles ") << ps.stability << ")";
      s.warnings.push_back({"unstable_local_model", os.str()});
    }
    s.points.push_back(std::move(ps));
  }
  return s;
}

}  // namespace snaprom
