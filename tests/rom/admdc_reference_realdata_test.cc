// aDMDc reproduces the seed authors' reference model (issue 4 check (b); data/admdc-v60, their
// conventions in its README): mean of X0 removed from X0 and X1, SVD of [X0; U0; U1] and of X1 both
// truncated by the Gavish–Donoho threshold with β = 1 → r̃ = 174, n_z = 173, and the eigenvalues of
// Atil (and the norms of Btil, Ftil, and the span of Uhat) match the stored ones.
#include <gtest/gtest.h>

#include <vector>

#include "io/mat_file.h"
#include "rom/dmdc.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// Largest distance between the two eigenvalue sets after greedy nearest matching (both sorted by
// modulus first, each reference value consumes its nearest unused partner).
double eigenvalueMismatch(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  std::vector<bool> used(b.size(), false);
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    Eigen::Index best = -1;
    double d = 1e300;
    for (Eigen::Index j = 0; j < b.size(); ++j)
      if (!used[j] && std::abs(a(i) - b(j)) < d) {
        d = std::abs(a(i) - b(j));
        best = j;
      }
    used[best] = true;
    worst = std::max(worst, d);
  }
  return worst;
}

TEST(AdmdcReference, RanksAndEigenvaluesOfAtil) {
  SNAPROM_REQUIRE_DATA(dir, "admdc-v60");
  const MatFile snap((dir / "Snapshot.mat").string()), inp((dir / "Snapshot_input.mat").string()),
      ref((dir / "DMD_Matrices.mat").string());
  Trajectory run;
  run.name = "V60";
  run.x = snap.read("Snapshot");
  run.u = inp.read("Snapshot_input");
  run.y = Eigen::MatrixXd(0, run.x.cols());
  ASSERT_EQ(run.x.rows(), 618);
  ASSERT_EQ(run.u.rows(), 6);
  SnapshotOptions so;
  so.state_trim = TrimSource::mean;  // README: mean of X removed from X and X'
  so.input_trim = TrimSource::zero;
  so.output_trim = TrimSource::zero;
  const SnapshotSet s = SnapshotSet::build(std::vector<Trajectory>{run}, nullptr, so, "admdc-v60");

  DmdcOptions o;
  o.order = 0;  // Gavish–Donoho on X1
  o.truncation_rule = DmdcTruncation::gavish_donoho;
  o.gd_beta = 1.0;
  o.algebraic = true;
  o.output = DmdcOutput::none;
  RomResult res;
  const DmdcLocal d = fitDmdc(s, o, &res);
  EXPECT_EQ(d.truncation_rank, 174);
  EXPECT_EQ(d.order, 173);

  const Eigen::MatrixXd Atil = ref.read("Atil"), Btil = ref.read("Btil"), Ftil = ref.read("Ftil"),
                        Uhat = ref.read("Uhat");
  ASSERT_EQ(Atil.rows(), 173);
  // Eigenvalues are basis invariant (our Û may differ from theirs by column signs). README: an
  // independent recomputation matches to 8.6e-12; 1e-8 allows for a different SVD/LAPACK.
  const Eigen::VectorXcd ours = d.model.F.eigenvalues(), theirs = Atil.eigenvalues();
  const double mismatch = eigenvalueMismatch(theirs, ours);
  EXPECT_LT(mismatch, 1e-8);
  std::printf("aDMDc V60: r~ = %d, n_z = %d, eigenvalue mismatch %.3g, spectral radius %.6f (ref %.6f)\n",
              d.truncation_rank, d.order, mismatch, ours.cwiseAbs().maxCoeff(), theirs.cwiseAbs().maxCoeff());
  // Column-sign invariant quantities of B̃, F̃ (= our G, L) and of the basis.
  EXPECT_NEAR(d.model.G.norm(), Btil.norm(), 1e-8 * Btil.norm());
  EXPECT_NEAR(d.model.L.norm(), Ftil.norm(), 1e-8 * Ftil.norm());
  EXPECT_NEAR(Btil.norm(), 142.761, 1e-3);  // README
  const Eigen::VectorXd cosines = (Uhat.transpose() * d.Uhat).jacobiSvd().singularValues();
  EXPECT_GT(cosines.minCoeff(), 1 - 1e-8) << "span of Uhat differs";
}

}  // namespace
}  // namespace snaprom
