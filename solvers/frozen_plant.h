#pragma once
// Plant-neutral view of a full-order solver frozen at one flight speed, used by the dataset
// generator: the step x_{k+1}(x_k, u_k, u_{k+1}), the output y_k(x_k, u_k, u_{k+1}) and, on request,
// the exact explicit operators (docs/plant.md §2.5). Both are linear, so a combination Σ w_j step_j is the
// plant with linearly interpolated matrices (used for the speed-ramp sweeps).
// Implementations: the 3-D wing A3D (frozen_plant_wing.cc) and the typical section A2D.
#include <Eigen/Dense>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace snaprom {

struct PlantMatrices {
  Eigen::MatrixXd A, B, R, C, D, P;
};

class FrozenPlant {
 public:
  virtual ~FrozenPlant() = default;
  virtual double speed() const = 0;
  virtual double dt() const = 0;
  virtual Eigen::Index nx() const = 0;
  virtual Eigen::Index nu() const = 0;
  virtual Eigen::Index ny() const = 0;
  virtual void step(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& uk,
                    const Eigen::Ref<const Eigen::VectorXd>& uk1,
                    Eigen::Ref<Eigen::VectorXd> xnext) const = 0;
  // step() for independent runs side by side (column c = run c), bit-identical to one step per
  // column. Default: that loop; the wing shares each operator column across the batch.
  virtual void stepBatch(const Eigen::Ref<const Eigen::MatrixXd>& X,
                         const Eigen::Ref<const Eigen::MatrixXd>& Uk,
                         const Eigen::Ref<const Eigen::MatrixXd>& Uk1, Eigen::Ref<Eigen::MatrixXd> Xn) const {
    for (Eigen::Index c = 0; c < X.cols(); ++c) step(X.col(c), Uk.col(c), Uk1.col(c), Xn.col(c));
  }
  virtual Eigen::VectorXd output(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& uk,
                                 const Eigen::Ref<const Eigen::VectorXd>& uk1) const = 0;
  virtual PlantMatrices explicitOperators() const = 0;
  // Adjoint step out = Aᵀ p (docs/design.md §4.2 adjoint runs); `out` may alias `p`. The wing applies the
  // structured step transposed (no n_x × n_x matrix).
  virtual void adjointStep(const Eigen::Ref<const Eigen::VectorXd>& p,
                           Eigen::Ref<Eigen::VectorXd> out) const = 0;
  virtual void adjointStepBatch(const Eigen::Ref<const Eigen::MatrixXd>& P,
                                Eigen::Ref<Eigen::MatrixXd> Out) const {
    for (Eigen::Index c = 0; c < P.cols(); ++c) adjointStep(P.col(c), Out.col(c));
  }
  virtual Eigen::MatrixXd outputMatrix() const = 0;  // C (n_y × n_x)
  // ρ(A) from eigenvalues (not an estimate): Arnoldi on the step for the wing, dense for A2D.
  virtual double spectralRadius() const = 0;
  virtual std::vector<std::string> stateNames() const = 0;
  // Free-form scalars worth recording per point (e.g. CL_trim).
  virtual std::vector<std::pair<std::string, double>> pointInfo() const { return {}; }
};

// Static description of a plant family (names, chord) and its factory.
struct PlantFamily {
  std::string name;  // "wing" or "typical_section"
  std::vector<std::string> inputs, outputs, states;
  std::vector<std::string> input_units, output_units;  // SI (docs/plant.md), "1" for coefficients
  double mean_chord = 0.0;                             // c̄ for the reduced frequency f_r = V / c̄
  double dt = 0.0;                                     // sample time (0 when it depends on V, e.g. CFL = 1)
  Eigen::Index nx = 0;
  std::string config_json;  // the plant's own configuration, serialised
};

// The 3-D wing with the given WingConfig JSON (empty object = REF). Throws OptionError.
PlantFamily wingFamily(const nlohmann::json& wing_config);
std::unique_ptr<FrozenPlant> makeWingPlant(const nlohmann::json& wing_config, double speed);

// The typical section with the given TypicalSectionConfig JSON; cfl_one is switched off by default
// here (a dataset needs one dt), dt = 0.006 s.
PlantFamily typicalSectionFamily(const nlohmann::json& config);
std::unique_ptr<FrozenPlant> makeTypicalSectionPlant(const nlohmann::json& config, double speed);

}  // namespace snaprom
