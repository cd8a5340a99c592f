#pragma once
// Pieces shared by the condensed predictions of an LPV model (mpc/prediction.h) and of the aDMDc
// bank (mpc/bank_prediction.h): the controlled-channel bookkeeping and the free-response recursion
// of seed 003 eq. (20) over the horizon for V = 0,
//   z_k = F_{k−1} z_{k−1} + G_{k−1}(u_{k−1} − ū_{k−1}) + L_{k−1}(u_k − ū_{k−1}) + (z̄_{k−1} − z̄_k),
//   ỹ_k = H_k z_k + D_k(u_k − ū_k) + P_k(u_{k+1} − ū_k),                           k = 0 … N−1,
// (one LPV model along the schedule, or one bank member for every k). No allocation.
#include <Eigen/Dense>
#include <vector>

#include "lpv/local_model.h"

namespace snaprom::internal {

// The decided channels (`controlled`, already validated; all n_u channels when empty) and their mask.
struct ControlledChannels {
  std::vector<int> list;
  std::vector<char> mask;  // n_u entries, 1 for a controlled channel
  Eigen::Index size() const { return static_cast<Eigen::Index>(list.size()); }
  static ControlledChannels from(const std::vector<int>& controlled, Eigen::Index nu);
};

// Workspaces of the free-response recursion (sized once by resize()).
struct FreeResponseWork {
  Eigen::VectorXd z, zn, du, du_next, y;
  void resize(Eigen::Index nz, Eigen::Index nu, Eigen::Index ny);
};

// Runs the recursion above from z_{−1} = z_prev. model(k) (k = −1 … N−1) returns the local model of
// step k, u(k, ch) the absolute input of channel ch at step k (k = −1 … N), want(k) whether ỹ_k is
// needed and emit(k, ỹ_k) receives it (w.y, deviation from ȳ_k).
template <class ModelAt, class InputAt, class Want, class Emit>
void freeResponseRecursion(int N, const Eigen::Ref<const Eigen::VectorXd>& z_prev, ModelAt&& model,
                           InputAt&& u, Want&& want, Emit&& emit, FreeResponseWork& w) {
  const Eigen::Index nu = w.du.size();
  w.z = z_prev;
  for (int k = 0; k < N; ++k) {
    const LocalModel& from = model(k - 1);
    const LocalModel& to = model(k);
    for (Eigen::Index ch = 0; ch < nu; ++ch) {
      w.du(ch) = u(k - 1, ch) - from.ubar(ch);
      w.du_next(ch) = u(k, ch) - from.ubar(ch);
    }
    w.zn.noalias() = from.F * w.z;
    w.zn.noalias() += from.G * w.du;
    if (from.algebraic()) w.zn.noalias() += from.L * w.du_next;
    if (&from != &to) w.zn += from.zbar - to.zbar;
    w.z.swap(w.zn);
    if (!want(k)) continue;
    for (Eigen::Index ch = 0; ch < nu; ++ch) {
      w.du(ch) = u(k, ch) - to.ubar(ch);
      w.du_next(ch) = u(k + 1, ch) - to.ubar(ch);
    }
    w.y.noalias() = to.H * w.z;
    w.y.noalias() += to.D * w.du;
    if (to.algebraic()) w.y.noalias() += to.P * w.du_next;
    emit(k, w.y);
  }
}

}  // namespace snaprom::internal
