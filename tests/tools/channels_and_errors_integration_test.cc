// Issue 19, item 6 through the CLI on a small data set of the built-in plant: channel names and units
// go from the data set into model files and exports; `simulate` and `compare` measure an output the
// manoeuvre does not excite (C_l on the symmetric sine ramp: 0 by symmetry, formerly 1e16 %) against
// 1 % of its training range and say so; `plant generate --compress` writes a smaller, readable file.
// References are computed here from the files (h5), not by the library's error code.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/detail/h5.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

class ChannelsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp = new test::TempDir;
    std::ofstream(*tmp / "small.json") << R"({"speeds": [20, 35, 50], "samples": 400, "gramian_samples": 150,
                                            "s1_speeds": [35], "sweep_duration": 1.2})";
    data = (*tmp / "small.h5").string();
    auto r =
        test::runCli("-q plant generate --config '" + (*tmp / "small.json").string() + "' -o '" + data + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    model = (*tmp / "bmd6.h5").string();
    r = test::runCli("-q fit --method bmd --order 6 '" + data + "' -o '" + model + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete tmp; }
  static test::TempDir* tmp;
  static std::string data, model;
};
test::TempDir* ChannelsCli::tmp = nullptr;
std::string ChannelsCli::data, ChannelsCli::model;

const std::vector<std::string> kOutputs = {"eta1", "CL", "Cm", "CD", "Cl", "tip"};
constexpr int kCl = 4;

// Largest peak-to-peak of each output over the training runs of one point, read from the file.
Eigen::VectorXd trainingRange(const std::string& file) {
  const h5::File f = h5::File::open(file);
  const h5::Group pts = f.root().group("points");
  Eigen::VectorXd R;
  for (const auto& id : pts.children()) {
    const h5::Group runs = pts.group(id + "/runs");
    for (const auto& name : runs.children()) {
      const h5::Group run = runs.group(name);
      if (run.stringAttribute("role") != "training") continue;
      const Eigen::MatrixXd y = run.dataset("y").read(h5::Layout::time_major);
      const Eigen::VectorXd p2p = y.rowwise().maxCoeff() - y.rowwise().minCoeff();
      R = R.size() ? Eigen::VectorXd(R.cwiseMax(p2p)) : p2p;
    }
  }
  return R;
}

TEST_F(ChannelsCli, ModelFileCarriesNamesUnitsAndTrainingRange) {
  const h5::File f = h5::File::open(model);
  const h5::Group root = f.root();
  EXPECT_EQ(root.stringsAttribute("output_names"), kOutputs);
  EXPECT_EQ(root.stringsAttribute("input_names"),
            (std::vector<std::string>{"alpha", "p", "q", "r", "F_s", "F_as"}));
  EXPECT_EQ(root.stringsAttribute("input_units")[0], "rad");
  EXPECT_EQ(root.stringsAttribute("input_units")[1], "rad/s");
  EXPECT_EQ(root.stringsAttribute("output_units")[5], "m");
  EXPECT_EQ(root.group("grid").stringsAttribute("parameter_units"), (std::vector<std::string>{"m/s"}));
  const std::vector<double> r = root.doublesAttribute("output_range");
  const Eigen::VectorXd ref = trainingRange(data);
  ASSERT_EQ(static_cast<Eigen::Index>(r.size()), ref.size());
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_DOUBLE_EQ(r[i], ref(static_cast<Eigen::Index>(i))) << i;
}

TEST_F(ChannelsCli, ExportsCarryNamesAndUnits) {
  const std::string h = (*tmp / "m.h").string(), mat = (*tmp / "m.mat").string();
  auto r = test::runCli("export '" + model + "' --format c-header -o '" + h + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = test::readText(h);
  EXPECT_NE(
      text.find("snaprom_output_names[SNAPROM_NY] = {\"eta1\", \"CL\", \"Cm\", \"CD\", \"Cl\", \"tip\"}"),
      std::string::npos)
      << text.substr(0, 2000);
  EXPECT_NE(text.find("snaprom_input_units[SNAPROM_NU] = {\"rad\", \"rad/s\""), std::string::npos);
  EXPECT_NE(text.find("u[0] alpha (rad)"), std::string::npos);
  EXPECT_NE(text.find("rho[0] V (m/s)"), std::string::npos);
  r = test::runCli("export '" + model + "' --format mat -o '" + mat + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = test::readText(mat);  // MAT v5 stores variable names and char data plainly
  for (const char* v : {"output_names", "output_units", "input_names", "input_units", "parameter_units"})
    EXPECT_NE(bytes.find(v), std::string::npos) << v;
  r = test::runCli("export '" + model + "' --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["output_names"], kOutputs);
  EXPECT_EQ(j["grid"]["parameter_units"][0], "m/s");
}

TEST_F(ChannelsCli, SimulateMeasuresAnUnexcitedOutputAgainstTheFloor) {
  const std::string pred = (*tmp / "p.h5").string();
  const auto r = test::runCli("--json simulate '" + model + "' --input '" + data +
                              "' --run sweeps/ramp_sine -o '" + pred + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NE(j["error_rule"].get<std::string>().find("f = 1 %"), std::string::npos) << j["error_rule"];
  ASSERT_EQ(j["error_percent"].size(), 6u);
  // The recorded C_l of the symmetric manoeuvre is 0 to round-off; the others respond.
  const Eigen::MatrixXd y =
      h5::File::open(data).root().dataset("sweeps/ramp_sine/y").read(h5::Layout::time_major);
  const Eigen::MatrixXd yhat = h5::File::open(pred).root().dataset("y").read(h5::Layout::time_major);
  const Eigen::VectorXd R = trainingRange(data);
  ASSERT_LT(y.row(kCl).cwiseAbs().maxCoeff(), 1e-12 * R(kCl));
  for (int i = 0; i < 6; ++i) {
    const double e = j["error_percent"][i].get<double>();
    EXPECT_TRUE(std::isfinite(e)) << kOutputs[i];
    EXPECT_EQ(j["error_floored"][i].get<bool>(), i == kCl) << kOutputs[i];
  }
  // Against the floor: ‖y − ŷ‖₂ / (0.01 R √M) in % (output lag 0 on the plant, trim of C_l = 0).
  const double M = static_cast<double>(y.cols());
  const double ref = 100.0 * (y.row(kCl) - yhat.row(kCl)).norm() / (0.01 * R(kCl) * std::sqrt(M));
  EXPECT_NEAR(j["error_percent"][kCl].get<double>(), ref, 1e-9 * ref);
  EXPECT_LT(j["error_percent_absolute"][kCl].get<double>(), 1e6);  // formerly 1e16
}

TEST_F(ChannelsCli, CompareStatesTheRuleAndListsFlooredOutputs) {
  const std::string rep = (*tmp / "rep").string();
  const auto r = test::runCli("-q --json compare '" + data +
                              "' --methods bmd --orders 2,6 --detail-order 6 --study S2,S4 -o '" + rep + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NE(j["error_rule"].get<std::string>().find("f = 1 %"), std::string::npos);
  EXPECT_EQ(j["output_units"][0], "kg^0.5 m");
  bool floored_cl = false;
  for (const auto& c : j["curves"]) {
    for (const auto& e : c["errors_percent"])
      for (const auto& v : e) EXPECT_LT(v.get<double>(), 1e6) << c["case"];
    if (c["case"] == "sweeps/ramp_sine") floored_cl = floored_cl || c["error_floored"][0][kCl].get<bool>();
  }
  EXPECT_TRUE(floored_cl);
  const std::string md = test::readText(std::filesystem::path(rep) / "report.md");
  EXPECT_NE(md.find("max(‖y − ȳ(ρ)‖₂, f·R·√M)"), std::string::npos);
  EXPECT_NE(md.find("Cl on sweeps/ramp_sine"), std::string::npos);
}

TEST_F(ChannelsCli, PlantGenerateCompress) {
  const std::string z = (*tmp / "small-z.h5").string();
  auto r = test::runCli("-q plant generate --config '" + (*tmp / "small.json").string() +
                        "' --compress -o '" + z + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(std::filesystem::file_size(z), std::filesystem::file_size(data));
  // Same content: the fit from the compressed file writes the same model.
  const std::string m2 = (*tmp / "bmd6z.h5").string();
  r = test::runCli("-q fit --method bmd --order 6 '" + z + "' -o '" + m2 + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Eigen::MatrixXd F1 = h5::File::open(model).root().dataset("points/P001/F").read(h5::Layout::natural);
  const Eigen::MatrixXd F2 = h5::File::open(m2).root().dataset("points/P001/F").read(h5::Layout::natural);
  EXPECT_TRUE(test::matricesNear(F2, F1, 0.0, "F of P001, compressed vs plain file"));
  r = test::runCli("-q plant generate --config '" + (*tmp / "small.json").string() + "' --compress 12 -o '" +
                   z + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace snaprom
