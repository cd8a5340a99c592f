// `snaprom reduce` end to end: a dataset holding continuous-time linear models at three grid points is
// reduced by each method; the written model file reproduces the library result (transfer functions,
// basis invariant); a dataset without models is refused with exit code 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "io/dataset_file.h"
#include "lpv/model_file.h"
#include "mor/agssd.h"
#include "mor/balanced_matching.h"
#include "mor/cmca.h"
#include "mor/modal_alignment.h"
#include "mor/modal_matching.h"
#include "mor/norms.h"
#include "mor/oblique_projection.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Dataset gridDataset(bool with_models) {
  Dataset d;
  d.dt = 0.0;
  d.parameter_names = {"V"};
  std::mt19937_64 gen(test::testSeed() + 11);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd B(6, 2), C(2, 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 2; ++j) {
      B(i, j) = nd(gen);
      C(j, i) = nd(gen);
    }
  for (int k = 0; k < 3; ++k) {
    GridPoint p;
    p.id = "P00" + std::to_string(k);
    p.rho = Eigen::VectorXd::Constant(1, 20.0 + 5.0 * k);
    if (with_models) {
      LinearModel m;
      m.A = Eigen::MatrixXd::Zero(6, 6);
      for (int j = 0; j < 3; ++j) {
        const double w = 1.0 + 2.0 * j + 0.1 * k, z = 0.1;
        m.A.block(2 * j, 2 * j, 2, 2) << -z * w, w, -w, -z * w;
      }
      m.B = B;
      m.C = C;
      m.D = Eigen::MatrixXd::Zero(2, 2);
      p.model = m;
    }
    Trajectory t;
    t.name = "train";
    t.u = Eigen::MatrixXd::Zero(2, 3);
    t.y = Eigen::MatrixXd::Zero(2, 3);
    t.x = Eigen::MatrixXd::Zero(6, 3);
    p.runs.push_back(t);
    d.points.push_back(p);
  }
  return d;
}

TEST(ReduceCli, ObliqueModalAlignWriteModels) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const Dataset d = gridDataset(true);
  writeDataset(d, (tmp / "d.h5").string());
  {
    const auto r = test::runCli("reduce --method oblique --order 3 d.h5 -o m.h5 --report rep", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const LpvModel m = readModelFile((tmp / "m.h5").string());
    EXPECT_EQ(m.nz(), 3);
    EXPECT_EQ(m.points.size(), 3u);
    std::vector<StateSpace> full;
    for (const auto& p : d.points) full.push_back(fromLinearModel(*p.model, 0.0));
    ObliqueProjectionOptions o;
    o.order = 3;
    const ObliqueProjectionResult lib = obliqueProjection(full, d.grid(), o);
    for (int k = 0; k < 3; ++k) {
      FrequencyResponse a(fromLocalModel(m.points[k], 0.0)), b(fromLocalModel(lib.reduced.points[k], 0.0));
      EXPECT_LT((a.at(1.1) - b.at(1.1)).norm(), 1e-10 * b.at(1.1).norm());
    }
    EXPECT_TRUE(std::filesystem::exists(tmp / "rep" / "nu_gap.csv"));
    EXPECT_TRUE(std::filesystem::exists(tmp / "rep" / "poles.csv"));
  }
  {
    const auto r = test::runCli("reduce --method modal --band 0:4 d.h5 -o mm.h5", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(readModelFile((tmp / "mm.h5").string()).nz(), 4);  // the 1 and 3 rad/s pairs
  }
  {
    const auto r = test::runCli("reduce --method align --modes 2 d.h5 -o ma.h5", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(readModelFile((tmp / "ma.h5").string()).nz(), 4);
  }
}

// The options of seeds 000/001 from the CLI give what the library gives for the same options (the
// library results themselves are checked against independent computations in tests/mor/modal_test.cc):
// CMCA with a disturbance channel and intensity (eqs. 16–18) and the Table 2 variant select the same
// modes, AGSSD with band-limited H2 distances keeps the same points, and --reference-point sets V_0
// (eq. 31) to that point (the written model equals the library's, entry by entry). On this grid the
// modal bases do not vary, so every reference point gives the same V_0: the test shows the option
// reaches the library, not that V_0 matters.
TEST(ReduceCli, AlignAndModalOptionsFollowTheLibrary) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const Dataset d = gridDataset(true);
  writeDataset(d, (tmp / "d.h5").string());
  std::vector<StateSpace> full;
  for (const auto& p : d.points) full.push_back(fromLinearModel(*p.model, 0.0));
  const ModalAlignmentResult al = alignModes(full, d.grid());
  {
    const auto r = test::runCli(
        "--json reduce --method align --modes 1 --disturbance-inputs 1 --intensity 2.5 --cmca-omit-unstable "
        "--delta 0.5 --h2-band 10 d.h5 -o ma.h5",
        tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    CmcaOptions co;
    co.omit_unstable = true;
    co.intensity = Eigen::MatrixXd::Constant(1, 1, 2.5);
    for (const auto& g : full) co.disturbance_input.push_back(g.B.col(1));
    EXPECT_EQ(j.at("kept_modes").get<std::vector<Eigen::Index>>(), cmca(al, full, co).select(1)) << r.out;
    AgssdOptions ao;
    ao.delta = 0.5;
    ao.feedthrough_band = 10;
    EXPECT_EQ(j.at("kept_points").get<std::vector<Eigen::Index>>(), agssd(al, d.grid(), ao).kept) << r.out;
    EXPECT_EQ(j.at("cmca_disturbance_inputs").get<std::vector<Eigen::Index>>(), std::vector<Eigen::Index>{1});
  }
  {
    const auto r =
        test::runCli("reduce --method modal --band 0:4 --reference-point P002 d.h5 -o mm.h5", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ModalMatchingOptions mo;
    mo.band_low = 0;
    mo.band_high = 4;
    mo.reference_point = 2;
    const ModalMatchingResult lib = modalMatching(full, d.grid(), mo);
    const LpvModel m = readModelFile((tmp / "mm.h5").string());
    for (int k = 0; k < 3; ++k) {
      FrequencyResponse a(fromLocalModel(m.points[k], 0.0)), b(fromLocalModel(lib.reduced.points[k], 0.0));
      EXPECT_LT((a.at(1.1) - b.at(1.1)).norm(), 1e-10 * b.at(1.1).norm());
      EXPECT_LT((m.points[k].F - lib.reduced.points[k].F).norm(), 1e-10 * lib.reduced.points[k].F.norm())
          << "same V_0, same coordinates";
    }
    // Eq. (31): V_0 = U(:, 1:n_s) of svd(Π_r(ρ_ref)) spans the range of Π_r there, so V_r(ρ_ref) = Π_r V_0
    // = V_0 has orthonormal columns at the reference point.
    const Eigen::MatrixXd& V2 = lib.Vr[2];
    EXPECT_LT((V2.transpose() * V2 - Eigen::MatrixXd::Identity(V2.cols(), V2.cols())).norm(), 1e-10);
  }
  for (const char* bad : {"reduce --method modal --reference-point P009 d.h5 -o b.h5",
                          "reduce --method oblique --reference-point P001 d.h5 -o b.h5",
                          "reduce --method align --intensity 0 d.h5 -o b.h5",
                          "reduce --method align --disturbance-inputs 7 d.h5 -o b.h5",
                          "reduce --method oblique --intensity 1 d.h5 -o b.h5"}) {
    const auto r = test::runCli(bad, tmp.path());
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
  }
}

// Seed 000 Remark 3 and Sec. 3.4 step 2 from the CLI: `--order N --hsv-pairing` is the library's
// balancedTruncationMatching on the modal-matching models (tests/mor/modal_refinement_test.cc checks it
// against closed forms), named in the report's table of sources; `--refine-grid` changes nothing where
// every step matches, and where a step does not match it asks the plant that generated the data set for
// the midpoint's model (this synthetic data set has none: exit 2 naming the missing attribute).
TEST(ReduceCli, HsvPairingAndGridRefinementFollowTheLibrary) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const Dataset d = gridDataset(true);
  writeDataset(d, (tmp / "d.h5").string());
  std::vector<StateSpace> full;
  for (const auto& p : d.points) full.push_back(fromLinearModel(*p.model, 0.0));
  {
    const auto r = test::runCli(
        "--json reduce --method modal --order 2 --hsv-pairing --refine-grid 2 d.h5 -o h.h5 --report rep",
        tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("refined_points").empty()) << r.out;
    EXPECT_TRUE(j.at("refinement_converged").get<bool>());
    const ModalMatchingResult mm = modalMatching(full, d.grid());
    std::vector<StateSpace> red;
    for (const auto& p : mm.reduced.points) red.push_back(fromLocalModel(p, 0.0));
    BalancedMatchingOptions bo;
    bo.order = 2;
    const BalancedMatchingResult lib = balancedTruncationMatching(red, d.grid(), bo);
    EXPECT_NEAR(j.at("hsv_bound_max").get<double>(), lib.max_bound, 1e-12 * lib.max_bound);
    const LpvModel m = readModelFile((tmp / "h.h5").string());
    EXPECT_EQ(m.method, "modal_matching+balanced_matching");
    ASSERT_EQ(m.nz(), 2);
    for (int k = 0; k < 3; ++k) {
      FrequencyResponse a(fromLocalModel(m.points[k], 0.0)), b(fromLocalModel(lib.reduced.points[k], 0.0));
      EXPECT_LT((a.at(1.1) - b.at(1.1)).norm(), 1e-10 * b.at(1.1).norm()) << "point " << k;
      // The composed test space acts on the original states: W_kᵀ B = G_k.
      EXPECT_LT((m.points[k].W.transpose() * full[k].B - m.points[k].G).norm(), 1e-9 * m.points[k].G.norm());
    }
    EXPECT_NE(test::readText(tmp / "rep" / "report.md").find("seed 000 Remark 3"), std::string::npos);
  }
  {
    // Eigenvectors rotating by 0.9 rad per step: sin² = 0.61, every step is flagged.
    Dataset rd = d;
    for (int k = 0; k < 3; ++k) {
      const double t = 0.9 * k, c = std::cos(t), s = std::sin(t);
      Eigen::Matrix2d R;
      R << c, -s, s, c;
      LinearModel lm;
      lm.A = R * Eigen::Vector2d(-1.0, -3.0).asDiagonal() * R.transpose();
      lm.B = Eigen::Matrix2d::Identity();
      lm.C = Eigen::Matrix2d::Identity();
      lm.D = Eigen::Matrix2d::Zero();
      rd.points[k].model = lm;
      for (auto& run : rd.points[k].runs) run.x = Eigen::MatrixXd::Zero(2, 3);
    }
    writeDataset(rd, (tmp / "rot.h5").string());
    const auto r = test::runCli("reduce --method modal --refine-grid 1 rot.h5 -o r.h5", tmp.path());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("generator_options"), std::string::npos) << r.err;
  }
  for (const char* bad : {"reduce --method modal --hsv-pairing d.h5 -o b.h5",
                          "reduce --method oblique --order 2 --hsv-pairing d.h5 -o b.h5",
                          "reduce --method align --refine-grid 1 d.h5 -o b.h5"}) {
    const auto r = test::runCli(bad, tmp.path());
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
  }
}

std::vector<std::vector<std::string>> readCsv(const std::filesystem::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(test::readText(p));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> r;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) r.push_back(c);
    rows.push_back(r);
  }
  return rows;
}

// The report of `reduce --report`: every file present, the tables' CSV rows are the Markdown rows, the
// ν-gap in the table is the one recomputed here from the written model file (numpy from the two files, on the
// same frequency grid), the figures are non-trivial SVGs holding every pole, and the HTML renders in
// headless Chromium with every figure inline. A reduction to the full order gives κ ≈ 0 (the
// transfer function is reproduced), a truncation to 3 of 6 states does not: the test cannot pass on a
// report that ignores the models.
TEST(ReduceCli, ReportTablesFiguresAndBrowserRender) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const Dataset d = gridDataset(true);
  writeDataset(d, (tmp / "d.h5").string());
  for (int order : {6, 3}) {
    const std::string rep = "rep" + std::to_string(order);
    const auto r = test::runCli("reduce --method oblique --order " + std::to_string(order) + " d.h5 -o m" +
                                    std::to_string(order) + ".h5 --report " + rep +
                                    " --wmin 0.1 --wmax 100 --bode-points P001 --json",
                                tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto dir = tmp / rep;
    for (const char* f :
         {"report.md", "report.html", "points.csv", "midpoints.csv", "poles.csv", "nu_gap.csv",
          "bode_sigma_max.csv", "poles.svg", "pole_migration_frequency.svg", "pole_migration_damping.svg",
          "nu_gap_frequency_grid.svg", "nu_gap_frequency_mid.svg", "nu_gap_grid.svg", "bode_P001.svg"})
      EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    EXPECT_FALSE(std::filesystem::exists(dir / "bode_P000.svg"));  // --bode-points chose P001 only
    // Table CSV = Markdown table rows.
    const std::string md = test::readText(dir / "report.md");
    for (const char* t : {"points.csv", "midpoints.csv"}) {
      const auto rows = readCsv(dir / t);
      ASSERT_GE(rows.size(), 3u) << t;
      for (const auto& row : rows) {
        std::string mdrow = "|";
        for (const auto& c : row) mdrow += " " + c + " |";
        EXPECT_NE(md.find(mdrow), std::string::npos) << mdrow;
      }
    }
    // The table's max ν-gap per point is the ν-gap of the written model, recomputed independently with
    // numpy from the two files (h5py): the chordal distance of Vinnicombe (seed 000 eq. 33)
    //   κ(ω) = σ_max[(I + P₂P₂*)^{-1/2} (P₂ − P₁) (I + P₁*P₁)^{-1/2}],  P(jω) = C (jωI − A)⁻¹ B + D,
    // maximised over the same 200 log-spaced frequencies 0.1 … 100 rad/s.
    const std::string mfile = "m" + std::to_string(order) + ".h5";
    std::ofstream(tmp / "nugap.py") << R"(import sys, h5py, numpy as np
d = h5py.File(sys.argv[1], 'r'); m = h5py.File(sys.argv[2], 'r')
def resp(A, B, C, D, w): return C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
def isqrt(M):
    s, U = np.linalg.eigh(M); return U @ np.diag(s ** -0.5) @ U.conj().T
for p in sorted(d['points']):
    g, r = d['points'][p]['model'], m['points'][p]
    A, B, C, D = (np.array(g[k]) for k in 'ABCD')
    F, G, H, Dr = (np.array(r[k]) for k in ('F', 'G', 'H', 'D'))
    k = 0.0
    for w in np.geomspace(0.1, 100, 200):
        P1, P2 = resp(A, B, C, D, w), resp(F, G, H, Dr, w)
        I = np.eye(P1.shape[0])
        k = max(k, np.linalg.svd(isqrt(I + P2 @ P2.conj().T) @ (P2 - P1) @ isqrt(I + P1.conj().T @ P1), compute_uv=False)[0])
    print(p, repr(k))
)";
    ASSERT_EQ(std::system(("cd '" + tmp.path().string() + "' && /usr/bin/python3 nugap.py d.h5 " + mfile +
                           " > nugap.txt")
                              .c_str()),
              0);
    std::map<std::string, double> reference;
    {
      std::istringstream in(test::readText(tmp / "nugap.txt"));
      std::string id;
      double v;
      while (in >> id >> v) reference[id] = v;
    }
    ASSERT_EQ(reference.size(), 3u) << test::readText(tmp / "nugap.txt");
    const auto rows = readCsv(dir / "points.csv");
    ASSERT_EQ(rows.size(), 4u);
    ASSERT_EQ(rows[0][5], "max ν-gap");
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
      const double ref = reference.at(d.points[k].id);
      worst = std::max(worst, ref);
      EXPECT_EQ(rows[k + 1][0], d.points[k].id);
      // The table prints 4 significant digits: 1e-3 relative; 1e-10 absolute for the full-order case,
      // where both sides are round-off (~1e-14) of a zero distance.
      EXPECT_NEAR(std::stod(rows[k + 1][5]), ref, 1e-3 * ref + 1e-10) << "point " << k;
      EXPECT_EQ(rows[k + 1][4], "yes");  // oblique projection of a stable grid: stable frozen models
    }
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j.at("max_nu_gap_grid").get<double>(), worst, 1e-9 + 1e-6 * worst);
    if (order == 6)
      EXPECT_LT(worst, 1e-8);  // full order: same transfer function
    else
      EXPECT_GT(worst, 1e-2);  // two of three modes truncated
    // Figures: SVG documents with content; the pole map holds every pole (6 + order per point, 3 points,
    // plus one legend marker per series).
    std::size_t svgs = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".svg") {
        ++svgs;
        const std::string s = test::readText(e.path());
        EXPECT_EQ(s.rfind("<svg", 0), 0u) << e.path();
        EXPECT_GT(s.size(), 2000u) << e.path();
        EXPECT_EQ(s.find("nan"), std::string::npos) << e.path();
      }
    EXPECT_EQ(svgs, 7u);
    std::size_t circles = 0;
    const std::string poles = test::readText(dir / "poles.svg");
    for (auto p = poles.find("<circle"); p != std::string::npos; p = poles.find("<circle", p + 1)) ++circles;
    EXPECT_EQ(circles, 3u * (6 + order) + 2u);
    // Pole migration: the three full-order pairs (1, 3, 5 rad/s, upper half plane) at three points.
    const std::string mig = test::readText(dir / "pole_migration_frequency.svg");
    circles = 0;
    for (auto p = mig.find("<circle"); p != std::string::npos; p = mig.find("<circle", p + 1)) ++circles;
    EXPECT_GE(circles, 9u + 2u);
    if (order != 3) continue;
    const auto b = test::renderInBrowser(dir / "report.html", tmp.path());
    if (!b.available) continue;  // chromium not installed
    EXPECT_EQ(b.exit_code, 0) << b.log;
    EXPECT_EQ(b.log.find("CONSOLE"), std::string::npos) << b.log;
    EXPECT_EQ(b.log.find("Uncaught"), std::string::npos) << b.log;
    std::size_t n = 0;
    for (auto p = b.dom.find("<svg"); p != std::string::npos; p = b.dom.find("<svg", p + 1)) ++n;
    EXPECT_EQ(n, svgs);
    ASSERT_TRUE(std::filesystem::exists(b.screenshot)) << b.log;
    EXPECT_GT(std::filesystem::file_size(b.screenshot), 20000u) << "screenshot looks blank";
    if (const char* keep = std::getenv("SNAPROM_SCREENSHOT_DIR"); keep && *keep)
      std::filesystem::copy_file(b.screenshot, std::filesystem::path(keep) / "reduce_report.png",
                                 std::filesystem::copy_options::overwrite_existing);
  }
}

TEST(ReduceCli, DatasetWithoutModelsIsRefused) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  writeDataset(gridDataset(false), (tmp / "d.h5").string());
  const auto r = test::runCli("reduce --method oblique --order 2 d.h5 -o m.h5", tmp.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("model"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "m.h5"));
}

}  // namespace
}  // namespace snaprom
