// Model files seen from outside: h5py shows the natural [rows, cols] shapes with the C++ values,
// the README's Python (h5py + numpy) simulation snippet reproduces the C++ simulator, and the
// exported C header compiles with the system C compiler and holds the model's numbers.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "lpv/lpv_simulator.h"
#include "lpv/model_export.h"
#include "lpv/model_file.h"
#include "lpv_test_models.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

const char* kPython = "/usr/bin/python3";

bool havePythonH5py() {
  static const int rc = std::system("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1");
  return rc == 0;
}

int run(const std::string& cmd, std::string* out = nullptr) {
  test::TempDir t;
  const std::string full = cmd + " >'" + (t / "o").string() + "' 2>&1";
  const int rc = std::system(full.c_str());
  if (out) *out = test::readText(t / "o");
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

LpvModel sample() {
  const auto sys = test::makeAffineSystem(8, 2, 3, 99);
  LpvModel m = test::gridModel(sys, {20, 28, 36, 44, 50});
  m.method = "bmd";
  return m;
}

TEST(ModelFilePython, H5pyShapesAndValues) {
  if (!havePythonH5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  test::TempDir tmp;
  const LpvModel m = sample();
  writeModelFile(m, (tmp / "m.h5").string());
  const std::string py = R"(
import h5py, sys
f = h5py.File(sys.argv[1], "r")
print(f.attrs["format"], f.attrs["version"], f.attrs["method"], f.attrs["order"], bool(f.attrs["algebraic"]), type(f.attrs["algebraic"]).__name__)
print(f["grid/rho"].shape, f["basis/V"].shape, f["points/P002/F"].shape, f["points/P002/G"].shape, f["points/P002/H"].shape, f["points/P002/zbar"].shape, f["points/P002/W"].shape)
print(repr(float(f["points/P002/G"][5, 1])), repr(float(f["points/P002/H"][2, 7])), repr(float(f["basis/V"][7, 0])), repr(float(f["grid/rho"][3, 0])))
)";
  std::ofstream((tmp / "check.py").string()) << py;
  std::string out;
  ASSERT_EQ(
      run(std::string(kPython) + " '" + (tmp / "check.py").string() + "' '" + (tmp / "m.h5").string() + "'",
          &out),
      0)
      << out;
  std::istringstream is(out);
  std::string l1, l2, l3;
  std::getline(is, l1);
  std::getline(is, l2);
  std::getline(is, l3);
  EXPECT_EQ(l1, "snaprom-model 1 bmd 8 True bool_") << out;
  EXPECT_EQ(l2, "(5, 1) (8, 8) (8, 8) (8, 2) (3, 8) (8,) (8, 8)") << out;
  std::istringstream v(l3);
  double g, h, V, r;
  v >> g >> h >> V >> r;
  EXPECT_EQ(g, m.points[2].G(5, 1));  // repr() round-trips doubles exactly
  EXPECT_EQ(h, m.points[2].H(2, 7));
  EXPECT_EQ(V, m.V(7, 0));
  EXPECT_EQ(r, 44.0);
}

// The ```python block of libsrc/lpv/README.md ("" when there is none).
std::string readmeSnippet() {
  const std::string readme = test::readText(test::sourceDir() / "libsrc/lpv/README.md");
  const auto b = readme.find("```python\n");
  if (b == std::string::npos) return "";
  const auto e = readme.find("```", b + 10);
  return readme.substr(b + 10, e - b - 10);
}

TEST(ModelFilePython, ReadmeSnippetMatchesCppSimulation) {
  if (!havePythonH5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const std::string snippet = readmeSnippet();
  ASSERT_FALSE(snippet.empty()) << "no python block in libsrc/lpv/README.md";
  test::TempDir tmp;
  const LpvModel m = sample();
  writeModelFile(m, (tmp / "m.h5").string());
  const int N = 300;
  Eigen::MatrixXd rho(1, N), u(2, N);
  for (int k = 0; k < N; ++k) {
    rho(0, k) = 21 + 28.0 * k / (N - 1) + 0.5 * std::sin(0.05 * k);
    u(0, k) = std::sin(0.1 * k);
    u(1, k) = k % 30 == 0 ? 1.0 : 0.0;
  }
  {
    std::ofstream f((tmp / "in.txt").string());
    f.precision(17);
    for (int k = 0; k < N; ++k) f << rho(0, k) << " " << u(0, k) << " " << u(1, k) << "\n";
  }
  std::ofstream((tmp / "run.py").string())
      << snippet << "\nimport sys\nd = np.loadtxt(sys.argv[2])\ngrid, M = load_model(sys.argv[1])\n"
      << "np.savetxt(sys.argv[3], simulate(grid, M, d[:, 0], d[:, 1:]), fmt='%.17g')\n";
  std::string out;
  ASSERT_EQ(run(std::string(kPython) + " '" + (tmp / "run.py").string() + "' '" + (tmp / "m.h5").string() +
                    "' '" + (tmp / "in.txt").string() + "' '" + (tmp / "y.txt").string() + "'",
                &out),
            0)
      << out;
  Eigen::MatrixXd ypy(3, N);
  std::ifstream yin((tmp / "y.txt").string());
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < 3; ++i) yin >> ypy(i, k);
  ASSERT_TRUE(yin) << "could not read the Python output";
  const auto r = simulate(readModelFile((tmp / "m.h5").string()), rho, u, Eigen::VectorXd::Zero(8));
  // Same arithmetic in a different order (numpy vs Eigen): rounding differences only.
  EXPECT_TRUE(test::matricesNear(ypy, r.y, 1e-12, "Python snippet vs C++ simulate"));
}

// The snippet refuses DMDc/aDMDc banks (kind = "bank", and by /bank or the method in files written
// before the attribute) and ρ outside the grid, instead of interpolating silently.
TEST(ModelFilePython, ReadmeSnippetRefusesBanks) {
  if (!havePythonH5py()) GTEST_SKIP() << "/usr/bin/python3 with h5py not available";
  const std::string snippet = readmeSnippet();
  ASSERT_FALSE(snippet.empty()) << "no python block in libsrc/lpv/README.md";
  test::TempDir tmp;
  ModelFileContent bank;
  bank.lpv = sample();
  bank.lpv.method = "admdc";
  for (Eigen::Index j = 0; j < bank.lpv.grid.size(); ++j) {
    ModelBankEntry e;
    e.rho = bank.lpv.grid.point(j);
    e.arrays["Uhat"] = bank.lpv.V;
    bank.bank.push_back(e);
  }
  writeModelFile(bank, (tmp / "bank.h5").string());
  ModelFileContent points_only;  // an aDMDc file as old versions may have left it: no /bank, no kind
  points_only.lpv = bank.lpv;
  writeModelFile(points_only, (tmp / "old.h5").string());
  writeModelFile(sample(), (tmp / "m.h5").string());
  std::ofstream((tmp / "run.py").string()) << snippet << R"(
import sys
with h5py.File(sys.argv[2], "r+") as f:
    del f.attrs["kind"]
for path in sys.argv[1:3]:
    try:
        load_model(path)
        print("accepted", path)
    except ValueError as e:
        print("refused:", e)
grid, M = load_model(sys.argv[3])
try:
    simulate(grid, M, np.array([20.0, 49.0, 51.0]), np.zeros((3, 2)))
    print("accepted rho 51")
except ValueError as e:
    print("refused:", e)
)";
  std::string out;
  ASSERT_EQ(run(std::string(kPython) + " '" + (tmp / "run.py").string() + "' '" + (tmp / "bank.h5").string() +
                    "' '" + (tmp / "old.h5").string() + "' '" + (tmp / "m.h5").string() + "'",
                &out),
            0)
      << out;
  EXPECT_EQ(out.find("accepted"), std::string::npos) << out;
  std::istringstream is(out);
  std::string l1, l2, l3;
  std::getline(is, l1);
  std::getline(is, l2);
  std::getline(is, l3);
  for (const std::string& l : {l1, l2}) {
    EXPECT_NE(l.find("bank of independent local models"), std::string::npos) << out;
    EXPECT_NE(l.find("must not be interpolated"), std::string::npos) << out;
  }
  EXPECT_NE(l1.find("bank.h5"), std::string::npos) << out;
  EXPECT_NE(l2.find("old.h5"), std::string::npos) << out;
  EXPECT_NE(l3.find("outside the grid"), std::string::npos) << out;
}

TEST(ModelExportC, GeneratedHeaderCompilesAndHoldsTheModel) {
  if (std::system("cc --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no system C compiler";
  test::TempDir tmp;
  ModelFileContent c;
  c.lpv = sample();
  CHeaderOptions o;
  o.prefix = "wing";
  o.include_basis = true;
  std::ofstream((tmp / "model.h").string()) << modelToCHeader(c, o);
  std::ofstream((tmp / "main.c").string()) << R"(#include <stdio.h>
#include "model.h"
int main(void) {
  /* z+ = G u~ from z = 0 with u~ = e_1 at point 3, row 4 */
  double z1 = wing_G[3][4][0];
  printf("%d %d %d %d %.17g %.17g %.17g %.17g\n", WING_NZ, WING_NU, WING_NY, WING_NG, z1, wing_F[2][1][6],
         wing_ybar[4][2], wing_V[7][1] + wing_dt + wing_grid_rho[1][0]);
  return 0;
}
)";
  std::string out;
  ASSERT_EQ(run("cc -std=c99 -Wall -Wextra -pedantic -Werror -o '" + (tmp / "a.out").string() + "' '" +
                    (tmp / "main.c").string() + "' -I'" + tmp.path().string() + "'",
                &out),
            0)
      << out;
  ASSERT_EQ(run("'" + (tmp / "a.out").string() + "'", &out), 0) << out;
  std::istringstream is(out);
  int nz, nu, ny, ng;
  double g, f, yb, mix;
  is >> nz >> nu >> ny >> ng >> g >> f >> yb >> mix;
  EXPECT_EQ(nz, 8);
  EXPECT_EQ(nu, 2);
  EXPECT_EQ(ny, 3);
  EXPECT_EQ(ng, 5);
  EXPECT_EQ(g, c.lpv.points[3].G(4, 0));  // %.17g round-trips doubles exactly
  EXPECT_EQ(f, c.lpv.points[2].F(1, 6));
  EXPECT_EQ(yb, c.lpv.points[4].ybar(2));
  EXPECT_EQ(mix, c.lpv.V(7, 1) + c.lpv.dt + 28.0);
}

}  // namespace
}  // namespace snaprom
