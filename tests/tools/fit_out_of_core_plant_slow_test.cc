// Issue 13 check on the standard set (`snaprom plant generate`, REF wing, n_x = 565, 16 points, 491 MB):
// BMD (n_z = 6, 14, 30) with each Gramian source and IOROM (n_z = 10, 20, 30) by both POD routes,
// fitted out of core under --memory-limit 200M (below the file's size, so the fit streams), predict
// the same ramp_sine outputs as the in-memory fits to ≤ 1e-8 relative.
#include "tools/ooc_plant_fixture.h"

namespace snaprom {
namespace {

constexpr double kTol = 1e-8;  // issue 13
const char* kLimit = "--memory-limit 200M";

TEST(FitOutOfCoreStandardSet, EveryMethodSourceAndRoute) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  const std::string d = (tmp / "standard.h5").string();
  auto r = test::runCli("-q plant generate -o '" + d + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("-q plant export-linear '" + d + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<int> bmd{6, 14, 30}, iorom{10, 20, 30};
  test::compareFits(d, tmp.path(), "bmd", "automatic", bmd, kLimit, kTol, "std bmd runs");
  test::compareFits(d, tmp.path(), "bmd", "model", bmd, kLimit, kTol, "std bmd model");
  test::compareFits(d, tmp.path(), "bmd", "identified", bmd, kLimit, kTol, "std bmd identified");
  test::compareFits(d, tmp.path(), "iorom", "", iorom, std::string(kLimit) + " --svd-route exact", kTol,
                    "std iorom exact");
  test::compareFits(d, tmp.path(), "iorom", "", iorom, std::string(kLimit) + " --svd-route iterated", kTol,
                    "std iorom iterated");
}

}  // namespace
}  // namespace snaprom
