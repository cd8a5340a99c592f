#pragma once
// Adaptive Grid Step Size Determination (seed 001 Sec. 3, Algorithm 2, eq. 14): from grid point i,
// skip ahead while the σ-shifted H2 (or H∞) distance of the models stays within δ and keep the last
// point that does; repeat from there. The first and last points are always kept. The paper compares
// ‖G^i − G^{i+k}‖ (criterion `endpoint`); criterion `interpolation` instead requires every dropped point
// to be reproduced within δ by linear interpolation of the aligned modal realization between the kept
// neighbours — what the reduced grid is used for. Both report the interpolation error of every dropped
// point. Input: an aligned grid (modal_alignment.h), or models in one state coordinate system, so that
// interpolation is meaningful.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/grid.h"
#include "mor/modal_alignment.h"

namespace snaprom {

enum class AgssdCriterion { endpoint, interpolation };

struct AgssdOptions {
  double delta = 1.0;  // error bound δ (same units as the norm)
  ModalDistance distance = ModalDistance::h2;
  AgssdCriterion criterion = AgssdCriterion::endpoint;
  // Continuous H2 is infinite for D₁ ≠ D₂: compare the strictly proper parts (with a warning).
  bool ignore_feedthrough = true;
  // > 0: continuous H2 distances over the band |ω| ≤ feedthrough_band rad/s including D
  // (h2NormBandLimited), finite when D varies over the grid; replaces ignore_feedthrough.
  double feedthrough_band = 0.0;
  void validate() const;
};

struct AgssdResult {
  std::vector<Eigen::Index> kept;  // grid indices, increasing, first and last included
  std::vector<Eigen::Index> dropped;
  std::vector<double> interpolation_error;  // per dropped point (same order), σ-shifted norm
  double max_interpolation_error = 0;
  Eigen::Index distance_evaluations = 0;
  Warnings warnings;
  std::string summary() const;
};

AgssdResult agssd(const ModalAlignmentResult& aligned, const Grid& grid, const AgssdOptions& options = {});

// The same on any models that share one state coordinate system, so that entry-wise interpolation of
// (A, B, C, D) is meaningful: linearisations of one simulator (the plant's exact operators, whose states
// are the same panels and modes at every speed), reduced models with one fixed basis V, or an aligned
// modal grid (the overload above, with the alignment's σ). `sigma` shifts the norms (0: plain norms,
// the models must then be stable).
AgssdResult agssd(const std::vector<StateSpace>& models, const Grid& grid, double sigma,
                  const AgssdOptions& options = {});

// σ-shifted distance between two aligned grid models (the whole models, not per mode).
double gridModelDistance(const StateSpace& a, const StateSpace& b, ModalDistance d, double sigma,
                         bool ignore_feedthrough, double feedthrough_band = 0.0);

}  // namespace snaprom
