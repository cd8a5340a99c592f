// One CLI grammar (issue "the first hour of a new user"): --print-config is typed JSON that --config
// reads back (positionals and -o included), unknown keys are errors naming the nearest key, one
// order-spec grammar, -o is the output of every command (folders created), --quiet is quiet,
// repeated warnings grouped, `info` describes model files.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lpv_cli_fixture.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;
using test::runCli;

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

class CliGrammar : public test::FittedCliModel {
 protected:
  void SetUp() override { fit("--method iorom --order 5"); }
};

TEST_F(CliGrammar, PrintConfigIsTypedJsonThatConfigReadsBack) {
  const fs::path model2 = tmp / "m2.h5";
  auto r = runCli("fit --print-config --method iorom --order 5 " + q(data) + " -o " + q(model2));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json cfg = nlohmann::json::parse(r.out);
  ASSERT_TRUE(cfg.is_object());
  for (const auto& [key, value] : cfg.items()) {
    EXPECT_NE(key.front(), '-') << key;
    EXPECT_EQ(key.find(','), std::string::npos) << key;
  }
  EXPECT_TRUE(cfg.at("order").is_number_integer()) << cfg.dump();
  EXPECT_EQ(cfg.at("order").get<int>(), 5);
  EXPECT_TRUE(cfg.at("algebraic").is_boolean()) << cfg.dump();
  EXPECT_EQ(cfg.at("input").get<std::string>(), data);  // the positional, by its name
  EXPECT_EQ(cfg.at("output").get<std::string>(), model2.string());
  EXPECT_FALSE(cfg.contains("help"));

  const fs::path file = tmp / "fit.json";
  std::ofstream(file) << cfg.dump(2);
  r = runCli("--config " + q(file) + " fit");  // positionals and -o from the file
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(model2));
  // The same model as the command line gave: identical info output apart from the file name.
  const auto a = runCli("--json info " + q(model)), b = runCli("--json info " + q(model2));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(ja.at("points"), jb.at("points"));
}

TEST_F(CliGrammar, ConfigErrorsAreExitTwoNamingKeyAndValue) {
  const fs::path file = tmp / "bad.json";
  std::ofstream(file) << R"({"ordr": 5})";
  auto r = runCli("--config " + q(file) + " fit " + q(data) + " -o " + q(tmp / "x.h5"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("unknown key 'ordr'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'order'"), std::string::npos) << r.err;

  for (const char* value : {R"("abc")", "4.7", "-3", "[1, 2]", "{}"}) {
    std::ofstream(file) << R"({"order": )" << value << "}";
    r = runCli("--config " + q(file) + " fit --method iorom " + q(data) + " -o " + q(tmp / "x.h5"));
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.err;
    EXPECT_NE(r.err.find("'order'"), std::string::npos) << value << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  }
  std::ofstream(file) << R"({"algebraic": "yes"})";
  r = runCli("--config " + q(file) + " fit --method iorom " + q(data) + " -o " + q(tmp / "x.h5"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("true or false"), std::string::npos) << r.err;

  r = runCli("--config " + q(tmp.path()) + " fit " + q(data) + " -o " + q(tmp / "x.h5"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;

  std::ofstream(file) << R"({"method": "iorom"})";  // required positional missing everywhere
  r = runCli("--config " + q(file) + " fit -o " + q(tmp / "x.h5"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("input is required"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "x.h5"));
}

TEST_F(CliGrammar, OneOrderGrammarEverywhere) {
  // A:STEP:B as in MATLAB: 2, 4 (not {2} as the old fit parser read 2:4:10 as A:B:STEP).
  auto r = runCli("fit --method iorom --orders 2:2:4 " + q(data) + " -o " + q(tmp / "s.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "s_nz2.h5")) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "s_nz3.h5"));
  EXPECT_TRUE(fs::exists(tmp / "s_nz4.h5"));
  for (const char* bad : {"4abc", "2.5:4.9", "1,,3", "5:1", "1:1000000000"}) {
    r = runCli(std::string("fit --method iorom --orders ") + bad + " " + q(data) + " -o " + q(tmp / "b.h5"));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("orders"), std::string::npos) << r.err;
    r = runCli(std::string("compare --orders ") + bad + " " + q(data) + " -o " + q(tmp / "rep"));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "rep"));
}

TEST_F(CliGrammar, OutputFolderWithTrailingSlashAndMissingParentsIsCreated) {
  const fs::path out = tmp.path() / "a" / "b" / "report";
  auto r = runCli("--quiet compare --study S1 --methods iorom --orders 2:3 " + q(data) + " -o " +
                  q(out.string() + "/"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_TRUE(r.err.empty()) << "--quiet printed: " << r.err;
}

TEST_F(CliGrammar, InfoDescribesAModelWithItsPoles) {
  // IOROM of order n_z = n_x on data of an exactly affine system is exact (lpv_cli_fixture.h), so the
  // poles at each grid point are the eigenvalues of A(ρ_j) = A0 + ρ_j A1: basis-invariant.
  auto r = runCli("--json info " + q(model));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("format"), "snaprom-model");
  EXPECT_EQ(j.at("kind"), "lpv");
  EXPECT_EQ(j.at("method"), "iorom");
  EXPECT_EQ(j.at("order"), 5);
  ASSERT_EQ(j.at("points").size(), 3u);
  const test::AffineSystem s = test::cliSystem();
  const double grid[3] = {20, 35, 50};
  for (int p = 0; p < 3; ++p) {
    const auto& pj = j.at("points")[p];
    EXPECT_DOUBLE_EQ(pj.at("rho")[0].get<double>(), grid[p]);
    Eigen::VectorXcd ref = Eigen::EigenSolver<Eigen::MatrixXd>(s.A0 + grid[p] * s.A1).eigenvalues();
    ASSERT_EQ(pj.at("poles").size(), static_cast<std::size_t>(ref.size()));
    double radius = 0;
    for (Eigen::Index i = 0; i < ref.size(); ++i) radius = std::max(radius, std::abs(ref(i)));
    EXPECT_NEAR(pj.at("stability").get<double>(), radius, 1e-8);
    // every reference eigenvalue matched by one pole (fit error of an exact model: round-off)
    for (Eigen::Index i = 0; i < ref.size(); ++i) {
      double best = 1e300;
      for (const auto& z : pj.at("poles"))
        best = std::min(best, std::abs(std::complex<double>(z[0], z[1]) - ref(i)));
      EXPECT_LT(best, 1e-8) << "point " << p << " eigenvalue " << ref(i);
    }
    EXPECT_EQ(pj.at("stable").get<bool>(), radius < 1.0);
  }
  r = runCli("info " + q(model));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("snaprom model, iorom"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("spectral radius"), std::string::npos) << r.out;
}

TEST_F(CliGrammar, QuietPrintsNothingButErrors) {
  auto r = runCli("--quiet fit --method dmdc --orders 2:4 " + q(data) + " -o " + q(tmp / "dm.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  r = runCli("--quiet fit --method dmdc --order 2 " + q(tmp / "missing.h5") + " -o " + q(tmp / "dm.h5"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.h5"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace snaprom
