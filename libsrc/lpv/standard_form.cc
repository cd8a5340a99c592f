#include "lpv/standard_form.h"

#include <sstream>

#include "core/error.h"
#include "lpv/interpolation.h"

namespace snaprom {

const char* toString(StandardFormVariant v) {
  return v == StandardFormVariant::standard ? "standard" : "advanced_input";
}

StandardFormVariant standardFormVariantFromString(const std::string& s) {
  if (s == "standard") return StandardFormVariant::standard;
  if (s == "advanced_input") return StandardFormVariant::advanced_input;
  throw OptionError("variant", s, "expected standard or advanced_input");
}

Eigen::VectorXd StandardFormResult::initialState(const Eigen::Ref<const Eigen::VectorXd>& z0,
                                                 const Eigen::Ref<const Eigen::VectorXd>& ut0) const {
  const Eigen::Index nu = B.cols(), nz = variant == StandardFormVariant::standard ? A.rows() : A.rows() - nu;
  if (z0.size() != nz)
    throw InputError("state space: z_0 has " + std::to_string(z0.size()) +
                     " entries, n_z = " + std::to_string(nz));
  if (ut0.size() != nu)
    throw InputError("state space: u_0 has " + std::to_string(ut0.size()) +
                     " entries, n_u = " + std::to_string(nu));
  Eigen::VectorXd xi = z0;
  if (L.size() > 0) xi.noalias() -= L * ut0;  // ξ_0 = z_0 − L ũ_0
  if (variant == StandardFormVariant::standard) return xi;
  Eigen::VectorXd zeta(nz + nu);
  zeta << xi, ut0;
  return zeta;
}

std::string StandardFormResult::summary() const {
  std::ostringstream os;
  os << "standard form (" << toString(variant) << "): " << A.rows() << " states, " << B.cols() << " inputs, "
     << C.rows() << " outputs, " << (dt > 0 ? "dt = " + std::to_string(dt) : std::string("continuous time"));
  if (P.size() > 0) os << "; ||P||_2 = " << p_norm << (exact ? "" : " (dropped)");
  for (const auto& w : warnings) os << "\n  warning [" << w.code << "]: " << w.message;
  return os.str();
}

StandardFormResult standardForm(const LocalModel& m, double dt, const StandardFormOptions& options) {
  options.validate();
  StandardFormResult r;
  r.variant = options.variant;
  r.dt = dt;
  r.ubar = m.ubar;
  r.ybar = m.ybar;
  const Eigen::Index nz = m.nz(), nu = m.nu(), ny = m.ny();
  const bool alg = m.algebraic();
  Eigen::MatrixXd B = m.G, D = m.D;
  if (alg) {
    if (dt == 0.0) throw InputError("state space: a continuous-time model (dt = 0) has algebraic L, P terms");
    r.L = m.L;
    r.P = m.P;
    B.noalias() += m.F * m.L;  // B' = G + F L
    D.noalias() += m.H * m.L;  // D' = D + H L
    r.p_norm = m.P.size() > 0 ? Eigen::JacobiSVD<Eigen::MatrixXd>(m.P).singularValues()(0) : 0.0;
  }
  if (options.variant == StandardFormVariant::standard) {
    r.A = m.F;
    r.B = std::move(B);
    r.C = m.H;
    r.D = std::move(D);
    if (r.p_norm > 0) {
      r.exact = false;
      std::ostringstream os;
      os << "the P u~_{k+1} term (||P||_2 = " << r.p_norm
         << ") has no causal standard form and was dropped: outputs differ by P u~_{k+1}; "
            "variant advanced_input is exact";
      r.warnings.push_back({"p_dropped", os.str()});
    }
    return r;
  }
  r.A = Eigen::MatrixXd::Zero(nz + nu, nz + nu);
  r.A.topLeftCorner(nz, nz) = m.F;
  r.A.topRightCorner(nz, nu) = B;
  r.B = Eigen::MatrixXd::Zero(nz + nu, nu);
  r.B.bottomRows(nu).setIdentity();
  r.C.resize(ny, nz + nu);
  r.C << m.H, D;
  r.D = alg ? m.P : Eigen::MatrixXd::Zero(ny, nu);
  return r;
}

StandardFormResult standardForm(const LpvModel& model, const Eigen::Ref<const Eigen::VectorXd>& rho,
                                const StandardFormOptions& options) {
  options.validate();
  if (rho.size() != model.grid.dimension())
    throw InputError("state space: rho has " + std::to_string(rho.size()) +
                     " entries, the model has n_rho = " + std::to_string(model.grid.dimension()));
  if (!rho.allFinite()) throw InputError("state space: non-finite rho");
  const bool bank = model.method == "admdc" || model.method == "dmdc";
  if (bank) {
    const Eigen::Index j = model.grid.find(rho);
    if (j < 0) {
      std::ostringstream os;
      os << "state space: rho = " << rho.transpose() << " is not a grid point of this " << model.method
         << " bank; its local models share no state and must not be interpolated (seed 003 Sec. 2.2)";
      throw InputError(os.str());
    }
    StandardFormResult r = standardForm(model.points[static_cast<std::size_t>(j)], model.dt, options);
    r.rho = model.grid.point(j);
    return r;
  }
  OutOfGrid policy = model.out_of_grid;
  switch (options.out_of_grid) {
    case StandardFormOptions::Policy::model:
      break;
    case StandardFormOptions::Policy::error:
      policy = OutOfGrid::error;
      break;
    case StandardFormOptions::Policy::clamp:
      policy = OutOfGrid::clamp;
      break;
    case StandardFormOptions::Policy::extrapolate:
      policy = OutOfGrid::extrapolate;
      break;
  }
  const LpvInterpolator interp(model);
  LocalModel m;
  const bool outside = interp.evaluate(rho, m, policy);
  StandardFormResult r = standardForm(m, model.dt, options);
  r.rho = rho;
  r.outside = outside;
  if (outside)
    r.warnings.push_back(
        {"outside_grid", std::string("rho lies outside the grid (") + toString(policy) + ")"});
  return r;
}

}  // namespace snaprom
