// Grid: sorted, no duplicates, linear / multilinear interpolation weights (docs/design.md §2.1, §6).
#include "core/grid.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace snaprom {
namespace {

TEST(Grid, RejectsUnsortedDuplicateAndEmpty) {
  EXPECT_THROW(Grid::fromValues({20, 24, 22}), InputError);
  EXPECT_THROW(Grid::fromValues({20, 22, 22}), InputError);
  EXPECT_THROW(Grid::fromValues({}), InputError);
  EXPECT_THROW(Grid::fromValues({20, std::nan("")}), InputError);
}

TEST(Grid, LinearWeightsReproduceAffineFunctions) {
  const Grid g = Grid::fromValues({20, 22, 30, 50});
  for (double r : {20.0, 21.3, 22.0, 29.99, 41.0, 50.0}) {
    double f = 0, s = 0;
    for (auto [i, w] : g.weights(r)) {
      f += w * (3.0 * g.value(i) - 7.0);
      s += w;
    }
    EXPECT_NEAR(s, 1.0, 1e-15);
    EXPECT_NEAR(f, 3.0 * r - 7.0, 1e-12) << "rho = " << r;
  }
}

TEST(Grid, OutsidePolicies) {
  const Grid g = Grid::fromValues({20, 30});
  EXPECT_THROW(g.weights(19.0), InputError);
  bool out = false;
  auto w = g.weights(35.0, OutOfGrid::clamp, &out);
  EXPECT_TRUE(out);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].first, 1);
  w = g.weights(35.0, OutOfGrid::extrapolate);
  double f = 0;
  for (auto [i, wt] : w) f += wt * g.value(i);
  EXPECT_NEAR(f, 35.0, 1e-12);
}

TEST(Grid, BilinearOnTensorGrid) {
  Eigen::MatrixXd p(6, 2);
  p << 0, 0, 0, 1, 1, 0, 1, 1, 2, 0, 2, 1;
  const Grid g(p);
  ASSERT_TRUE(g.isRectilinear());
  Eigen::Vector2d r(1.5, 0.25);
  double f = 0;
  for (auto [i, w] : g.weights(r)) f += w * (2 * p(i, 0) + 5 * p(i, 1) + p(i, 0) * p(i, 1));
  EXPECT_NEAR(f, 2 * 1.5 + 5 * 0.25 + 1.5 * 0.25, 1e-12);  // bilinear is exact for x·y
  Eigen::MatrixXd q(3, 2);
  q << 0, 0, 0, 1, 1, 0;
  EXPECT_FALSE(Grid(q).isRectilinear());
}

}  // namespace
}  // namespace snaprom
