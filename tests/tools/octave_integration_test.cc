// matlab/*.m in Octave (octave-cli + octave-control) on models exported by `snaprom export --format
// mat`: snaprom_lpv_simulate equals `snaprom simulate` (linear and monotone-cubic interpolation,
// algebraic terms, z_0 from x_0 through W or V) and the C++ simulator (2-parameter grid, clamp and
// extrapolate); snaprom_lpv_ss + lsim equals the frozen-parameter simulation (P = 0 exactly, P ≠ 0
// with the one-sample-late realisation, and the dropped part is exactly P ũ_{k+1}); bank models are
// refused. All Octave work of a test is one octave-cli call. Skips when octave-cli is missing.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/dataset_reader.h"
#include "io/detail/h5.h"
#include "io/mat_file.h"
#include "lpv/lpv_simulator.h"
#include "lpv/model_file.h"
#include "lpv_cli_fixture.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Octave and Eigen evaluate eq. (20) with the same operations in the same order but through
// different BLAS kernels: rounding differences only, amplified by at most the few hundred steps
// of a run (the models are stable). 1e-10 relative is the issue's acceptance bound.
constexpr double kOctaveVsCpp = 1e-10;

bool haveOctave() {
  static const int rc = std::system("octave-cli --version >/dev/null 2>&1");
  return rc == 0;
}

// Runs `script` in octave-cli with matlab/ on the path; the exit code and the combined output.
int runOctave(const test::TempDir& tmp, const std::string& script, std::string* out) {
  const std::string path = (tmp / "checks.m").string();
  std::ofstream(path) << "addpath('" << (test::sourceDir() / "matlab").string() << "');\n"
                      << "try\n"
                      << script
                      << "\ncatch err\n  disp(['OCTAVE ERROR: ' err.identifier ': ' err.message]);\n"
                      << "  exit(1);\nend\n";
  const std::string log = (tmp / "octave.log").string();
  const std::string cmd = "cd '" + tmp.path().string() + "' && octave-cli --no-gui --norc --quiet '" + path +
                          "' >'" + log + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  *out = test::readText(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A synthetic model of the CLI dataset's shape (n_x = 5, n_u = 2, n_y = 2, ρ = V ∈ [20, 50]) with
// nonzero L and P and its own W = V = Q, so both initial-state rules and the algebraic path run.
LpvModel syntheticModel(bool with_p) {
  const auto sys = test::makeAffineSystem(5, 2, 2, 31, /*algebraic=*/true);
  LpvModel m = test::gridModel(sys, {20, 27, 35, 42, 50});
  m.method = "bmd";
  m.interpolation = Interpolation::monotone_cubic;
  // Non-affine in ρ on the non-uniform grid, with local extrema, so that PCHIP's weighted slopes
  // (and their zeros) matter; |1 − 0.04 sin| ≤ 1.04 keeps ‖F‖ < 1.
  for (Eigen::Index j = 0; j < m.grid.size(); ++j) {
    const double r = m.grid.value(j);
    m.points[j].F *= 1.0 - 0.04 * std::sin(r);
    m.points[j].D.array() += 0.3 * std::cos(r);
    m.points[j].ubar.array() += 0.1 * std::sin(0.5 * r);
  }
  if (!with_p)
    for (auto& p : m.points) p.P.setZero();
  return m;
}

Eigen::MatrixXd readMat(const std::string& file, const std::string& name) {
  return MatFile(file).read(name);
}

class OctaveLpv : public test::FittedCliModel {
 protected:
  void SetUp() override {
    if (!haveOctave()) GTEST_SKIP() << "octave-cli not found: the MATLAB/Octave checks are skipped";
    fit("--method iorom --order 3");  // linear interpolation, algebraic terms (fitted ≈ 0), V
  }
  std::string exportMat(const std::string& h5) {
    const std::string mat = h5.substr(0, h5.size() - 3) + ".mat";
    const auto r = test::runCli("export '" + h5 + "' --format mat -o '" + mat + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return mat;
  }
};

TEST_F(OctaveLpv, SimulateEqualsTheCliAndTheLibrary) {
  // Models: the fixture's IOROM fit (linear), a BMD fit with monotone-cubic interpolation (z_0 via
  // the interpolated test space W), and the synthetic cubic model with L, P ≠ 0.
  const std::string bmd = (tmp / "bmd.h5").string(), syn = (tmp / "syn.h5").string();
  auto r = test::runCli("fit --method bmd --order 4 --gramian-order 5 --interpolation monotone_cubic '" +
                        data + "' -o '" + bmd + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  writeModelFile(syntheticModel(true), syn);
  struct Case {
    std::string model, run, in, out;
  };
  std::vector<Case> cases;
  const DatasetReader reader(data);
  std::string script;
  for (const std::string& m : {model, bmd, syn}) {
    const std::string mat = exportMat(m);
    for (const std::string run : {"sweeps/ramp_sine", "points/P001/runs/val_sine"}) {
      const std::string id = std::to_string(cases.size());
      Case c{m, run, (tmp / ("in" + id + ".mat")).string(), (tmp / ("out" + id + ".mat")).string()};
      const std::string pred = (tmp / ("p" + id + ".h5")).string();
      r = test::runCli("simulate '" + m + "' --input '" + data + "' --run " + run + " -o '" + pred + "'");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const h5::File f = h5::File::open(pred);
      const RunInfo* ri = nullptr;
      for (const auto& s : reader.info().sweeps)
        if ("sweeps/" + s.name == run) ri = &s;
      for (const auto& p : reader.info().points)
        for (const auto& q : p.runs)
          if (q.path == run) ri = &q;
      ASSERT_NE(ri, nullptr) << run;
      {
        MatWriter w(c.in);
        w.add("rho", f.root().dataset("rho").read(h5::Layout::natural));  // [T, n_rho]
        w.add("u", f.root().dataset("u").read(h5::Layout::natural));      // [T, n_u]
        w.add("y", f.root().dataset("y").read(h5::Layout::natural));
        w.add("z", f.root().dataset("z").read(h5::Layout::natural));
        w.add("x0", reader.readSamples(*ri, 'x', 0, 1));
        w.close();
      }
      script += "S = load('" + mat + "'); in = load('" + c.in + "');\n" +
                "[y, z] = snaprom_lpv_simulate(S, in.rho, in.u, 'x0', in.x0);\n" + "save('-v6', '" + c.out +
                "', 'y', 'z');\n";
      cases.push_back(c);
    }
  }
  // Against the library: a 2-parameter grid (multilinear) leaving the grid with clamp, and the cubic
  // model extrapolated (override) from a given z_0.
  LpvModel two;
  {
    const auto sys = test::makeAffineSystem(4, 2, 3, 8, true);
    Eigen::MatrixXd g(6, 2);
    g << 0.5, 100, 0.5, 300, 0.7, 100, 0.7, 300, 0.9, 100, 0.9, 300;
    two.method = "iorom";
    two.dt = 0.02;
    two.grid = Grid(g, {"mach", "q"});
    for (Eigen::Index j = 0; j < 6; ++j) two.points.push_back(sys.frozen(40 * g(j, 0) + g(j, 1) / 30));
    two.V = sys.Q;
    two.out_of_grid = OutOfGrid::clamp;
  }
  const int T = 240;
  Eigen::MatrixXd rho2(2, T), u2(2, T), rho1(1, T);
  for (int k = 0; k < T; ++k) {
    rho2(0, k) = 0.45 + 0.5 * k / (T - 1);  // leaves [0.5, 0.9] at both ends
    rho2(1, k) = 200 + 120 * std::sin(0.03 * k);
    rho1(0, k) = 15 + 40.0 * k / (T - 1);  // [15, 55] around the grid [20, 50]
    u2(0, k) = std::sin(0.11 * k);
    u2(1, k) = k % 25 < 12 ? 0.3 : -0.2;
  }
  const std::string two_h5 = (tmp / "two.h5").string();
  writeModelFile(two, two_h5);
  const std::string two_mat = exportMat(two_h5), syn_mat = syn.substr(0, syn.size() - 3) + ".mat";
  const Eigen::VectorXd z0 = Eigen::VectorXd::LinSpaced(5, -0.2, 0.3);
  {
    MatWriter w((tmp / "lib.mat").string());
    w.add("rho2", rho2.transpose());
    w.add("rho1", rho1.transpose());
    w.add("u", u2.transpose());
    w.add("z0", z0);
    w.close();
  }
  script +=
      "in = load('lib.mat');\n"
      "y2 = snaprom_lpv_simulate(load('" +
      two_mat +
      "'), in.rho2, in.u);\n"
      "y1 = snaprom_lpv_simulate(load('" +
      syn_mat +
      "'), in.rho1, in.u, 'z0', in.z0, 'out_of_grid', 'extrapolate');\n"
      "save('-v6', 'lib_out.mat', 'y2', 'y1');\n";
  std::string out;
  ASSERT_EQ(runOctave(tmp, script, &out), 0) << out;

  for (const Case& c : cases) {
    const std::string what = c.model + " on " + c.run;
    EXPECT_TRUE(test::matricesNear(readMat(c.out, "y"), readMat(c.in, "y"), kOctaveVsCpp, "y, " + what));
    EXPECT_TRUE(test::matricesNear(readMat(c.out, "z"), readMat(c.in, "z"), kOctaveVsCpp, "z, " + what));
  }
  const auto ref2 = simulate(two, rho2, u2, Eigen::VectorXd::Zero(4));
  ASSERT_GT(ref2.outside_samples, 0);
  EXPECT_TRUE(test::matricesNear(readMat((tmp / "lib_out.mat").string(), "y2"), ref2.y.transpose(),
                                 kOctaveVsCpp, "2-parameter grid, clamp"));
  LpvSimulationOptions ex;
  ex.out_of_grid = LpvSimulationOptions::Policy::extrapolate;
  const auto ref1 = simulate(syntheticModel(true), rho1, u2, z0, ex);
  ASSERT_GT(ref1.outside_samples, 0);
  EXPECT_TRUE(test::matricesNear(readMat((tmp / "lib_out.mat").string(), "y1"), ref1.y.transpose(),
                                 kOctaveVsCpp, "monotone cubic, extrapolate"));
}

TEST_F(OctaveLpv, StateSpaceFormAtFrozenParameters) {
  const std::string e_h5 = (tmp / "p0.h5").string(), c_h5 = (tmp / "p1.h5").string();
  const LpvModel e = syntheticModel(false), c = syntheticModel(true);  // P = 0 / P ≠ 0, both L ≠ 0
  writeModelFile(e, e_h5);
  writeModelFile(c, c_h5);
  const std::string e_mat = exportMat(e_h5), c_mat = exportMat(c_h5);
  const int T = 200;
  Eigen::MatrixXd u(2, T);
  for (int k = 0; k < T; ++k) {
    u(0, k) = std::sin(0.07 * k) + (k % 40 < 20 ? 0.5 : -0.5);
    u(1, k) = std::cos(0.19 * k);
  }
  {
    MatWriter w((tmp / "u.mat").string());
    w.add("u", u.transpose());
    w.close();
  }
  // j = 3 is the grid point ρ = 35; ρ = 31.3 lies between grid points.
  const std::string script = R"(
in = load('u.mat'); u = in.u; j = 3;
E = load(')" + e_mat + R"('); C = load(')" +
                             c_mat + R"(');
lastwarn('');
sys = snaprom_lpv_ss(E);
[~, id] = lastwarn(); warned_e = double(strcmp(id, 'snaprom:p_dropped'));
ut = u - E.ubar(:, j)';
y_grid = lsim(sys{j}, ut, [], -E.L(:, :, j) * ut(1, :)') + E.ybar(:, j)';
[s, m] = snaprom_lpv_ss(E, 31.3);
ut = u - m.ubar';
y_mid = lsim(s, ut, [], -m.L * ut(1, :)') + m.ybar';
y_mid_sim = snaprom_lpv_simulate(E, 31.3, u);
lastwarn('');
sys = snaprom_lpv_ss(C);
[~, id] = lastwarn(); warned_c = double(strcmp(id, 'snaprom:p_dropped'));
ut = u - C.ubar(:, j)';
xi0 = -C.L(:, :, j) * ut(1, :)';
y_drop = lsim(sys{j}, ut, [], xi0) + C.ybar(:, j)';
sysd = snaprom_lpv_ss(C, [], 'p_term', 'delay');
y_delay = lsim(sysd{j}, ut(2:end, :), [], [xi0; ut(1, :)']) + C.ybar(:, j)';
n_states = [size(sys{j}.a, 1), size(sysd{j}.a, 1)];
refused = 0;
B = E; B.kind = 'bank';
try, snaprom_lpv_simulate(B, 35, u); catch err, refused = refused + strcmp(err.identifier, 'snaprom:bank'); end
try, snaprom_lpv_ss(B); catch err, refused = refused + strcmp(err.identifier, 'snaprom:bank'); end
B = rmfield(E, 'kind'); B.method = 'admdc';  % an export without `kind`: classified by the method
try, snaprom_lpv_simulate(B, 35, u); catch err, refused = refused + strcmp(err.identifier, 'snaprom:bank'); end
save('-v6', 'ss_out.mat', 'y_grid', 'y_mid', 'y_mid_sim', 'y_drop', 'y_delay', 'warned_e', 'warned_c', 'n_states', 'refused');
)";
  std::string out;
  ASSERT_EQ(runOctave(tmp, script, &out), 0) << out;
  const std::string res = (tmp / "ss_out.mat").string();
  Eigen::VectorXd rho(1);
  rho << 35;
  const Eigen::MatrixXd ye = simulateFrozen(e, rho, u, Eigen::VectorXd::Zero(5)).y.transpose();
  EXPECT_TRUE(
      test::matricesNear(readMat(res, "y_grid"), ye, kOctaveVsCpp, "lsim on ss at a grid point, P = 0"));
  rho << 31.3;
  const Eigen::MatrixXd ym = simulateFrozen(e, rho, u, Eigen::VectorXd::Zero(5)).y.transpose();
  EXPECT_TRUE(test::matricesNear(readMat(res, "y_mid"), ym, kOctaveVsCpp, "lsim on ss between grid points"));
  EXPECT_TRUE(test::matricesNear(readMat(res, "y_mid_sim"), ym, kOctaveVsCpp, "frozen snaprom_lpv_simulate"));
  EXPECT_EQ(readMat(res, "warned_e")(0, 0), 0.0) << "P = 0 must not warn";
  EXPECT_EQ(readMat(res, "warned_c")(0, 0), 1.0) << "dropping P ≠ 0 must warn";
  EXPECT_EQ(readMat(res, "n_states")(0, 0), 5.0);
  EXPECT_EQ(readMat(res, "n_states")(0, 1), 7.0);  // n_z + n_u
  EXPECT_EQ(readMat(res, "refused")(0, 0), 3.0) << "bank structs must be refused (snaprom:bank)";
  // P ≠ 0: the delayed realisation is exact one sample late; the dropped one misses exactly
  // P ũ_{k+1} (ũ w.r.t. the point's ū, the input held after the last sample).
  rho << 35;
  const Eigen::MatrixXd yc = simulateFrozen(c, rho, u, Eigen::VectorXd::Zero(5)).y.transpose();
  EXPECT_TRUE(test::matricesNear(readMat(res, "y_delay"), yc.topRows(T - 1), kOctaveVsCpp,
                                 "lsim on the delayed realisation, P ≠ 0"));
  const LocalModel& p = c.points[2];
  Eigen::MatrixXd missing(T, 2);
  for (int k = 0; k < T; ++k) missing.row(k) = (p.P * (u.col(std::min(k + 1, T - 1)) - p.ubar)).transpose();
  const Eigen::MatrixXd ydrop = readMat(res, "y_drop");
  EXPECT_TRUE(test::matricesNear(yc - ydrop, missing, kOctaveVsCpp, "dropped part = P ũ_{k+1}"));
  EXPECT_GT((yc - ydrop).norm(), 1e-3 * yc.norm()) << "the test model must have a P that matters";
}

}  // namespace
}  // namespace snaprom
