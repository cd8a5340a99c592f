// Rank selection (docs/design.md §3): Gavish–Donoho constants against the published values (Gavish & Donoho,
// IEEE TIT 2014: λ*(1) = 4/√3, ω(1) ≈ 2.858, cubic fit within ~0.02; the aDMDc data README quotes
// ω(1) = 2.8584), the Marchenko–Pastur median against an empirical Wishart spectrum, and the rules
// on designed spectra.
#include "linalg/rank_selection.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "linalg/gaussian_sketch.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

TEST(GavishDonoho, PublishedConstants) {
  EXPECT_NEAR(gavishDonohoLambda(1.0), 4.0 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(gavishDonohoLambda(1.0), 2.3094, 5e-5);
  // ω(1) = 2.8584 to the 4 decimals quoted (aDMDc reference; GD 2014 print 2.858).
  EXPECT_NEAR(gavishDonohoOmega(1.0), 2.8584, 5e-5);
  // λ*(β) → √2 (β → 0) and ω(β) → √2 too (μ_β → 1).
  EXPECT_NEAR(gavishDonohoLambda(1e-9), std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(marchenkoPasturMedian(1e-6), 1.0, 1e-2);
  // GD 2014: the cubic fit "ω(β) ≈ 0.56β³ − 0.95β² + 1.82β + 1.43" is accurate to ~0.02.
  double worst = 0;
  for (int i = 1; i <= 100; ++i) {
    const double beta = i / 100.0;
    worst = std::max(worst, std::abs(gavishDonohoOmega(beta) - gavishDonohoOmegaApprox(beta)));
  }
  EXPECT_LE(worst, 0.02);
  // A fit error of exactly 0 everywhere would mean the fit is being returned, not the quadrature.
  EXPECT_GT(worst, 1e-4);
  EXPECT_THROW(gavishDonohoOmega(0.0), InputError);
  EXPECT_THROW(gavishDonohoOmega(1.5), InputError);
}

TEST(GavishDonoho, MarchenkoPasturMedianMatchesWishartSpectrum) {
  // Eigenvalues of WᵀW/n for W n × m i.i.d. N(0,1), β = m/n, follow MP(β); the empirical median of
  // m = 400 eigenvalues fluctuates by O(1/m) around μ_β (plus O(1/m) finite-size bias): 1 % is ample.
  const Eigen::Index n = 800;
  for (Eigen::Index m : {Eigen::Index(400), Eigen::Index(200)}) {
    const Eigen::MatrixXd W = gaussianMatrix(n, m, test::testSeed() + std::uint64_t(m));
    Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(W.transpose() * W / double(n)).eigenvalues();
    std::sort(ev.data(), ev.data() + ev.size());
    const double med = 0.5 * (ev(m / 2 - 1) + ev(m / 2));
    const double beta = double(m) / double(n);
    EXPECT_NEAR(med / marchenkoPasturMedian(beta), 1.0, 0.01) << "beta = " << beta;
  }
  // Monotone: the MP median decreases with β.
  EXPECT_GT(marchenkoPasturMedian(0.3), marchenkoPasturMedian(0.6));
}

// Low rank + noise: X = Σ_i s_i u_i v_iᵀ + σ_n N, N i.i.d. N(0,1) of size m × n.
Eigen::VectorXd noisySpectrum(Eigen::Index m, Eigen::Index n, int rank, double sig, double noise,
                              std::uint64_t seed) {
  Eigen::MatrixXd X = noise * gaussianMatrix(m, n, seed);
  const Eigen::MatrixXd Uf = gaussianMatrix(m, rank, seed + 1), Vf = gaussianMatrix(n, rank, seed + 2);
  const Eigen::MatrixXd Uo =
      Eigen::HouseholderQR<Eigen::MatrixXd>(Uf).householderQ() * Eigen::MatrixXd::Identity(m, rank);
  const Eigen::MatrixXd Vo =
      Eigen::HouseholderQR<Eigen::MatrixXd>(Vf).householderQ() * Eigen::MatrixXd::Identity(n, rank);
  for (int i = 0; i < rank; ++i) X += sig * (1.0 + i) * Uo.col(i) * Vo.col(i).transpose();
  return Eigen::BDCSVD<Eigen::MatrixXd>(X).singularValues();
}

TEST(SelectRank, GavishDonohoRecoversSignalRank) {
  const Eigen::Index m = 150, n = 300;
  const double noise = 0.1;
  // Signal singular values ≥ 10·√n·σ_n, far above the GD threshold λ*(β)√n σ_n ≈ 1.98·√n σ_n.
  const Eigen::VectorXd s =
      noisySpectrum(m, n, 5, 10.0 * std::sqrt(double(n)) * noise, noise, test::testSeed());
  RankSelectionOptions o;
  o.rule = RankSelectionOptions::Rule::kGavishDonohoKnownNoise;
  o.noise_sigma = noise;
  RankSelection r = selectRank(s, m, n, o);
  EXPECT_EQ(r.rank, 5) << r.summary();
  EXPECT_NEAR(r.beta, 0.5, 1e-15);
  EXPECT_NEAR(r.threshold, gavishDonohoLambda(0.5) * std::sqrt(300.0) * noise, 1e-14);
  o.rule = RankSelectionOptions::Rule::kGavishDonohoUnknownNoise;
  r = selectRank(s, m, n, o);
  EXPECT_EQ(r.rank, 5) << r.summary();
  // The unknown-noise threshold estimates the known one: ω(β)·median ≈ λ*(β)√n σ_n (within 5 %).
  EXPECT_NEAR(r.threshold / (gavishDonohoLambda(0.5) * std::sqrt(300.0) * noise), 1.0, 0.05);
  // β forced to 1 (aDMDc): threshold ω(1)·median.
  o.beta = RankSelectionOptions::Beta::kOne;
  r = selectRank(s, m, n, o);
  std::vector<double> v(s.data(), s.data() + s.size());
  std::sort(v.begin(), v.end());
  EXPECT_NEAR(r.threshold, gavishDonohoOmega(1.0) * 0.5 * (v[74] + v[75]), 1e-12);
  EXPECT_EQ(r.beta, 1.0);
  // Pure noise: nothing above the threshold, rank raised to min_rank with a warning.
  const Eigen::VectorXd sn = noisySpectrum(m, n, 0, 0.0, noise, test::testSeed() + 5);
  o.beta = RankSelectionOptions::Beta::kAspectRatio;
  r = selectRank(sn, m, n, o);
  EXPECT_EQ(r.rank, 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].code, "raised_to_min_rank");
  // The unknown-noise rule needs the whole spectrum.
  EXPECT_THROW(selectRank(s.head(20), m, n, o), InputError);
}

TEST(SelectRank, EnergyOnSquaredValuesFixedAndHsv) {
  Eigen::VectorXd s(4);
  s << 3, 2, 1, 0.5;  // σ² = 9, 4, 1, 0.25; total 14.25
  RankSelectionOptions o;
  o.rule = RankSelectionOptions::Rule::kEnergy;
  o.energy_fraction = 0.9;  // 9/14.25 = 0.63, 13/14.25 = 0.912 → 2 (on Σσ it would be 3: 5/6.5 = 0.77)
  RankSelection r = selectRank(s, 10, 4, o);
  EXPECT_EQ(r.rank, 2);
  EXPECT_NEAR(r.energy_kept, 13.0 / 14.25, 1e-15);
  o.energy_fraction = 1.0;
  EXPECT_EQ(selectRank(s, 10, 4, o).rank, 4);
  o.rule = RankSelectionOptions::Rule::kFixed;
  o.fixed_rank = 3;
  EXPECT_EQ(selectRank(s, 10, 4, o).rank, 3);
  o.fixed_rank = 7;
  r = selectRank(s, 10, 4, o);
  EXPECT_EQ(r.rank, 4);
  EXPECT_EQ(r.warnings.at(0).code, "rank_clamped");
  o.rule = RankSelectionOptions::Rule::kHsvFraction;
  o.hsv_fraction = 1.0 / 3.0;  // keep σ > 1: strict
  EXPECT_EQ(selectRank(s, 10, 4, o).rank, 2);
  o.hsv_fraction = 0.1;
  EXPECT_EQ(selectRank(s, 10, 4, o).rank, 4);
  o.max_rank = 3;
  r = selectRank(s, 10, 4, o);
  EXPECT_EQ(r.rank, 3);
  EXPECT_EQ(r.warnings.at(0).code, "capped_at_max_rank");
}

TEST(SelectRank, RejectsBadInput) {
  Eigen::VectorXd s(3);
  s << 1, 2, 0.5;
  RankSelectionOptions o;
  EXPECT_THROW(selectRank(s, 5, 5, o), InputError);  // not decreasing
  s << 2, 1, -0.5;
  EXPECT_THROW(selectRank(s, 5, 5, o), InputError);  // negative
  s << 2, 1, 0.5;
  EXPECT_THROW(selectRank(s, 2, 5, o), InputError);  // more values than min(m, n)
  o.rule = RankSelectionOptions::Rule::kGavishDonohoKnownNoise;
  EXPECT_THROW(selectRank(s, 5, 5, o), OptionError);  // noise_sigma = 0
  o.rule = RankSelectionOptions::Rule::kEnergy;
  o.energy_fraction = 1.5;
  EXPECT_THROW(selectRank(s, 5, 5, o), OptionError);
}

}  // namespace
}  // namespace snaprom
