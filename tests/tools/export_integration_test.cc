// `snaprom export`: JSON with the model file's content, a C header that compiles, a .mat file, clear
// errors, and DMDc/aDMDc banks refused by the exports that are for interpolating local models.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "io/mat_file.h"
#include "lpv/model_file.h"
#include "lpv_cli_fixture.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

class ExportCli : public test::FittedCliModel {
 protected:
  void SetUp() override { fit("--method iorom --order 3"); }
};

TEST_F(ExportCli, JsonMatchesTheModelFile) {
  const auto r = test::runCli("export '" + model + "' --format json -o '" + (tmp / "m.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(test::readText(tmp / "m.json"));
  const LpvModel m = readModelFile(model);
  EXPECT_EQ(j["method"], "iorom");
  EXPECT_EQ(j["order"], 3);
  EXPECT_EQ(j["points"]["P002"]["F"][1][2].get<double>(), m.points[2].F(1, 2));
  EXPECT_EQ(j["basis"]["V"].size(), 5u);
  EXPECT_EQ(j["options"]["method"], "iorom");
}

TEST_F(ExportCli, CHeaderToStdoutCompiles) {
  if (std::system("cc --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no C compiler";
  const auto r = test::runCli("export '" + model + "' --format c-header --prefix rom");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ofstream((tmp / "rom.h").string()) << r.out;
  std::ofstream((tmp / "t.c").string()) << "#include \"rom.h\"\nint main(void) { return ROM_NZ == 3 && "
                                           "ROM_NG == 3 && rom_D[1][0][1] != 0.0 ? 0 : 1; }\n";
  const std::string cmd = "cc -std=c99 -Wall -Werror -I'" + tmp.path().string() + "' -o '" +
                          (tmp / "t").string() + "' '" + (tmp / "t.c").string() + "' && '" +
                          (tmp / "t").string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

TEST_F(ExportCli, BadInput) {
  auto r = test::runCli("export '" + model + "' --format yaml");
  EXPECT_EQ(r.exit_code, 2);
  r = test::runCli("export '" + data + "' --format json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("dataset file"), std::string::npos) << r.err;
  r = test::runCli("export '" + model + "' --format c-header --prefix 1x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("prefix"), std::string::npos) << r.err;
}

TEST_F(ExportCli, MatFile) {
  const std::string mat = (tmp / "m.mat").string();
  auto r = test::runCli("export '" + model + "' --format mat -o '" + mat + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const LpvModel m = readModelFile(model);
  const MatFile f(mat);
  EXPECT_EQ(f.version(), "v5");
  EXPECT_TRUE(test::matricesNearAbs(f.read("grid_rho"), m.grid.points(), 0.0, "grid_rho"));
  EXPECT_TRUE(test::matricesNearAbs(f.read("ybar").col(2), m.points[2].ybar, 0.0, "ybar(:, 3)"));
  EXPECT_TRUE(test::matricesNearAbs(f.read("V"), m.V, 0.0, "V"));
  EXPECT_EQ(f.read("n_z")(0, 0), 3.0);
  r = test::runCli("export '" + model + "' --format mat --no-basis -o '" + mat + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(MatFile(mat).has("V"));
  // A binary file needs -o; the model file is never the output.
  r = test::runCli("export '" + model + "' --format mat");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("-o"), std::string::npos) << r.err;
  r = test::runCli("export '" + model + "' --format mat -o '" + model + "'");
  EXPECT_EQ(r.exit_code, 2);
}

class ExportBankCli : public test::FittedCliModel {
 protected:
  void SetUp() override { fit("--method admdc --order 3"); }
};

TEST_F(ExportBankCli, InterpolatingExportsRefuseTheBank) {
  for (const char* format : {"mat", "c-header"}) {
    const std::string out = (tmp / (std::string("b.") + format)).string();
    const auto r = test::runCli("export '" + model + "' --format " + format + " -o '" + out + "'");
    EXPECT_EQ(r.exit_code, 2) << format;
    EXPECT_NE(r.err.find("bank of independent local models"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("must not be interpolated"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(model), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << out;
  }
  // The JSON is a dump of the file (bank included) and says what it is.
  const auto r = test::runCli("export '" + model + "' --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "bank");
  EXPECT_EQ(j["method"], "admdc");
  EXPECT_TRUE(j.contains("bank"));
}

}  // namespace
}  // namespace snaprom
