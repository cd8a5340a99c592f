// BMD's Hankel stage takes the leading vectors from the factorization the HSVs came from
// (GramianFactors::hankel) instead of reducing H = L_cᵀ L_o again. Both routes must give the same
// projection: same HSVs and, since V and W_j are fixed only up to the sign of each singular vector
// and the choice of basis, the same basis-invariant oblique projector V W_jᵀ; WᵀV = I either way.
#include <gtest/gtest.h>

#include <cstdint>

#include "gramian/detail/dense_numerics.h"
#include "gramian/model_gramian.h"
#include "linalg/gaussian_sketch.h"
#include "rom/bmd.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Gaussian matrices from linalg's counter-based generator, one seed per draw.
struct Draws {
  std::uint64_t seed;
  Eigen::MatrixXd operator()(Eigen::Index r, Eigen::Index c) { return gaussianMatrix(r, c, seed++); }
};

TEST(BmdHankelCache, KeptFactorizationEqualsRecomputation) {
  Draws randn{test::testSeed(43)};
  std::vector<GramianFactors> kept;
  for (int j = 0; j < 3; ++j) {
    Eigen::MatrixXd A = randn(14, 14);
    A *= 0.7 / internal::spectralRadius(A);
    kept.push_back(gramianFactorsFromModel(A, randn(14, 2), randn(3, 14), randn(14, 2)));
    ASSERT_TRUE(kept.back().hankelFactorization());
  }
  std::vector<GramianFactors> fresh = kept;
  for (auto& f : fresh) f.hankel.reset();
  for (bool weighting : {false, true}) {
    BmdOptions o;
    o.hsv_weighting = weighting;
    const BmdProjection a = bmdProjection(kept, 5, o), b = bmdProjection(fresh, 5, o);
    for (std::size_t j = 0; j < 3; ++j) {
      // Both reduce the same H: identical HSVs; projectors equal to round-off (1e-12: κ of the
      // 5 × 5 test-space systems is O(10²) here, entries of V W_jᵀ are O(1)).
      EXPECT_TRUE(test::matricesNear(a.hsv[j], b.hsv[j], 1e-14, "HSVs"));
      EXPECT_TRUE(test::matricesNear(a.V * a.W[j].transpose(), b.V * b.W[j].transpose(), 1e-12, "V W^T"));
      EXPECT_LT(a.biorthogonality_error[j], 1e-12);
    }
  }
}

}  // namespace
}  // namespace snaprom
