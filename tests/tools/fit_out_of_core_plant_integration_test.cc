// Issue 13 check on a second plant configuration (the typical section A2D, small and fast, 5 speeds):
// BMD (n_z = 6, 14, 30) with each Gramian source — the runs (impulse + adjoint; impulse +
// initial-state without adjoint runs), the stored operators (`plant export-linear`), the identified
// model — and IOROM (n_z = 10, 20, 30) by both POD routes, fitted out of core (--out-of-core, chunks
// of 64 columns), predict the same ramp_sine outputs as the in-memory fits to ≤ 1e-8 relative; both
// paths report the same Gramian source.
#include "tools/ooc_plant_fixture.h"

#include <fstream>

namespace snaprom {
namespace {

constexpr double kTol = 1e-8;  // issue 13

class FitOutOfCorePlant : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::cliPath().empty()) return;
    tmp = std::make_unique<test::TempDir>();
    auto config = [&](const std::string& name, bool adjoint) {
      nlohmann::json j =
          nlohmann::json::parse(test::readText(test::sourceDir() / "datasets/standard/typical_section.json"));
      j["speeds"] = {20.0, 30.0, 40.0, 50.0, 60.0};
      j["adjoint_runs"] = adjoint;
      j["s1_speeds"] = nlohmann::json::array();
      j["sweep_signals"] = {"sine"};
      j["initial_state_directions"] = 32;
      const auto cfg = *tmp / (name + ".json"), out = *tmp / (name + ".h5");
      std::ofstream(cfg) << j.dump();
      auto r = test::runCli("-q plant generate --config '" + cfg.string() + "' -o '" + out.string() + "'");
      EXPECT_EQ(r.exit_code, 0) << r.err;
      return out.string();
    };
    with_adjoint = config("adjoint", true);
    without_adjoint = config("initial", false);
    auto r = test::runCli("-q plant export-linear '" + with_adjoint + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { tmp.reset(); }
  void SetUp() override {
    if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  }
  static inline std::unique_ptr<test::TempDir> tmp;
  static inline std::string with_adjoint, without_adjoint;
};

const char* kOoc = "--out-of-core";

TEST_F(FitOutOfCorePlant, BmdEveryGramianSource) {
  const std::vector<int> orders{6, 14, 30};
  double worst = 0;
  worst = std::max(worst, test::compareFits(with_adjoint, tmp->path(), "bmd", "automatic", orders, kOoc, kTol,
                                            "bmd runs (adjoint)"));
  worst = std::max(worst, test::compareFits(without_adjoint, tmp->path(), "bmd", "automatic", orders, kOoc,
                                            kTol, "bmd runs (initial-state)"));
  worst = std::max(
      worst, test::compareFits(with_adjoint, tmp->path(), "bmd", "model", orders, kOoc, kTol, "bmd model"));
  worst = std::max(worst, test::compareFits(with_adjoint, tmp->path(), "bmd", "identified", orders, kOoc,
                                            kTol, "bmd identified (exact POD)"));
  worst = std::max(worst, test::compareFits(with_adjoint, tmp->path(), "bmd", "identified", orders,
                                            std::string(kOoc) + " --svd-route iterated", kTol,
                                            "bmd identified (iterated POD)"));
  std::printf("typical section, BMD: worst %.2e\n", worst);
}

TEST_F(FitOutOfCorePlant, IoromBothPodRoutes) {
  const std::vector<int> orders{10, 20, 30};
  test::compareFits(with_adjoint, tmp->path(), "iorom", "", orders, std::string(kOoc) + " --svd-route exact",
                    kTol, "iorom exact");
  test::compareFits(with_adjoint, tmp->path(), "iorom", "", orders,
                    std::string(kOoc) + " --svd-route iterated", kTol, "iorom iterated");
}

// The runs route is reported and taken by both paths; without adjoint runs the initial-state factor.
TEST_F(FitOutOfCorePlant, ReportsRouteAndSource) {
  const std::string out = (tmp->path() / "rep.h5").string();
  const nlohmann::json j = test::fitJson("--method bmd --order 6 " + std::string(kOoc) + " '" +
                                         without_adjoint + "' -o '" + out + "'");
  ASSERT_TRUE(j.contains("memory"));
  EXPECT_EQ(j["memory"]["gramian_source"], "runs");
  EXPECT_EQ(j["memory"]["gramian_run_passes"], 1);
  EXPECT_EQ(j["memory"]["factor_passes"], 4 * 5);
  const auto r = test::runCli("-q fit --method iorom --order 10 --svd-route iterated " + std::string(kOoc) +
                              " '" + with_adjoint + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("route: out of core"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("POD iterated"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("residual estimate"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace snaprom
