#include "mor/hungarian.h"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace snaprom {

AssignmentResult solveAssignment(const Eigen::Ref<const Eigen::MatrixXd>& cost) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  if (n > m)
    throw InputError("assignment: cost matrix is " + std::to_string(n) + " × " + std::to_string(m) +
                     ", need rows ≤ columns");
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      if (!std::isfinite(cost(i, j)))
        throw InputError("assignment: cost(" + std::to_string(i) + ", " + std::to_string(j) +
                         ") is not finite");
  AssignmentResult res;
  res.row_to_col.assign(static_cast<std::size_t>(n), -1);
  if (n == 0) return res;
  const double inf = std::numeric_limits<double>::infinity();
  // 1-based arrays; column 0 is the virtual start column.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<Eigen::Index> p(m + 1, 0), way(m + 1, 0);
  for (Eigen::Index i = 1; i <= n; ++i) {
    p[0] = i;
    Eigen::Index j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const Eigen::Index i0 = p[j0];
      double delta = inf;
      Eigen::Index j1 = 0;
      for (Eigen::Index j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (Eigen::Index j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const Eigen::Index j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  for (Eigen::Index j = 1; j <= m; ++j)
    if (p[j] != 0) res.row_to_col[p[j] - 1] = j - 1;
  for (Eigen::Index i = 0; i < n; ++i) res.total_cost += cost(i, res.row_to_col[i]);
  return res;
}

}  // namespace snaprom
