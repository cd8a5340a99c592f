#pragma once
// One regressor fitted over a range of orders on (a subset of) a dataset's grid, and the uniform
// prediction interface the studies need: an LPV model (IOROM, BMD) is simulated by seed 003
// eq. (20); the aDMDc / DMDc bank runs its local models in parallel and interpolates lifted states
// (it is not an LPV model — seed 003 Sec. 2.2).
#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/progress.h"
#include "gramian/gramian_factors.h"
#include "lpv/lpv_model.h"
#include "rom/admdc.h"
#include "rom/bmd.h"
#include "rom/dmdc.h"
#include "rom/iorom.h"
#include "rom/rom_common.h"

namespace snaprom {

enum class Method { dmdc, admdc, iorom, bmd };
const char* toString(Method m);
Method methodFromString(const std::string& s);  // dmdc|admdc|iorom|bmd
std::vector<Method> methodsFromList(const std::string& comma_separated);
// Display name for reports: "bmd" → "BMD", "iorom" → "IOROM", "admdc" → "aDMDc", "dmdc" → "DMDc"
// (anything else unchanged).
std::string methodLabel(const std::string& method);

struct MethodOptions {
  DmdcOptions dmdc;  // dmdc (algebraic forced off) and admdc (algebraic as set, default on)
  IoromOptions iorom;
  BmdOptions bmd;
  BankInterpolation bank_interpolation = BankInterpolation::linear;
  void validate() const;
};

struct StudyModel {
  Method method = Method::bmd;
  int order = 0;
  std::shared_ptr<const LpvModel> lpv;    // iorom, bmd
  std::shared_ptr<const AdmdcBank> bank;  // dmdc, admdc
  RomResult result;
};

struct MethodSweep {
  Method method = Method::bmd;
  std::vector<int> orders;         // the orders actually fitted (infeasible ones dropped)
  std::vector<StudyModel> models;  // same order as `orders`
  double fit_seconds = 0.0;        // whole sweep
  Warnings warnings;
};

// Fits `method` for every order (orders above the data's rank are dropped with a warning).
// `gramians` (one per point of `data`) is required for BMD.
MethodSweep fitMethodSweep(Method method, const RomData& data, const std::vector<GramianFactors>* gramians,
                           const std::vector<int>& orders, const MethodOptions& options);

struct Prediction {
  Eigen::MatrixXd y;              // n_y × N
  double seconds_per_step = 0.0;  // wall time of the simulation / N
  Eigen::Index outside_samples = 0;
  Warnings warnings;
};

// Predicts the outputs for inputs u (n_u × N) along rho (n_rho × N). `x0` (optional, n_x) is the
// recorded initial state: LPV models start from z_0 = W(ρ_0)ᵀ(x_0 − x̄) (or Vᵀ…), banks from z = 0
// (their members have no common state). Samples outside the grid are clamped (counted).
Prediction predict(const StudyModel& model, const Eigen::Ref<const Eigen::MatrixXd>& rho,
                   const Eigen::Ref<const Eigen::MatrixXd>& u, const Eigen::VectorXd* x0 = nullptr);

}  // namespace snaprom
