// lpv/prediction_file.h: what `snaprom simulate -o` writes reads back as given (HDF5 round trip).
#include "lpv/prediction_file.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/detail/h5.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(PredictionFile, RoundTrip) {
  test::TempDir tmp;
  PredictionFileContent c;
  c.model = "M.h5";
  c.input = "D.h5";
  c.run = "points/P0/runs/r";
  c.method = "bmd";
  c.created_by = "test";
  c.dt = 0.01;
  c.y = Eigen::MatrixXd::Random(2, 7);
  c.u = Eigen::MatrixXd::Random(3, 7);
  c.rho = Eigen::MatrixXd::Random(1, 7);
  c.z = Eigen::MatrixXd::Random(4, 7);
  c.error_percent = std::vector<double>{1.5, 2.5};
  c.error_percent_absolute = std::vector<double>{0.5, 0.25};
  const std::string path = (tmp / "p.h5").string();
  writePredictionFile(c, path, {(tmp / "M.h5").string()});
  const h5::File f = h5::File::open(path);
  const h5::Group root = f.root();
  EXPECT_EQ(root.stringAttribute("format"), "snaprom-prediction");
  EXPECT_EQ(root.stringAttribute("run"), c.run);
  EXPECT_EQ((root.readMatrix("y", h5::Layout::time_major) - c.y).norm(), 0.0);
  EXPECT_EQ((root.readMatrix("z", h5::Layout::time_major) - c.z).norm(), 0.0);
  EXPECT_FALSE(root.exists("x"));
  EXPECT_EQ(root.doublesAttribute("error_percent_absolute"), *c.error_percent_absolute);
  EXPECT_THROW(writePredictionFile(c, (tmp / "M.h5").string(), {(tmp / "M.h5").string()}), InputError);
}

}  // namespace
}  // namespace snaprom
