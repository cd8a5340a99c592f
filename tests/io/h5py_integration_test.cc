// Dataset files read as-is by h5py (docs/design.md §2.2): time-major shapes, natural model shapes, attribute
// types, variable-length UTF-8 strings (which MATLAB h5read / h5readatt also read). Skips when
// /usr/bin/python3 has no h5py.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "io/dataset_file.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

bool haveH5py() {
  return std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0;
}

TEST(H5py, ReadsDatasetFilesWithoutConversion) {
  if (!haveH5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  test::TempDir tmp;
  Dataset d;
  d.dt = 0.006;
  d.parameter_names = {"V"};
  d.channels.inputs = {"flap", "alpha"};
  d.channels.outputs = {"cL"};
  d.attributes["snapshot.output_lag"] = "1";
  for (int i = 0; i < 2; ++i) {
    GridPoint p;
    p.id = "V" + std::to_string(30 + 2 * i);
    p.rho = Eigen::VectorXd::Constant(1, 30 + 2 * i);
    Trajectory t;
    t.name = "train";
    t.x = Eigen::MatrixXd::Zero(5, 11);
    for (int k = 0; k < 11; ++k)
      for (int s = 0; s < 5; ++s) t.x(s, k) = 100 * k + s;  // row k of the file = sample k
    t.u = Eigen::MatrixXd::Ones(2, 11);
    t.y = Eigen::MatrixXd::Ones(1, 11);
    p.runs.push_back(t);
    d.points.push_back(p);
  }
  d.points[1].model = LinearModel{Eigen::MatrixXd::Identity(5, 5), Eigen::MatrixXd::Zero(5, 2), {},
                                  Eigen::MatrixXd::Zero(1, 5),     Eigen::MatrixXd::Zero(1, 2), {}};
  d.points[1].model->B(4, 1) = 7.0;
  const std::string f = (tmp / "d.h5").string();
  writeDataset(d, f);
  const std::string py = (tmp / "check.py").string();
  std::ofstream(py) << R"PY(
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert f.attrs["format"] == "snaprom-dataset", f.attrs["format"]
assert isinstance(f.attrs["format"], str)
assert int(f.attrs["version"]) == 1
assert abs(float(f.attrs["dt"]) - 0.006) < 1e-15
assert list(f.attrs["parameter_names"]) == ["V"], f.attrs["parameter_names"]
assert f.attrs["snapshot.output_lag"] == "1"
for a in ("format", "snapshot.output_lag"):
    info = h5py.check_string_dtype(f.attrs.get_id(a).dtype)
    assert info is not None and info.encoding == "utf-8" and info.length is None, (a, info)
assert list(f["points"].keys()) == ["V30", "V32"]
x = f["points/V30/runs/train/x"]
assert x.shape == (11, 5), x.shape
assert x[3, 2] == 302.0, x[3, 2]
assert x.chunks is None or x.chunks[1] == 5
assert f["points/V32/runs/train/u"].shape == (11, 2)
assert f["points/V32"].attrs["rho"].tolist() == [32.0]
assert f["points/V30/runs/train"].attrs["role"] == "training"
B = f["points/V32/model/B"]
assert B.shape == (5, 2) and B[4, 1] == 7.0
assert list(f["channels/inputs"].asstr()) == ["flap", "alpha"]
print("ok")
)PY";
  const std::string cmd = "/usr/bin/python3 " + py + " " + f + " > " + (tmp / "out.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string out = test::readText(tmp / "out.txt");
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("ok"), std::string::npos) << out;
}

}  // namespace
}  // namespace snaprom
