// `snaprom reduce --stability-rate` (seed 002 Sec. III-C) end to end on the rotated-frame system of
// tests/mor/rate_stability_test.cc: A(θ) = R(θ)[−1 k; 0 −1]R(θ)ᵀ at 8 angles, B = C = I. At full order
// (n_z = n_x = 2) the fixed basis V is square and W_kᵀ = V⁻¹, so the reduced model is a constant
// similarity of the full one and keeps its certificates (P → VᵀPV). With a constant P (degree 0) the
// certificate exists iff A₀ + A₀ᵀ ≺ 0 iff k < 2 (the averaging argument of that file), for any rate.
// The report names the check and its source; the JSON carries status and margin.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "io/dataset_file.h"
#include "lpv/model_file.h"
#include "mor/rate_stability.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Dataset rotatedDataset(double k) {
  Dataset d;
  d.dt = 0.0;
  d.parameter_names = {"theta"};
  Eigen::Matrix2d A0;
  A0 << -1, k, 0, -1;
  for (int i = 0; i < 8; ++i) {
    const double t = 2 * M_PI * i / 8;
    Eigen::Matrix2d R;
    R << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    GridPoint p;
    p.id = "P00" + std::to_string(i);
    p.rho = Eigen::VectorXd::Constant(1, t);
    LinearModel m;
    m.A = R * A0 * R.transpose();
    m.B = Eigen::MatrixXd::Identity(2, 2);
    m.C = Eigen::MatrixXd::Identity(2, 2);
    m.D = Eigen::MatrixXd::Zero(2, 2);
    p.model = m;
    Trajectory tr;
    tr.name = "train";
    tr.u = Eigen::MatrixXd::Zero(2, 3);
    tr.y = Eigen::MatrixXd::Zero(2, 3);
    tr.x = Eigen::MatrixXd::Zero(2, 3);
    p.runs.push_back(tr);
    d.points.push_back(p);
  }
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ReduceStabilityCli, QuadraticCertificateFollowsTheAnalyticThreshold) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  for (double k : {1.9, 2.1}) {
    writeDataset(rotatedDataset(k), (tmp / "d.h5").string());
    const auto r = test::runCli(
        "--json reduce --method oblique --order 2 --stability-rate 50 --stability-degree 0 d.h5 -o m.h5 "
        "--report rep",
        tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("rate_stability").at("status"), k < 2 ? "certified" : "not_certified")
        << k << ": " << r.out;
    EXPECT_EQ(j.at("rate_stability_status"), j.at("rate_stability").at("status"));
    if (k < 2) {
      EXPECT_GT(j.at("rate_stability").at("margin").get<double>(), 0);
    }
    // The library on the written model gives the same answer.
    RateStabilityOptions o;
    o.rate = {50.0};
    o.degree = 0;
    const RateStabilityResult lib = rateBoundedStability(readModelFile((tmp / "m.h5").string()), o);
    EXPECT_EQ(toString(lib.status), j.at("rate_stability").at("status").get<std::string>());
    const std::string md = slurp(tmp / "rep" / "report.md");
    EXPECT_NE(md.find("Rate-bounded stability of the reduced model"), std::string::npos);
    EXPECT_NE(md.find("Checks and their sources"), std::string::npos);
    EXPECT_NE(md.find("seed 000 eq. (33)"), std::string::npos);
    EXPECT_NE(md.find("seed 002 Sec. III-C"), std::string::npos);
  }
  // Bad rate lists are refused with exit code 2 and the option named.
  const auto bad =
      test::runCli("reduce --method oblique --order 2 --stability-rate 1,x d.h5 -o b.h5", tmp.path());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("stability-rate"), std::string::npos) << bad.err;
  const auto neg =
      test::runCli("reduce --method oblique --order 2 --stability-rate -1 d.h5 -o b.h5", tmp.path());
  EXPECT_EQ(neg.exit_code, 2) << neg.err;
}

}  // namespace
}  // namespace snaprom
