#pragma once
// What a fitted model is, for a person deciding whether to trust it (`snaprom info MODEL.h5`): method,
// order, grid, sizes, and per grid point the poles of F (eigenvalues; z-plane for dt > 0, s-plane for
// dt = 0), the spectral radius / spectral abscissa, the stored Hankel singular values and diagnostics.
// An aDMDc/DMDc bank is summarised member by member (its points do not share a state).
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "lpv/model_file.h"

namespace snaprom {

struct ModelPointSummary {
  std::string id;
  Eigen::VectorXd rho;
  Eigen::VectorXcd poles;  // eigenvalues of F, sorted by decreasing modulus (dt > 0) or real part
  double stability = 0.0;  // spectral radius (dt > 0) or spectral abscissa max Re (dt = 0)
  bool stable = false;     // < 1 (dt > 0) or < 0 (dt = 0)
  Eigen::VectorXd hsv;     // stored Hankel singular values (may be empty)
  std::map<std::string, double> diagnostics;
};

struct ModelSummary {
  std::string kind;  // "lpv" (points share one reduced state) or "bank" (aDMDc/DMDc, not interpolated)
  std::string method, interpolation, out_of_grid, created_by, options_json;
  int order = 0;
  double dt = 0.0;
  bool algebraic = false, has_basis = false, has_test_spaces = false;
  Eigen::Index nx = 0, nu = 0, ny = 0;  // nx = rows of the basis (0 without one)
  std::vector<std::string> parameter_names;
  ModelChannels channels;  // names and units of inputs, outputs and parameters as stored (may be empty)
  std::vector<ModelPointSummary> points;
  Warnings warnings;  // unstable points, stored model warnings
};

ModelSummary summarizeModel(const ModelFileContent& content);

}  // namespace snaprom
