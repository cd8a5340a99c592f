// Comparison studies on an exactly representable LPV system: x = T ξ with ξ of order 6 and
// A(ρ) affine in ρ, lifted into n_x = 60 with algebraic input terms. IOROM and BMD at n_z = 6 must
// then predict every validation case — frozen sine runs (S1), the parameter ramps (S2), fits on
// coarser grids (S3) and left-out points (LOSO) — to round-off, because linear interpolation of
// the local models is exact for an affine family in a common basis. This checks the whole study
// plumbing (trims, parameter handling, alignment, interpolation) against an exact answer.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>
#include <sstream>

#include "studies/compare.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr int kOrder = 6, kNx = 60, kNu = 2, kNy = 2;

struct System {
  Eigen::MatrixXd T, A0, A1, B, R, C, D;
  double rho0 = 20, rho1 = 35;
  Eigen::MatrixXd A(double rho) const { return A0 + (rho - rho0) / (rho1 - rho0) * A1; }
};

System makeSystem(std::mt19937_64& g) {
  std::normal_distribution<double> n;
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = n(g);
    return m;
  };
  System s;
  s.T = Eigen::HouseholderQR<Eigen::MatrixXd>(rnd(kNx, kOrder)).householderQ() *
        Eigen::MatrixXd::Identity(kNx, kOrder);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(rnd(kOrder, kOrder)).householderQ();
  s.A0 = 0.85 * Q;
  Eigen::MatrixXd A1 = rnd(kOrder, kOrder);
  s.A1 = 0.05 * A1 / A1.norm();  // ‖A(ρ)‖₂ ≤ 0.9: stable on the whole range
  s.B = rnd(kOrder, kNu);
  s.R = 0.3 * rnd(kOrder, kNu);
  s.C = rnd(kNy, kOrder);
  s.D = 0.1 * rnd(kNy, kNu);
  return s;
}

// x_{k+1} = T A(ρ_k) Tᵀ x_k + T B u_k + T R u_{k+1}, y_k = C Tᵀ x_k + D u_k (full-order, lifted).
Trajectory simulate(const System& s, const Eigen::MatrixXd& u, const Eigen::VectorXd& rho,
                    const Eigen::VectorXd& x0, const std::string& name, RunRole role) {
  Trajectory t;
  t.name = name;
  t.role = role;
  const Eigen::Index N = u.cols();
  t.u = u;
  t.x.resize(kNx, N);
  t.y.resize(kNy, N);
  Eigen::VectorXd xi = s.T.transpose() * x0;
  for (Eigen::Index k = 0; k < N; ++k) {
    t.x.col(k) = s.T * xi;
    t.y.col(k) = s.C * xi + s.D * u.col(k);
    if (k + 1 < N) xi = s.A(rho(k)) * xi + s.B * u.col(k) + s.R * u.col(k + 1);
  }
  return t;
}

Eigen::MatrixXd randomHold(std::mt19937_64& g, Eigen::Index N) {
  std::uniform_real_distribution<double> a(-1, 1);
  std::uniform_int_distribution<int> h(3, 20);
  Eigen::MatrixXd u(kNu, N);
  for (int c = 0; c < kNu; ++c)
    for (Eigen::Index k = 0; k < N;) {
      const double v = a(g);
      for (int j = h(g); j > 0 && k < N; --j, ++k) u(c, k) = v;
    }
  return u;
}

Dataset makeDataset(const System& s, std::mt19937_64& g, bool with_sweeps) {
  Dataset d;
  d.dt = 0.01;
  d.parameter_names = {"V"};
  d.channels.outputs = {"eta1", "CL"};
  const std::vector<double> grid = {20, 25, 30, 35};
  for (std::size_t j = 0; j < grid.size(); ++j) {
    GridPoint p;
    p.id = "P00" + std::to_string(j);
    p.rho = Eigen::VectorXd::Constant(1, grid[j]);
    p.trim = Trim{Eigen::VectorXd::Zero(kNx), Eigen::VectorXd::Zero(kNu), Eigen::VectorXd::Zero(kNy)};
    const Eigen::Index N = 400;
    auto rho = [&](Eigen::Index n) { return Eigen::VectorXd::Constant(n, grid[j]); };
    p.runs.push_back(
        simulate(s, randomHold(g, N), rho(N), Eigen::VectorXd::Zero(kNx), "train", RunRole::training));
    for (int c = 0; c < kNu; ++c) {
      Eigen::MatrixXd u = Eigen::MatrixXd::Zero(kNu, 150);
      u(c, 0) = 1.0;
      Trajectory t = simulate(s, u, rho(150), Eigen::VectorXd::Zero(kNx), "impulse_u" + std::to_string(c),
                              RunRole::impulse);
      t.channel = c;
      t.amplitude = 1.0;
      p.runs.push_back(t);
    }
    for (int l = 0; l < kOrder; ++l)  // perturbations along the (orthonormal) columns of T
      for (double a : {0.1, -0.1}) {
        Trajectory t = simulate(s, Eigen::MatrixXd::Zero(kNu, 150), rho(150), a * s.T.col(l),
                                "init_d" + std::to_string(l) + (a > 0 ? "p" : "m"), RunRole::initial_state);
        t.channel = l;
        t.amplitude = a;
        p.runs.push_back(t);
      }
    Eigen::MatrixXd us(kNu, 300);
    for (int k = 0; k < 300; ++k) {
      us(0, k) = std::sin(0.07 * k);
      us(1, k) = std::sin(0.031 * k + 0.4);
    }
    p.runs.push_back(simulate(s, us, rho(300), Eigen::VectorXd::Zero(kNx), "val_sine", RunRole::validation));
    d.points.push_back(std::move(p));
  }
  if (with_sweeps) {
    const Eigen::Index N = 300;
    const Eigen::VectorXd rho = Eigen::VectorXd::LinSpaced(N, 20, 35);
    Eigen::MatrixXd us(kNu, N), up = randomHold(g, N);
    for (int k = 0; k < N; ++k) {
      us(0, k) = std::sin(0.05 * k);
      us(1, k) = std::cos(0.02 * k);
    }
    for (auto [name, u] : {std::make_pair("ramp_sine", us), std::make_pair("ramp_prbs", up)}) {
      Trajectory t = simulate(s, u, rho, Eigen::VectorXd::Zero(kNx), name, RunRole::validation);
      t.rho = rho.transpose();
      d.sweeps.push_back(t);
    }
  }
  return d;
}

double errorAt(const CompareResult& r, const ErrorCurve& c, int order) {
  for (std::size_t k = 0; k < c.orders.size(); ++k)
    if (c.orders[k] == order) return c.errors[k](r.primary_output);
  return -1;
}

TEST(Compare, ExactLpvSystemIsPredictedToRoundOffByIoromAndBmd) {
  std::mt19937_64 g(test::testSeed());
  const System s = makeSystem(g);
  const Dataset d = makeDataset(s, g, true);
  CompareOptions o;
  o.orders = {2, 4, 6};
  o.detail_order = 6;
  o.grid_sizes = {2, 4};
  const CompareResult r = runComparison(d, o, {}, "synthetic");
  EXPECT_EQ(r.output_names[r.primary_output], "eta1");
  EXPECT_NE(std::find(r.ran.begin(), r.ran.end(), "S1"), r.ran.end());
  EXPECT_NE(std::find(r.ran.begin(), r.ran.end(), "S2"), r.ran.end());
  EXPECT_NE(std::find(r.ran.begin(), r.ran.end(), "S3"), r.ran.end());
  int checked = 0;
  // Round-off level: relative prediction errors of exact models are ~1e-12; 1e-6 % leaves room
  // for the conditioning of the regressions but fails for any misalignment or wrong trim.
  constexpr double kExactPercent = 1e-6;
  for (const auto& c : r.curves) {
    if (c.method != "iorom" && c.method != "bmd") continue;
    EXPECT_LT(errorAt(r, c, 6), kExactPercent) << c.study << " " << c.case_name << " " << c.method;
    EXPECT_GT(errorAt(r, c, 2), 1.0) << "order 2 cannot be exact: " << c.case_name << " " << c.method;
    ++checked;
  }
  // S1: 4 points have sine runs → 3 picked; S2: 2 sweeps; S3: 2 grid sizes. Two exact methods each.
  EXPECT_EQ(checked, 2 * (3 + 2 + 2));
  // aDMDc with r = n_z + 10 exceeds the rank 10 of Ω for these exactly low-rank data: it must either be
  // reported as skipped or run to finite errors — never vanish silently or produce NaN curves.
  const bool admdc_skipped = std::any_of(r.skipped.begin(), r.skipped.end(), [](const std::string& x) {
    return x.find("admdc") != std::string::npos;
  });
  bool admdc_ran = false, admdc_finite = true;
  for (const auto& c : r.curves) {
    if (c.method != "admdc") continue;
    admdc_ran = true;
    for (const auto& e : c.errors) admdc_finite = admdc_finite && e.allFinite();
  }
  EXPECT_TRUE(admdc_skipped || admdc_ran) << "aDMDc neither ran nor was reported as skipped";
  EXPECT_TRUE(admdc_finite) << "aDMDc curves hold NaN / Inf";
  EXPECT_FALSE(r.findings.empty());
  EXPECT_EQ(r.poles.size(), 2u + (r.fit_seconds.count("admdc") ? 1u : 0u));
}

// Model diagnostics against the exact answer: at the true order the fixed bases span every state
// (training and manoeuvre) and the exact operators projected on them, W_jᵀA_jV …, reproduce the
// outputs (the subspace is invariant); at order 2 neither holds.
TEST(Compare, DiagnosticsOnTheExactSystem) {
  std::mt19937_64 g(test::testSeed() + 3);
  const System s = makeSystem(g);
  Dataset d = makeDataset(s, g, true);
  for (auto& p : d.points) {
    LinearModel m;
    m.A = s.T * s.A(p.rho(0)) * s.T.transpose();
    m.B = s.T * s.B;
    m.R = s.T * s.R;
    m.C = s.C * s.T.transpose();
    m.D = s.D;
    m.P = Eigen::MatrixXd::Zero(kNy, kNu);
    p.model = m;
  }
  CompareOptions o;
  o.methods = {Method::iorom, Method::bmd};
  o.orders = {2, 6};
  o.detail_order = 6;
  o.studies = {"S2"};
  o.gramians.source = GramianSource::runs;
  const CompareResult r = runComparison(d, o, {}, "synthetic-with-operators");
  ASSERT_EQ(r.diagnostics.size(), 4u);  // 2 methods × 2 orders
  // Round-off: the states are exactly 6-dimensional, so what lies outside span(V) is ~1e-14 of the
  // norm; 1e-8 % is far above that and far below any truncation (order 2 leaves > 1 %).
  constexpr double kExactPercent = 1e-6, kSpanPercent = 1e-8;
  for (const auto& dg : r.diagnostics) {
    SCOPED_TRACE(dg.method + " n_z = " + std::to_string(dg.order));
    EXPECT_EQ(dg.points, 4);
    if (dg.order == 6) {
      ASSERT_TRUE(std::isfinite(dg.exact_projection_error));
      EXPECT_LT(dg.train_unexplained, kSpanPercent);
      EXPECT_LT(dg.validation_unexplained, kSpanPercent);
      EXPECT_LT(dg.exact_projection_error, kExactPercent);
      EXPECT_LT(dg.output_projection_loss, kSpanPercent);
      EXPECT_LT(dg.fitted_error, kExactPercent);
      EXPECT_LT(dg.max_residual, 1e-10);
      EXPECT_EQ(dg.unstable_points, 0);
    } else {
      EXPECT_GT(dg.train_unexplained, 1.0);
      EXPECT_GT(dg.validation_unexplained, 1.0);
      EXPECT_GT(dg.output_projection_loss, 1.0);
      EXPECT_FALSE(dg.exact_projection_error < 1.0);  // may diverge (inf/NaN): not exact either way
    }
  }
  const std::string md = [&] {
    test::TempDir tmp;
    comparisonReport(r).write(tmp / "rep");
    return test::readText(tmp / "rep/report.md");
  }();
  EXPECT_NE(md.find("error exact operators, same basis"), std::string::npos);
}

TEST(Compare, LeaveOnePointOutWhenThereIsNoSweep) {
  std::mt19937_64 g(test::testSeed() + 1);
  const System s = makeSystem(g);
  const Dataset d = makeDataset(s, g, false);
  CompareOptions o;
  o.methods = {Method::iorom, Method::bmd};
  o.orders = {6};
  o.detail_order = 6;
  const CompareResult r = runComparison(d, o, {}, "synthetic-no-sweep");
  EXPECT_NE(std::find(r.ran.begin(), r.ran.end(), "LOSO"), r.ran.end());
  const auto loso = r.curvesOf("LOSO");
  ASSERT_EQ(loso.size(), 2u * 2u);  // 2 interior points × 2 methods (one validation run each)
  for (const auto* c : loso) EXPECT_LT(errorAt(r, *c, 6), 1e-6) << c->case_name << " " << c->method;
  EXPECT_TRUE(std::any_of(r.skipped.begin(), r.skipped.end(),
                          [](const std::string& x) { return x.find("S2") != std::string::npos; }));
}

TEST(Compare, ReportTablesEqualTheCsvAndPlotsAreNonTrivial) {
  std::mt19937_64 g(test::testSeed() + 2);
  const System s = makeSystem(g);
  const Dataset d = makeDataset(s, g, true);
  CompareOptions o;
  o.methods = {Method::iorom, Method::bmd};
  o.orders = {1, 2, 3, 4, 5, 6};
  o.detail_order = 6;
  o.grid_sizes = {2, 4};
  const CompareResult r = runComparison(d, o, {}, "synthetic");
  test::TempDir tmp;
  comparisonReport(r).write(tmp / "rep");
  for (const char* f :
       {"report.md", "report.html", "S2_errors.csv", "S1_errors.csv", "S3_errors.csv", "S4_errors.csv"})
    ASSERT_TRUE(std::filesystem::exists(tmp / "rep" / f)) << f;
  // Every CSV row appears verbatim (same cells) as a row of the Markdown table.
  const std::string md = test::readText(tmp / "rep/report.md");
  std::istringstream csv(test::readText(tmp / "rep/S2_errors.csv"));
  std::string line;
  std::getline(csv, line);  // header
  int rows = 0;
  while (std::getline(csv, line)) {
    std::string mdrow = "|";
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) mdrow += " " + cell + " |";
    EXPECT_NE(md.find(mdrow), std::string::npos) << mdrow;
    ++rows;
  }
  EXPECT_EQ(rows, 6);
  // The numbers in the CSV are the computed ones.
  std::istringstream csv2(test::readText(tmp / "rep/S2_errors.csv"));
  std::getline(csv2, line);
  std::getline(csv2, line);  // n_z = 1
  const std::string first =
      line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1);
  EXPECT_NEAR(std::stod(first), r.curvesOf("S2").front()->errors[0](r.primary_output),
              1e-3 * r.curvesOf("S2").front()->errors[0](r.primary_output));
  std::size_t svgs = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp / "rep"))
    if (e.path().extension() == ".svg") {
      ++svgs;
      EXPECT_GT(std::filesystem::file_size(e.path()), 2000u) << e.path();
      EXPECT_EQ(test::readText(e.path()).rfind("<svg", 0), 0u);
    }
  EXPECT_GE(svgs, 8u);
  const auto b = test::renderInBrowser(tmp / "rep/report.html", tmp.path());
  if (b.available) {
    EXPECT_EQ(b.exit_code, 0) << b.log;
    EXPECT_EQ(b.log.find("CONSOLE"), std::string::npos) << b.log;
    std::size_t n = 0;
    for (auto p = b.dom.find("<svg"); p != std::string::npos; p = b.dom.find("<svg", p + 1)) ++n;
    EXPECT_EQ(n, svgs);
    if (const char* keep = std::getenv("SNAPROM_SCREENSHOT_DIR"); keep && *keep)
      std::filesystem::copy_file(b.screenshot, std::filesystem::path(keep) / "compare_report.png",
                                 std::filesystem::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace snaprom
