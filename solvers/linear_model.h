#pragma once
// Exact discrete-time descriptor-derived linear operators of a full-order solver (docs/plant.md §2.5):
//   x_{k+1} = A x_k + B u_k + R u_{k+1},   y_k = C x_k + D u_k + P u_{k+1}.
// The predictor-removed twin h_k = x_k − R u_k (Franklin & Powell; SHARPy remove_predictor) is
//   h_{k+1} = A h_k + (A R + B) u_k,   y_k = C h_k + (C R + D) u_k + P u_{k+1}   (R = 0 in the twin).
#include <Eigen/Dense>

#include "core/linear_model.h"

namespace snaprom {
// docs/plant.md §2.5 predictor removal (P is carried over unchanged).
LinearModel predictorRemoved(const LinearModel& m);

}  // namespace snaprom
