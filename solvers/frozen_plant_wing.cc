// FrozenPlant adapter of the 3-D wing (solvers/wing.h).
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "solvers/frozen_plant.h"
#include "solvers/wing.h"

namespace snaprom {
namespace {

class WingFrozen final : public FrozenPlant {
 public:
  WingFrozen(const WingConfig& cfg, double V) : p_(cfg, V) {}
  double speed() const override { return p_.speed(); }
  double dt() const override { return p_.dt(); }
  Eigen::Index nx() const override { return p_.nx(); }
  Eigen::Index nu() const override { return p_.nu(); }
  Eigen::Index ny() const override { return p_.ny(); }
  void step(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& uk,
            const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> xnext) const override {
    p_.step(x, uk, uk1, xnext);
  }
  void stepBatch(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Uk,
                 const Eigen::Ref<const Eigen::MatrixXd>& Uk1,
                 Eigen::Ref<Eigen::MatrixXd> Xn) const override {
    p_.stepBatch(X, Uk, Uk1, Xn);
  }
  void adjointStepBatch(const Eigen::Ref<const Eigen::MatrixXd>& P,
                        Eigen::Ref<Eigen::MatrixXd> Out) const override {
    p_.adjointStepBatch(P, Out);
  }
  Eigen::VectorXd output(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& uk,
                         const Eigen::Ref<const Eigen::VectorXd>& uk1) const override {
    return p_.output(x, uk, uk1);
  }
  PlantMatrices explicitOperators() const override {
    const auto m = p_.explicitOperators();
    return {m.A, m.B, m.R, m.C, m.D, m.P};
  }
  void adjointStep(const Eigen::Ref<const Eigen::VectorXd>& p,
                   Eigen::Ref<Eigen::VectorXd> out) const override {
    p_.adjointStep(p, out);
  }
  Eigen::MatrixXd outputMatrix() const override { return p_.outputMatrix(); }
  double spectralRadius() const override {
    // The REF spectrum has clusters of four near-equal |λ| (sym/antisym pairs of conjugate roots),
    // so ask Arnoldi for four; dense eigenvalues if it does not converge and n_x allows.
    try {
      return std::abs(largestEigenvalues(p_, 4)[0]);
    } catch (const NumericalError&) {
      if (p_.nx() > 5000) throw;
      return eigenAnalysis(p_).spectral_radius;
    }
  }
  std::vector<std::string> stateNames() const override { return p_.stateNames(); }
  std::vector<std::pair<std::string, double>> pointInfo() const override {
    return {{"CL_trim", p_.trim().CL}, {"CDi_trim", p_.trim().CDi}};
  }

 private:
  WingPlant p_;
};

WingConfig parse(const nlohmann::json& j) {
  WingConfig c = (j.is_null() || j.empty()) ? WingConfig{} : WingConfig::fromJson(j);
  c.validate();
  return c;
}

}  // namespace

PlantFamily wingFamily(const nlohmann::json& j) {
  const WingConfig c = parse(j);
  PlantFamily f;
  f.name = "wing";
  f.inputs = WingPlant::inputNames();
  f.outputs = WingPlant::outputNames();
  // docs/plant.md §2.3, §2.6: α and the morphing amplitudes in rad, body rates in rad/s; η₁ is a modal
  // amplitude of mass-normalised modes (kg^0.5 m), the tip deflection in m, coefficients are 1.
  f.input_units = {"rad", "rad/s", "rad/s", "rad/s", "rad", "rad"};
  f.output_units = {"kg^0.5 m", "1", "1", "1", "1", "m"};
  f.mean_chord = c.chord;
  f.dt = c.cfl_one ? 0.0 : c.dt;
  f.nx = c.stateSize();
  f.config_json = c.toJson().dump();
  return f;
}

std::unique_ptr<FrozenPlant> makeWingPlant(const nlohmann::json& j, double speed) {
  return std::make_unique<WingFrozen>(parse(j), speed);
}

}  // namespace snaprom
