// Dataset generator: contents and roles of the standard set (on a reduced configuration), seeded
// byte-identical repeats through the file format, the sweep scheduling, the exported operators, and
// bad configurations (negative speed, zero panels, unknown input, dt <= 0, above flutter).
#include "solvers/dataset_generator.h"

#include <gtest/gtest.h>

#include <omp.h>

#include <cstring>
#include <fstream>

#include "core/error.h"
#include "io/dataset_file.h"
#include "solvers/wing.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// REF wing, two speeds, short runs: same code paths as the default set at 1/20 of the cost.
nlohmann::json smallWing() {
  return {{"speeds", {20.0, 30.0}}, {"samples", 400},
          {"gramian_samples", 60},  {"initial_state_directions", 2},
          {"s1_speeds", {30.0}},    {"sweep_start", 20.0},
          {"sweep_end", 30.0},      {"sweep_duration", 0.3}};
}

void expectSameArrays(const Trajectory& a, const Trajectory& b, const std::string& what) {
  ASSERT_EQ(a.x.rows(), b.x.rows()) << what;
  ASSERT_EQ(a.x.cols(), b.x.cols()) << what;
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), sizeof(double) * a.x.size()), 0) << what << "/x";
  EXPECT_EQ(std::memcmp(a.u.data(), b.u.data(), sizeof(double) * a.u.size()), 0) << what << "/u";
  EXPECT_EQ(std::memcmp(a.y.data(), b.y.data(), sizeof(double) * a.y.size()), 0) << what << "/y";
  EXPECT_EQ(a.rho.size(), b.rho.size());
  if (a.rho.size()) {
    EXPECT_EQ(std::memcmp(a.rho.data(), b.rho.data(), sizeof(double) * a.rho.size()), 0) << what;
  }
}

TEST(DatasetGenerator, DefaultOptionsAreTheSeedStandardSet) {
  const DatasetGeneratorOptions o;
  EXPECT_EQ(o.plant, "wing");
  const auto j = o.toJson();
  ASSERT_EQ(j["speeds"].size(), 16u);
  EXPECT_EQ(j["speeds"][0].get<double>(), 20.0);
  EXPECT_EQ(j["speeds"][15].get<double>(), 50.0);
  EXPECT_EQ(o.samples, 500);
  EXPECT_EQ(o.training_signal, "impulse");
  EXPECT_NO_THROW(o.validate());
}

TEST(DatasetGenerator, ContentsRolesAndSizes) {
  const auto r = generateDataset(DatasetGeneratorOptions::fromJson(smallWing()));
  const Dataset& d = r.dataset;
  ASSERT_EQ(d.points.size(), 2u);
  EXPECT_DOUBLE_EQ(d.dt, 0.006);
  EXPECT_EQ(d.nx(), 565);  // docs/plant.md §2.7 REF
  EXPECT_EQ(d.channels.inputs.size(), 6u);
  for (const auto& g : d.points) {
    EXPECT_EQ(g.runsWithRole(RunRole::training).size(), 1u);
    const auto imp = g.runsWithRole(RunRole::impulse);
    ASSERT_EQ(imp.size(), 6u);
    for (int c = 0; c < 6; ++c) {
      EXPECT_EQ(imp[static_cast<std::size_t>(c)]->channel, c);
      EXPECT_EQ(imp[static_cast<std::size_t>(c)]->u(c, 0), imp[static_cast<std::size_t>(c)]->amplitude);
      EXPECT_EQ(imp[static_cast<std::size_t>(c)]->u.cwiseAbs().sum(),
                imp[static_cast<std::size_t>(c)]->amplitude);
      EXPECT_EQ(imp[static_cast<std::size_t>(c)]->samples(), 61);
    }
    EXPECT_DOUBLE_EQ(imp[0]->amplitude, M_PI / 180.0);  // α 1°
    EXPECT_DOUBLE_EQ(imp[1]->amplitude, 0.2);           // p 0.2 rad/s
    EXPECT_DOUBLE_EQ(imp[4]->amplitude, M_PI / 90.0);   // F_s 2°
    const auto ini = g.runsWithRole(RunRole::initial_state);
    ASSERT_EQ(ini.size(), 2u);
    // x_0 = c d_l with unit, orthogonal directions.
    const Eigen::VectorXd d0 = ini[0]->x.col(0) / ini[0]->amplitude,
                          d1 = ini[1]->x.col(0) / ini[1]->amplitude;
    EXPECT_NEAR(d0.norm(), 1.0, 1e-12);
    EXPECT_NEAR(d0.dot(d1), 0.0, 1e-10);
    EXPECT_EQ(ini[0]->u.cwiseAbs().maxCoeff(), 0.0);
    const auto& tr = *g.runsWithRole(RunRole::training)[0];
    EXPECT_EQ(tr.samples(), 401);
    EXPECT_EQ((tr.u.array() != 0.0).count(), 12);  // 12 impulses, authors' protocol
    EXPECT_EQ(g.rho.size(), 1);
    EXPECT_LT(std::stod(g.attributes.at("spectral_radius")), 1.0);
  }
  EXPECT_EQ(d.points[1].runsWithRole(RunRole::validation).size(), 2u);  // sine (S1 speed 30) + PRBS
  EXPECT_EQ(d.points[0].runsWithRole(RunRole::validation).size(), 1u);  // PRBS only
  ASSERT_EQ(d.sweeps.size(), 3u);
  for (const auto& s : d.sweeps) {
    EXPECT_EQ(s.samples(), 51);  // 0.3 s / 0.006
    EXPECT_DOUBLE_EQ(s.rho(0, 0), 20.0);
    EXPECT_DOUBLE_EQ(s.rho(0, 50), 30.0);
  }
  std::cout << r.summary() << "\n";
  // REF plant [P] spectral radii 0.97497 (V = 20) and 0.96423 (V = 30), printed with 5 decimals; and the
  // dense eigenvalues of the explicit A (Arnoldi converged to 1e-12, so 1e-10 leaves only round-off).
  EXPECT_NEAR(r.points[0].spectral_radius, 0.97497, 5e-6);
  EXPECT_NEAR(r.points[1].spectral_radius, 0.96423, 5e-6);
  for (int j = 0; j < 2; ++j) {
    const WingEigenResult e =
        eigenAnalysis(WingPlant(WingConfig(), d.points[static_cast<std::size_t>(j)].rho(0)));
    EXPECT_NEAR(r.points[static_cast<std::size_t>(j)].spectral_radius, e.spectral_radius, 1e-10) << j;
  }
}

TEST(DatasetGenerator, AdjointRunsAreTheTransposedExplicitRecursion) {
  // p_0 = Cᵀ e_j, p_{k+1} = Aᵀ p_k with the exact explicit operators (docs/design.md §4.2); the generator
  // uses the matrix-free adjoint step, equal up to the round-off of the two factorisations (1e-12 as for the
  // forward paths, docs/plant.md §2.5).
  auto r = generateDataset(DatasetGeneratorOptions::fromJson(smallWing()));
  addLinearModels(r.dataset);
  for (const auto& g : r.dataset.points) {
    const auto& m = *g.model;
    const auto adj = g.runsWithRole(RunRole::adjoint);
    ASSERT_EQ(adj.size(), 6u) << g.id;
    for (const Trajectory* t : adj) {
      ASSERT_EQ(t->samples(), 61);
      Eigen::MatrixXd P(m.nx(), 61);
      P.col(0) = m.C.row(t->channel).transpose();
      for (int k = 0; k < 60; ++k) P.col(k + 1) = m.A.transpose() * P.col(k);
      EXPECT_TRUE(test::matricesNear(t->x, P, 1e-12, g.id + "/" + t->name));
      EXPECT_EQ(t->u.cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

TEST(DatasetGenerator, ThreadCountDoesNotChangeTheData) {
  // OpenMP runs the speeds in parallel; each point's arithmetic is serial, so 1 and 2 threads give
  // the same arrays bit for bit.
  auto j = smallWing();
  j["speeds"] = {20.0, 24.0, 30.0};
  const auto opt = DatasetGeneratorOptions::fromJson(j);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = generateDataset(opt);
  omp_set_num_threads(2);
  const auto b = generateDataset(opt);
  omp_set_num_threads(saved);
  ASSERT_EQ(a.dataset.points.size(), b.dataset.points.size());
  for (std::size_t p = 0; p < a.dataset.points.size(); ++p) {
    const auto &ga = a.dataset.points[p], &gb = b.dataset.points[p];
    ASSERT_EQ(ga.runs.size(), gb.runs.size());
    for (std::size_t k = 0; k < ga.runs.size(); ++k)
      expectSameArrays(ga.runs[k], gb.runs[k], ga.id + "/" + ga.runs[k].name);
    EXPECT_EQ(a.points[p].spectral_radius, b.points[p].spectral_radius);
  }
  ASSERT_EQ(a.dataset.sweeps.size(), b.dataset.sweeps.size());
  for (std::size_t s = 0; s < a.dataset.sweeps.size(); ++s)
    expectSameArrays(a.dataset.sweeps[s], b.dataset.sweeps[s], a.dataset.sweeps[s].name);
}

TEST(DatasetGenerator, SameConfigGivesIdenticalFilesApartFromTheTimestamp) {
  test::TempDir tmp;
  const auto opt = DatasetGeneratorOptions::fromJson(smallWing());
  writeDataset(generateDataset(opt).dataset, (tmp / "a.h5").string());
  writeDataset(generateDataset(opt).dataset, (tmp / "b.h5").string());
  const Dataset a = readDataset((tmp / "a.h5").string()), b = readDataset((tmp / "b.h5").string());
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t j = 0; j < a.points.size(); ++j) {
    ASSERT_EQ(a.points[j].runs.size(), b.points[j].runs.size());
    for (std::size_t r = 0; r < a.points[j].runs.size(); ++r) {
      EXPECT_EQ(a.points[j].runs[r].name, b.points[j].runs[r].name);
      EXPECT_EQ(a.points[j].runs[r].amplitude, b.points[j].runs[r].amplitude);
      expectSameArrays(a.points[j].runs[r], b.points[j].runs[r],
                       a.points[j].id + "/" + a.points[j].runs[r].name);
    }
    EXPECT_EQ(a.points[j].attributes, b.points[j].attributes);
  }
  ASSERT_EQ(a.sweeps.size(), b.sweeps.size());
  for (std::size_t s = 0; s < a.sweeps.size(); ++s)
    expectSameArrays(a.sweeps[s], b.sweeps[s], a.sweeps[s].name);
  auto ra = a.attributes, rb = b.attributes;
  ASSERT_TRUE(ra.count("generated_at"));
  ra.erase("generated_at");
  rb.erase("generated_at");
  EXPECT_EQ(ra, rb);
  // A different seed changes the training impulse order.
  auto j2 = smallWing();
  j2["seed"] = 4;
  const auto c = generateDataset(DatasetGeneratorOptions::fromJson(j2));
  EXPECT_GT((c.dataset.points[0].runs[0].u - a.points[0].runs[0].u).cwiseAbs().maxCoeff(), 0.0);
}

TEST(DatasetGenerator, ConstantSpeedSweepEqualsTheFrozenPlant) {
  // With V(t) ≡ a grid speed the interpolated LPV plant is that grid plant: the PRBS sweep must equal
  // the fixed-speed PRBS validation run bit for bit (same input, same x_0).
  auto j = smallWing();
  j["sweep_start"] = 30.0;
  j["sweep_end"] = 30.0;
  j["sweep_duration"] = 2.4;  // 400 steps = samples
  j["sweep_signals"] = {"prbs"};
  const auto r = generateDataset(DatasetGeneratorOptions::fromJson(j));
  const Trajectory* v = r.dataset.points[1].runsWithRole(RunRole::validation).back();
  ASSERT_EQ(v->name, "validation_prbs");
  const Trajectory& s = r.dataset.sweeps[0];
  EXPECT_TRUE(test::matricesNear(s.x, v->x, 1e-14, "sweep x vs frozen"));
  EXPECT_TRUE(test::matricesNear(s.y, v->y, 1e-14, "sweep y vs frozen"));
}

TEST(DatasetGenerator, ExportedOperatorsReproduceTheRuns) {
  // Typical section (cheap explicit operators): x_{k+1} = A x_k + B u_k + R u_{k+1}, y = C x + D u.
  nlohmann::json j = {{"plant", "typical_section"},
                      {"typical_section",
                       {{"panels", 8},
                        {"wake_panels", 40},
                        {"semi_chord", 0.15},
                        {"omega_theta", 200.0},
                        {"density", 1.225}}},
                      {"speeds", {20.0, 30.0, 40.0}},
                      {"samples", 400},
                      {"gramian_samples", 100},
                      {"initial_state_directions", 3},
                      {"s1_speeds", {30.0}},
                      {"sweep_start", 20.0},
                      {"sweep_end", 40.0},
                      {"sweep_duration", 1.0}};
  auto r = generateDataset(DatasetGeneratorOptions::fromJson(j));
  EXPECT_EQ(r.dataset.nx(), 8 + 40 + 8);
  addLinearModels(r.dataset);
  for (const auto& g : r.dataset.points) {
    ASSERT_TRUE(g.model.has_value());
    const auto& m = *g.model;
    const Trajectory& t = g.runs.front();
    const Eigen::Index T = t.samples() - 1;
    const Eigen::MatrixXd X1 = m.A * t.x.leftCols(T) + m.B * t.u.leftCols(T) + m.R * t.u.rightCols(T);
    EXPECT_TRUE(test::matricesNear(X1, t.x.rightCols(T), 1e-12, g.id + " state recursion"));
    EXPECT_TRUE(test::matricesNear(m.C * t.x + m.D * t.u, t.y, 1e-12, g.id + " outputs"));
  }
  // Impulse runs act through B and R (docs/design.md §4.1): x_0 = R a e_c (the state consistent with u_0 from
  // trim), x_1 = (A R + B) a e_c. α enters the typical section only through R (B = 0 in that column),
  // so an impulse from x_0 = 0 would give an identically zero run.
  for (const auto& g : r.dataset.points) {
    const auto& m = *g.model;
    for (const Trajectory* t : g.runsWithRole(RunRole::impulse)) {
      const Eigen::VectorXd e = Eigen::VectorXd::Unit(m.B.cols(), t->channel) * t->amplitude;
      EXPECT_GT(t->x.cwiseAbs().maxCoeff(), 0.0) << g.id << "/" << t->name << " is identically zero";
      EXPECT_TRUE(test::matricesNear(t->x.col(0), m.R * e, 1e-12, g.id + "/" + t->name + " x0"));
      EXPECT_TRUE(
          test::matricesNear(t->x.col(1), m.A * m.R * e + m.B * e, 1e-12, g.id + "/" + t->name + " x1"));
    }
  }
  auto bad = r.dataset;
  bad.attributes.erase("generator_options");
  EXPECT_THROW(addLinearModels(bad), InputError);
}

TEST(DatasetGenerator, StandardRecipesAreValid) {
  // datasets/standard/*.json load and validate; the default recipe equals the built-in defaults.
  for (const char* f : {"seed003_wing.json", "seed003_wing_grid8.json", "typical_section.json"}) {
    std::ifstream in(test::sourceDir() / "datasets/standard" / f);
    ASSERT_TRUE(in) << f;
    nlohmann::json j;
    in >> j;
    EXPECT_NO_THROW(DatasetGeneratorOptions::fromJson(j)) << f;
  }
  std::ifstream in(test::sourceDir() / "datasets/standard/seed003_wing.json");
  nlohmann::json j;
  in >> j;
  nlohmann::json a = DatasetGeneratorOptions::fromJson(j).toJson(), b = DatasetGeneratorOptions{}.toJson();
  // The recipe spells out the docs/plant.md §2.6 amplitudes that the defaults leave implicit.
  EXPECT_DOUBLE_EQ(a["amplitudes"]["alpha"].get<double>(), M_PI / 180.0);
  EXPECT_DOUBLE_EQ(a["amplitudes"]["q"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(a["amplitudes"]["F_as"].get<double>(), M_PI / 90.0);
  a.erase("amplitudes");
  b.erase("amplitudes");
  EXPECT_EQ(a, b) << a.dump() << "\n" << b.dump();
}

void expectOptionError(const nlohmann::json& j, const std::string& needle) {
  try {
    generateDataset(DatasetGeneratorOptions::fromJson(j));
    FAIL() << "no error for " << j.dump();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(DatasetGenerator, BadConfigurations) {
  expectOptionError({{"speeds", {-20.0, 30.0}}}, "speeds[0]");
  expectOptionError({{"wing", {{"chord_panels", 0}}}}, "chord_panels");
  expectOptionError({{"amplitudes", {{"elevator", 0.1}}}}, "unknown input name");
  expectOptionError({{"impulse_inputs", {"alpha", "rudder"}}}, "rudder");
  expectOptionError({{"dt", 0.0}}, "dt");
  expectOptionError({{"dt", -0.006}}, "dt");
  expectOptionError({{"wing", {{"dt", 0.0}}}}, "dt");
  expectOptionError({{"no_such_key", 1}}, "no_such_key");
  expectOptionError({{"speeds", {30.0, 20.0}}}, "increasing");
  expectOptionError({{"samples", 100}}, "samples");
  // REF flutters at 70.8 m/s (docs/plant.md V7): 80 m/s is unstable.
  auto j = smallWing();
  j["speeds"] = {20.0, 80.0};
  j["sweeps"] = false;
  expectOptionError(j, "unstable");
  j["allow_unstable"] = true;
  j["validation"] = false;
  const auto r = generateDataset(DatasetGeneratorOptions::fromJson(j));
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_EQ(r.warnings.front().code, "unstable");
  EXPECT_GT(r.points[1].spectral_radius, 1.0);
}

}  // namespace
}  // namespace snaprom
