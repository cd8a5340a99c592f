// Issue 19, item 4: every warning the commands print is in the user's terms — no C++ function names
// ("randomizedSvd:", "leastSquares:", "solveDiscreteLyapunov:", "simulateBank()") — and `reduce` on the
// built-in plant, which is stable with eigenvalues well inside the unit circle (1 − λ_i λ_j ≥ 0.04),
// no longer says the Gramian equations "nearly violate unique solvability" (it did 2× per grid point).
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "support/test_support.h"

namespace snaprom {
namespace {

// A token like "fooBar:" or "fooBar()" (lower camelCase followed by ':' or "()"): a C++ name.
::testing::AssertionResult inUserTerms(const std::string& text, const std::string& what) {
  const std::regex cxx(R"(\b(?!aDMDc\b)[a-z]+[A-Z][A-Za-z0-9]*(:|\(\)))");
  std::smatch m;
  if (std::regex_search(text, m, cxx))
    return ::testing::AssertionFailure() << what << " names a C++ function ('" << m[0] << "'):\n" << text;
  return ::testing::AssertionSuccess();
}

TEST(WarningsCli, InUserTermsAndNoFalseSolvabilityWarning) {
  test::TempDir tmp;
  std::ofstream(tmp / "small.json") << R"({"speeds": [20, 35, 50], "samples": 400, "gramian_samples": 150,
                                         "s1_speeds": [35], "sweep_duration": 1.2})";
  const std::string d = (tmp / "small.h5").string(), lin = (tmp / "lin.h5").string();
  auto r = test::runCli("plant generate --config '" + (tmp / "small.json").string() + "' -o '" + d + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(inUserTerms(r.err, "plant generate"));
  for (const std::string fit :
       {"--method dmdc --orders 2:4:10", "--method admdc --orders 2:4:10", "--method iorom --orders 2:4:10",
        "--method bmd --orders 2:4:10", "--method admdc --order 8 --truncation-rule gavish_donoho"}) {
    r = test::runCli("fit " + fit + " '" + d + "' -o '" + (tmp / "m.h5").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << fit << "\n" << r.err;
    EXPECT_TRUE(inUserTerms(r.err, "fit " + fit));
  }
  r = test::runCli("simulate '" + (tmp / "m.h5").string() + "' --input '" + d + "' --run sweeps/ramp_prbs");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(inUserTerms(r.err, "simulate (aDMDc bank)"));
  r = test::runCli("-q plant export-linear '" + d + "' -o '" + lin + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string rep = (tmp / "rep").string();
  r = test::runCli("reduce --method oblique --order 12 '" + lin + "' -o '" + (tmp / "o.h5").string() +
                   "' --report '" + rep + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(inUserTerms(r.err, "reduce"));
  EXPECT_EQ(r.err.find("unique solvability"), std::string::npos) << r.err;
  EXPECT_EQ(test::readText(std::filesystem::path(rep) / "report.html").find("unique solvability"),
            std::string::npos);
  r = test::runCli("compare '" + d + "' --orders 2,6 --detail-order 6 --study S2 -o '" +
                   (tmp / "c").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(inUserTerms(r.err, "compare"));
  EXPECT_TRUE(inUserTerms(test::readText(tmp / "c" / "report.md"), "the compare report"));
}

}  // namespace
}  // namespace snaprom
