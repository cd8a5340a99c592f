// FrozenPlant adapter of the typical section A2D (solvers/typical_section.h).
#include <nlohmann/json.hpp>

#include "solvers/frozen_plant.h"
#include "solvers/typical_section.h"

namespace snaprom {
namespace {

class TypicalFrozen final : public FrozenPlant {
 public:
  TypicalFrozen(const TypicalSectionConfig& cfg, double V) : p_(cfg, V) {}
  double speed() const override { return p_.speed(); }
  double dt() const override { return p_.dt(); }
  Eigen::Index nx() const override { return p_.nx(); }
  Eigen::Index nu() const override { return TypicalSection::kNumInputs; }
  Eigen::Index ny() const override { return TypicalSection::kNumOutputs; }
  void step(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& uk,
            const Eigen::Ref<const Eigen::VectorXd>& uk1, Eigen::Ref<Eigen::VectorXd> xnext) const override {
    const auto& m = p_.explicitOperators();
    xnext.noalias() = m.A * x + m.B * uk + m.R * uk1;
  }
  Eigen::VectorXd output(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&,
                         const Eigen::Ref<const Eigen::VectorXd>&) const override {
    return p_.outputMatrix() * x;
  }
  PlantMatrices explicitOperators() const override {
    const auto& m = p_.explicitOperators();
    return {m.A, m.B, m.R, m.C, m.D, m.P};
  }
  void adjointStep(const Eigen::Ref<const Eigen::VectorXd>& p,
                   Eigen::Ref<Eigen::VectorXd> out) const override {
    const Eigen::VectorXd t = p_.explicitOperators().A.transpose() * p;
    out = t;
  }
  Eigen::MatrixXd outputMatrix() const override { return p_.outputMatrix(); }
  double spectralRadius() const override {
    const Eigen::VectorXcd lam = p_.eigenvalues();
    return lam.size() ? lam.cwiseAbs().maxCoeff() : 0.0;
  }
  std::vector<std::string> stateNames() const override { return p_.stateNames(); }

 private:
  TypicalSection p_;
};

TypicalSectionConfig parse(const nlohmann::json& j) {
  nlohmann::json k = j.is_object() ? j : nlohmann::json::object();
  if (!k.contains("cfl_one")) k["cfl_one"] = false;  // one dt for the whole dataset
  return TypicalSectionConfig::fromJson(k);
}

}  // namespace

PlantFamily typicalSectionFamily(const nlohmann::json& j) {
  const TypicalSectionConfig c = parse(j);
  PlantFamily f;
  f.name = "typical_section";
  f.inputs = TypicalSection::inputNames();
  f.outputs = TypicalSection::outputNames();
  f.input_units = {"rad", "rad"};           // docs/plant.md §3: α and the flap angle β
  f.output_units = {"m", "rad", "1", "1"};  // h, θ, C_L, C_m
  f.mean_chord = c.chord();
  f.dt = c.cfl_one ? 0.0 : c.dt;
  f.nx = c.stateSize();
  f.config_json = c.toJson().dump();
  return f;
}

std::unique_ptr<FrozenPlant> makeTypicalSectionPlant(const nlohmann::json& j, double speed) {
  return std::make_unique<TypicalFrozen>(parse(j), speed);
}

}  // namespace snaprom
