// The seed 003 findings are statements computed from the comparison's numbers: the same curves
// with other numbers must give other numbers in the text and, across the paper's threshold, the
// opposite verdict. Curves are synthetic (no fit), so this runs in milliseconds.
#include "studies/findings.h"

#include <gtest/gtest.h>

namespace snaprom {
namespace {

constexpr int kOrders = 30;

ErrorCurve curve(const std::string& study, const std::string& case_name, const std::string& method,
                 double (*err)(int)) {
  ErrorCurve c;
  c.study = study;
  c.case_name = case_name;
  c.method = method;
  for (int o = 1; o <= kOrders; ++o) {
    c.orders.push_back(o);
    c.errors.push_back(Eigen::VectorXd::Constant(1, err(o)));
  }
  return c;
}

FindingsOptions options() {
  FindingsOptions o;
  for (int k = 1; k <= kOrders; ++k) o.orders.push_back(k);
  o.grid_points = 16;
  o.state_dimension = 565;
  return o;
}

const Finding* find(const std::vector<Finding>& fs, const std::string& key) {
  for (const auto& f : fs)
    if (f.key == key) return &f;
  return nullptr;
}

CompareResult s3Result(double bmd_coarse_factor, double admdc_coarse_factor) {
  CompareResult r;
  r.output_names = {"eta1"};
  static double bmd_factor = 1, admdc_factor = 1;
  bmd_factor = bmd_coarse_factor;
  admdc_factor = admdc_coarse_factor;
  auto fine = [](int o) { return 10.0 / o; };
  r.curves.push_back(curve("S3", "ramp_prbs n_g=16", "bmd", fine));
  r.curves.push_back(curve("S3", "ramp_prbs n_g=16", "iorom", fine));
  r.curves.push_back(curve("S3", "ramp_prbs n_g=16", "admdc", fine));
  // BMD hurt by the coarse grid at n_z = 25..28 only (seed 003 Fig. 5: a few orders).
  r.curves.push_back(curve("S3", "ramp_prbs n_g=4", "bmd",
                           [](int o) { return (o >= 25 && o <= 28 ? bmd_factor : 1.0) * 10.0 / o; }));
  r.curves.push_back(curve("S3", "ramp_prbs n_g=4", "iorom", fine));
  r.curves.push_back(curve("S3", "ramp_prbs n_g=4", "admdc", [](int o) { return admdc_factor * 10.0 / o; }));
  return r;
}

TEST(Findings, GridDensityStatementFollowsTheNumbers) {
  {
    const auto fs = paperFindings(s3Result(5.0, 1.0), options());
    const Finding* f = find(fs, "grid_density");
    ASSERT_NE(f, nullptr);
    EXPECT_TRUE(f->agrees) << f->text;
    EXPECT_DOUBLE_EQ(f->values.at("worst_bmd"), 5.0);
    EXPECT_EQ(f->values.at("hurt_orders_bmd"), 4);
    EXPECT_EQ(f->values.at("hurt_orders_admdc"), 0);
    EXPECT_NE(
        f->text.find("BMD 5.00× at n_z = 25 (2.00 % vs 0.400 %; 4 orders worse than 2.00×, n_z = 25…28)"),
        std::string::npos)
        << f->text;
    EXPECT_NE(f->text.find("hurts BMD more than aDMDc"), std::string::npos) << f->text;
    EXPECT_NE(f->text.find("not IOROM"), std::string::npos) << f->text;
  }
  {
    // Other numbers, other text.
    const auto fs = paperFindings(s3Result(7.5, 1.0), options());
    const Finding* f = find(fs, "grid_density");
    ASSERT_NE(f, nullptr);
    EXPECT_NE(f->text.find("BMD 7.50×"), std::string::npos) << f->text;
  }
  {
    // aDMDc degrading everywhere (3×) and more than BMD's 2.5× at four orders: the paper's
    // finding does not hold and the statement says so.
    const auto fs = paperFindings(s3Result(2.5, 3.0), options());
    const Finding* f = find(fs, "grid_density");
    ASSERT_NE(f, nullptr);
    EXPECT_FALSE(f->agrees) << f->text;
    EXPECT_EQ(f->values.at("hurt_orders_admdc"), kOrders);
    EXPECT_NE(f->text.find("unlike seed 003 Fig. 5"), std::string::npos) << f->text;
  }
}

CompareResult s2Result(double iorom_high, double iorom_exact_projection) {
  CompareResult r;
  r.output_names = {"eta1"};
  static double high = 0;
  high = iorom_high;
  r.curves.push_back(curve("S2", "sweeps/ramp_sine", "bmd", [](int o) { return 100.0 / (o * o); }));
  r.curves.push_back(curve("S2", "sweeps/ramp_sine", "admdc", [](int o) { return 150.0 / (o * o); }));
  r.curves.push_back(
      curve("S2", "sweeps/ramp_sine", "iorom", [](int o) { return o > 25 ? high : 300.0 / (o * o); }));
  ModelDiagnostic d;
  d.method = "iorom";
  d.order = 30;
  d.points = 16;
  d.unstable_points = 3;
  d.median_residual = 0.55;
  d.train_unexplained = 12.0;
  d.validation_unexplained = 20.0;
  d.fitted_error = iorom_high;
  d.exact_projection_error = iorom_exact_projection;
  d.output_projection_loss = 51.0;
  r.diagnostics.push_back(d);
  return r;
}

TEST(Findings, LowOrderAndConvergenceFollowTheNumbers) {
  // IOROM converges with the others (0.15 % against BMD 0.11..0.15 % and aDMDc 0.17..0.22 % at
  // n_z = 26..30): ratio below 2.
  auto fs = paperFindings(s2Result(0.15, 0.15), options());
  const Finding* low = find(fs, "low_order");
  ASSERT_NE(low, nullptr);
  EXPECT_TRUE(low->agrees);
  EXPECT_EQ(low->values.at("bmd_best"), 10);
  EXPECT_EQ(low->values.at("pairs"), 10);
  const Finding* conv = find(fs, "convergence");
  ASSERT_NE(conv, nullptr);
  EXPECT_TRUE(conv->agrees) << conv->text;
  EXPECT_LT(conv->values.at("ratio"), 2.0);
  // IOROM stuck at 50 %, and the exact-operator projection with its basis is as bad (45 %): the
  // statement disagrees with the paper, with the ratio, and blames the basis.
  fs = paperFindings(s2Result(50.0, 45.0), options());
  conv = find(fs, "convergence");
  ASSERT_NE(conv, nullptr);
  EXPECT_FALSE(conv->agrees);
  EXPECT_NEAR(conv->values.at("ratio"), 50.0 / (100.0 / (28.0 * 28.0)), 1e-9);
  EXPECT_NE(conv->text.find("unlike seed 003"), std::string::npos) << conv->text;
  EXPECT_NE(conv->text.find("IOROM at n_z = 30: its basis leaves 20.0 % of the validation states"),
            std::string::npos)
      << conv->text;
  EXPECT_NE(conv->text.find("the projection onto it loses 51.0 % of eta1"), std::string::npos) << conv->text;
  EXPECT_NE(conv->text.find("3 of 16 local models unstable"), std::string::npos) << conv->text;
  EXPECT_NE(conv->text.find("basis, not the regression"), std::string::npos) << conv->text;
  // The exact-operator projection nearly exact (0.2 %) while the fit is at 50 %: the regression.
  fs = paperFindings(s2Result(50.0, 0.2), options());
  EXPECT_NE(find(fs, "convergence")->text.find("regression, not the basis"), std::string::npos);
}

}  // namespace
}  // namespace snaprom
