#pragma once
// Parametric aDMDc (Fonzi, Brunton, Fasel 2020; seed 003 Sec. 2.2): one local (a)DMDc model per grid
// point, each with its own POD basis Û_j. The bank is run in parallel with the same input and the
// lifted states x̂_j = Û_j z_j + x̄_j (and outputs) are interpolated at ρ_k (linear, or the cubic
// spline the authors' code uses). The local models have NO common state basis, so this is NOT an
// LPV model: matrices of neighbouring points must not be interpolated. The LpvModel returned next
// to the bank only stores the local models (for files and diagnostics) and carries the warning
// "not_lpv"; simulate with simulateBank().
#include <Eigen/Dense>
#include <vector>

#include "core/grid.h"
#include "rom/dmdc.h"
#include "rom/rom_common.h"

namespace snaprom {

struct AdmdcBank {
  Grid grid;
  std::vector<DmdcLocal> members;  // one per grid point (Û_j, local model, trims)
  int order = 0;
  bool algebraic = true;
  Eigen::Index nx() const { return members.empty() ? 0 : members.front().Uhat.rows(); }
};

struct AdmdcFit {
  AdmdcBank bank;
  LpvModel model;  // the same local models, method "admdc"; not interpolable (warning not_lpv)
  RomResult result;
};

struct AdmdcSweep {
  std::vector<int> orders;
  std::vector<AdmdcFit> fits;
  Timings timings;  // shared SVDs of Ω and X1 per point
  Warnings warnings;
};

// Bank at options.order (0: Gavish–Donoho on each point's X1; the largest count is used so that
// all members share n_z). Algebraic form by default (options.algebraic).
AdmdcFit fitAdmdc(const RomData& data, const DmdcOptions& options);
// Every order from one pair of SVDs per point (truncations of the largest).
AdmdcSweep fitAdmdcSweep(const RomData& data, const DmdcOptions& options, const std::vector<int>& orders);

enum class BankInterpolation { linear, spline };
const char* toString(BankInterpolation i);
BankInterpolation bankInterpolationFromString(const std::string& s);

struct BankSimulationOptions {
  // linear: the grid's (multi)linear weights; spline: not-a-knot cubic spline in 1-D (MATLAB's
  // `spline`, as the authors' code; parabola for 3 points, line for 2).
  BankInterpolation interpolation = BankInterpolation::linear;
  bool lift_states = false;  // also return the interpolated x̂
  OutOfGrid out_of_grid = OutOfGrid::error;
  // Full-order initial state x_0 (n_x); every member starts at z_j,0 = Û_jᵀ(x_0 − x̄_j), the POD
  // coordinates of x_0 in its own basis. Empty: every member starts at its trim (z_j,0 = 0).
  Eigen::VectorXd initial_state;
};

struct BankSimulationResult {
  Eigen::MatrixXd y;  // n_y × N interpolated outputs ŷ_k = Σ_j w_j(ρ_k) ŷ_{j,k}
  Eigen::MatrixXd x;  // n_x × N interpolated lifted states (when requested)
  Eigen::Index outside_samples = 0;
  Warnings warnings;
};

// Runs every member from z_j,0 = 0 (or options.initial_state) with ũ = u − ū_j; sample k of member j gives
// ŷ_{j,k} = ȳ_j + H z_k + D ũ_k + P ũ_{k+1} and x̂_{j,k} = x̄_j + Û_j z_k, then
// z_{k+1} = F z_k + G ũ_k + L ũ_{k+1} (the input is held after the last sample). With output lag 1
// in the training data, ŷ_k predicts y_{k+1}. rho is n_rho × N (or 1 × 1 for a frozen value), u is
// n_u × N. Throws InputError on size mismatch or ρ outside the grid with out_of_grid = error.
BankSimulationResult simulateBank(const AdmdcBank& bank, const Eigen::Ref<const Eigen::MatrixXd>& rho,
                                  const Eigen::Ref<const Eigen::MatrixXd>& u,
                                  const BankSimulationOptions& options = {});

// Interpolation weights over the grid values at rho (not-a-knot cubic spline; exposed for tests).
Eigen::VectorXd splineWeights(const std::vector<double>& grid_values, double rho);

}  // namespace snaprom
