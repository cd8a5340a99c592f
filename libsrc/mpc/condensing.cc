#include "mpc/condensing.h"

namespace snaprom::internal {

ControlledChannels ControlledChannels::from(const std::vector<int>& controlled, Eigen::Index nu) {
  ControlledChannels c;
  c.list = controlled;
  if (c.list.empty())
    for (int ch = 0; ch < nu; ++ch) c.list.push_back(ch);
  c.mask.assign(static_cast<std::size_t>(nu), 0);
  for (int ch : c.list) c.mask[static_cast<std::size_t>(ch)] = 1;
  return c;
}

void FreeResponseWork::resize(Eigen::Index nz, Eigen::Index nu, Eigen::Index ny) {
  z.setZero(nz);
  zn.setZero(nz);
  du.setZero(nu);
  du_next.setZero(nu);
  y.setZero(ny);
}

}  // namespace snaprom::internal
