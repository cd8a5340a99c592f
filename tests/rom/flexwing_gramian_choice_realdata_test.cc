// Issue 16 check on the seed authors' FlexWing runs (data/flexwing-naca6418, 6 speeds 30…40 m/s,
// their conventions: mean state trim, first-sample output trim, output lag 1, linear interpolation):
// leave one interior speed out (fit on the 5 others, predict the held-out speed's run from trim,
// z_0 = 0, as flexwing_loso_realdata_test), bending-mode error for n_z = 5..20, of
//   * the seed authors' route: identified-model Gramians of order 40 (`--gramian identified
//     --gramian-order 40`), and
//   * the new default: r_g chosen by chooseIdentifiedGramianOrder on the 5 training speeds only
//     (nested: the held-out speed is never seen by the choice).
// The reference is the authors' route on the same data (independent of the new code: the same
// numbers as flexwing_loso_realdata_test's BMD table). Prints the table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gramian/detail/dense_numerics.h"
#include "gramian/model_gramian.h"
#include "io/importer.h"
#include "io/snapshot_conventions.h"
#include "rom/bmd.h"
#include "rom/bmd_gramian_choice.h"
#include "rom/lpv_stability.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

Eigen::MatrixXd predict(const LocalModel& m, const Eigen::MatrixXd& u) {
  const Eigen::Index n = u.cols() - 1;
  Eigen::MatrixXd y(m.ny(), n);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(m.nz());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd uk = u.col(k) - m.ubar, uk1 = u.col(k + 1) - m.ubar;
    y.col(k) = m.ybar + m.H * z + m.D * uk + m.P * uk1;
    z = m.F * z + m.G * uk + m.L * uk1;
  }
  return y;
}

double bendingError(const LocalModel& m, const Trajectory& run) {
  const Eigen::MatrixXd yt = run.y.rightCols(run.y.cols() - 1);
  const Eigen::MatrixXd yp = predict(m, run.u);
  return 100.0 * (yt.row(5) - yp.row(5)).norm() / (yt.row(5).array() - run.y(5, 0)).matrix().norm();
}

// Largest spectral radius of F(ρ) at the grid points and on a sweep of `per` steps per interval.
double sweepRadius(const LpvModel& m, int per) {
  double r = 0;
  for (Eigen::Index j = 0; j + 1 < m.grid.size(); ++j)
    for (int k = 0; k <= per; ++k) {
      const double a = m.grid.value(j), b = m.grid.value(j + 1);
      r = std::max(r, internal::spectralRadius(m.at(a + (b - a) * k / per).F));
    }
  return r;
}

TEST(FlexWingGramianChoice, ChosenOrderAgainstAuthorsRoute) {
  SNAPROM_REQUIRE_DATA(dir, "flexwing-naca6418");
  const ImportResult imp = importWithMapping(flexwingMapping(dir.string()), dir.string(), "flexwing");
  const Dataset& ds = imp.dataset;
  const RomData all = RomData::fromDataset(ds, snapshotOptionsFromAttributes(ds));
  ASSERT_EQ(all.points.size(), 6u);
  std::vector<int> orders;
  for (int i = 5; i <= 20; ++i) orders.push_back(i);
  const int ng = 6, no = static_cast<int>(orders.size());
  std::vector<std::vector<double>> ea(ng, std::vector<double>(no)), en = ea, ea_s = ea, en_s = ea, em = ea;
  std::vector<int> median_choice(ng, 0);
  double worst_stabilized = 0;
  int corrected_models = 0, unstable_raw = 0;
  for (int h = 1; h < ng - 1; ++h) {
    RomData train;
    std::vector<double> speeds;
    for (int j = 0; j < ng; ++j)
      if (j != h) {
        train.points.push_back(all.points[j]);
        speeds.push_back(all.grid.value(j));
      }
    train.grid = Grid::fromValues(speeds, "V");
    const GramianOrderChoice c =
        chooseIdentifiedGramianOrder(train, orders, BmdOptions{}, IdentifiedGramianOptions{});
    std::printf("held out V = %g: %s\n", all.grid.value(h), c.summary().c_str());
    ASSERT_TRUE(c.selected);
    // Alternative criterion (printed, not used by the library): median over n_z instead of the
    // geometric mean, less sensitive to one order's blow-up in the 4-point inner fits.
    {
      double best = 1e300;
      for (std::size_t k = 0; k < c.candidates.size(); ++k) {
        std::vector<double> v = c.error[k];
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        if (std::isfinite(c.score[k]) && v[v.size() / 2] < best)
          best = v[v.size() / 2], median_choice[h] = c.candidates[k];
      }
      IdentifiedGramianOptions io;
      io.order = median_choice[h];
      std::vector<GramianFactors> g;
      for (const auto& s : train.points) g.push_back(gramianFactorsFromIdentifiedModel(s, io));
      const RomSweep sw = fitBmdSweep(train, g, BmdOptions{}, orders);
      for (int i = 0; i < no; ++i)
        em[h][i] = bendingError(sw.fits[i].model.at(all.grid.value(h)),
                                *ds.points[h].runsWithRole(RunRole::training).front());
      std::printf("  median criterion: r_g = %d\n", median_choice[h]);
    }
    for (int route = 0; route < 2; ++route) {
      IdentifiedGramianOptions io;
      io.order = route == 0 ? 40 : c.order;
      std::vector<GramianFactors> g;
      for (const auto& s : train.points) g.push_back(gramianFactorsFromIdentifiedModel(s, io));
      const RomSweep sw = fitBmdSweep(train, g, BmdOptions{}, orders);
      double rmax = 0;
      const Trajectory& run = *ds.points[h].runsWithRole(RunRole::training).front();
      for (int i = 0; i < no; ++i) {
        LpvModel m = sw.fits[i].model;
        (route == 0 ? ea : en)[h][i] = bendingError(m.at(all.grid.value(h)), run);
        const double r = sweepRadius(m, 20);
        rmax = std::max(rmax, r);
        unstable_raw += r >= 1.0;
        const LpvStabilityReport sr = enforceLpvStability(m, train);
        corrected_models += !sr.corrected_points.empty();
        worst_stabilized = std::max(worst_stabilized, sr.max_sweep_radius);
        (route == 0 ? ea_s : en_s)[h][i] = bendingError(m.at(all.grid.value(h)), run);
        EXPECT_LT(sr.max_sweep_radius, 1.0) << "route " << route << " held out " << h << " n_z " << orders[i];
      }
      std::printf("  %s r_g = %d: max spectral radius over n_z 5..20 on a 20-step sweep per interval %.5f\n",
                  route == 0 ? "authors" : "chosen ", io.order, rmax);
    }
  }
  std::printf(
      "\nFlexWing LOSO bending error, %% (interior held-out speeds; authors = r_g 40, new = chosen r_g)\n");
  std::printf("%3s | %7s %7s %7s %7s | %7s %7s %7s %7s | %7s %7s %6s\n", "nz", "a32", "a34", "a36", "a38",
              "n32", "n34", "n36", "n38", "a mean", "n mean", "ratio");
  int better = 0;
  for (int i = 0; i < no; ++i) {
    double ma = 0, mn = 0;
    std::printf("%3d |", orders[i]);
    for (int h = 1; h < ng - 1; ++h) std::printf(" %7.2f", ea[h][i]), ma += ea[h][i] / 4;
    std::printf(" |");
    for (int h = 1; h < ng - 1; ++h) std::printf(" %7.2f", en[h][i]), mn += en[h][i] / 4;
    std::printf(" | %7.2f %7.2f %6.3f\n", ma, mn, mn / ma);
    better += mn < ma;
    EXPECT_TRUE(std::isfinite(mn));
  }
  std::printf("new default better than the authors' route at %d of %d orders\n", better, no);
  std::printf(
      "\nmedian-over-n_z criterion (r_g per held-out speed %d %d %d %d): mean bending error and ratio to the "
      "authors'\n",
      median_choice[1], median_choice[2], median_choice[3], median_choice[4]);
  for (int i = 0; i < no; ++i) {
    double ma = 0, mm = 0;
    for (int h = 1; h < ng - 1; ++h) ma += ea[h][i] / 4, mm += em[h][i] / 4;
    std::printf("%3d | %7.2f %7.2f %6.3f\n", orders[i], ma, mm, mm / ma);
  }
  std::printf(
      "\nwith the stability correction (enforceLpvStability): %d of %d models had an unstable sweep, "
      "%d corrected, worst sweep radius after %.5f\n",
      unstable_raw, 2 * 4 * no, corrected_models, worst_stabilized);
  std::printf("%3s | %7s %7s %6s | %7s %7s %6s\n", "nz", "a mean", "a stab", "cost", "n mean", "n stab",
              "cost");
  for (int i = 0; i < no; ++i) {
    double a = 0, as = 0, n = 0, ns = 0;
    for (int h = 1; h < ng - 1; ++h)
      a += ea[h][i] / 4, as += ea_s[h][i] / 4, n += en[h][i] / 4, ns += en_s[h][i] / 4;
    std::printf("%3d | %7.2f %7.2f %+6.2f | %7.2f %7.2f %+6.2f\n", orders[i], a, as, as - a, n, ns, ns - n);
  }
}

}  // namespace
}  // namespace snaprom
