// Oblique projection (seed 002) properties on designed systems: discrete-time balanced truncation
// bound, Butterworth weights (DC gain, −3 dB at the cut-off), frequency-weighted reduction, exact
// retention of unstable modes, W_kᵀV = I on a multi-point grid, and given (empirical) factors.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "linalg/lyapunov.h"
#include "mor/butterworth.h"
#include "mor/norms.h"
#include "mor/oblique_projection.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

StateSpace randomSystem(Eigen::Index n, std::mt19937_64& g, double dt, double shift) {
  std::normal_distribution<double> nd;
  StateSpace s;
  s.dt = dt;
  s.A.resize(n, n);
  s.B.resize(n, 2);
  s.C.resize(3, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) s.A(i, j) = nd(g) / std::sqrt(double(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    s.B.row(i) << nd(g), nd(g);
    s.C.col(i) << nd(g), nd(g), nd(g);
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(s.A, false);
  if (dt == 0)
    s.A.diagonal().array() -= es.eigenvalues().real().maxCoeff() + shift;
  else
    s.A *= (1.0 - shift) / es.eigenvalues().cwiseAbs().maxCoeff();
  s.D = Eigen::MatrixXd::Zero(3, 2);
  return s;
}

TEST(Butterworth, DcGainAndCutoff) {
  for (double dt : {0.0, 0.01})
    for (int order : {1, 2, 5}) {
      const StateSpace f = butterworth(order, 20.0, 2, dt);
      FrequencyResponse fr(f);
      EXPECT_NEAR(std::abs(fr.at(0.0)(0, 0)), 1.0, 1e-10) << "order " << order << " dt " << dt;
      EXPECT_NEAR(std::abs(fr.at(20.0)(1, 1)), 1.0 / std::sqrt(2.0), 1e-10)
          << "order " << order << " dt " << dt;
      EXPECT_NEAR(std::abs(fr.at(20.0)(0, 1)), 0.0, 1e-14);
      EXPECT_LT(spectralAbscissaOrRadius(f), dt == 0 ? 0.0 : 1.0);
    }
  EXPECT_THROW(butterworth(0, 1.0, 1), OptionError);
  EXPECT_THROW(butterworth(2, 400.0, 1, 0.01), OptionError);  // above Nyquist
}

TEST(ObliqueProjection, DiscreteBalancedTruncationBound) {
  std::mt19937_64 gen(test::testSeed() + 21);
  const StateSpace g = randomSystem(20, gen, 0.1, 0.05);
  ObliqueProjectionOptions o;
  o.order = 6;
  const ObliqueProjectionResult r = balancedTruncation(g, o);
  const StateSpace red = fromLocalModel(r.reduced.points[0], 0.1);
  const double err = hinfNorm(difference(g, red)).value;
  const auto& s = r.points[0].hsv;
  EXPECT_LE(err, r.points[0].bt_error_bound * (1 + 1e-8));  // discrete BT has the same 2Σσ bound
  EXPECT_GE(err, s(6) * (1 - 1e-8));
  EXPECT_LT(spectralAbscissaOrRadius(red), 1.0);
  // HSVs are the square roots of λ(W_c W_o) from the Stein equations.
  const Eigen::MatrixXd Wc = solveDiscreteLyapunov(g.A, g.B * g.B.transpose());
  const Eigen::MatrixXd Wo = solveDiscreteLyapunov(g.A.transpose(), g.C.transpose() * g.C);
  Eigen::EigenSolver<Eigen::MatrixXd> es(Wc * Wo, false);
  Eigen::VectorXd l = es.eigenvalues().real().cwiseMax(0).cwiseSqrt();
  std::sort(l.data(), l.data() + l.size(), std::greater<double>());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(s(i) / l(i), 1.0, 1e-8);
}

TEST(ObliqueProjection, UnstableModesAreKeptExactly) {
  std::mt19937_64 gen(test::testSeed() + 22);
  StateSpace g = randomSystem(16, gen, 0.0, 0.3);
  // Append two unstable modes (0.4 ± 2j) and a marginal one (0) coupled into B and C.
  StateSpace u = g;
  const Eigen::Index n = 19;
  u.A = Eigen::MatrixXd::Zero(n, n);
  u.A.topLeftCorner(16, 16) = g.A;
  u.A.block(16, 16, 2, 2) << 0.4, 2.0, -2.0, 0.4;
  u.A(18, 18) = 0.0;
  u.A.block(0, 16, 16, 3).setConstant(0.1);  // coupling: the split must be a true similarity
  u.B = Eigen::MatrixXd::Ones(n, 2);
  u.B.topRows(16) = g.B;
  u.C = Eigen::MatrixXd::Ones(3, n);
  u.C.leftCols(16) = g.C;
  ObliqueProjectionOptions o;
  o.order = 9;
  const ObliqueProjectionResult r = balancedTruncation(u, o);
  EXPECT_EQ(r.n_unstable, 3);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(r.reduced.points[0].F).eigenvalues();
  int found = 0;
  for (std::complex<double> l :
       {std::complex<double>(0.4, 2.0), std::complex<double>(0.4, -2.0), std::complex<double>(0, 0)})
    for (Eigen::Index i = 0; i < ev.size(); ++i)
      if (std::abs(ev(i) - l) < 1e-8) {
        ++found;
        break;
      }
  EXPECT_EQ(found, 3);
  EXPECT_EQ(r.points[0].n_unstable_reduced, 3);
  // Stable parts: BT bound on G_s − G_r,s.
  const StableSplitResult fs = stableSplit(u), rs = stableSplit(fromLocalModel(r.reduced.points[0], 0.0));
  ASSERT_EQ(rs.n_stable, 6);
  const double err = hinfNorm(difference(fs.stable, rs.stable)).value;
  EXPECT_LE(err, r.points[0].bt_error_bound * (1 + 1e-6));
  // Unstable parts identical transfer functions.
  FrequencyResponse a(fs.unstable), b(rs.unstable);
  EXPECT_LT((a.at(1.0) - b.at(1.0)).norm(), 1e-8 * a.at(1.0).norm());
}

TEST(ObliqueProjection, MultiPointBiorthogonalAndGivenFactors) {
  std::mt19937_64 gen(test::testSeed() + 23);
  const StateSpace g0 = randomSystem(15, gen, 0.0, 0.2);
  std::vector<StateSpace> pts;
  for (int k = 0; k < 4; ++k) {
    StateSpace s = g0;
    s.A.diagonal().array() -= 0.1 * k;
    s.B *= 1.0 + 0.05 * k;
    pts.push_back(s);
  }
  const Grid grid = Grid::fromValues({0, 1, 2, 3});
  ObliqueProjectionOptions o;
  o.order = 5;
  const ObliqueProjectionResult r = obliqueProjection(pts, grid, o);
  EXPECT_LT(r.max_biorthogonality_error, 1e-10);
  EXPECT_TRUE(test::matricesNearAbs(r.V.transpose() * r.V, Eigen::MatrixXd::Identity(5, 5), 1e-12, "VᵀV"));
  // Frozen-point stability with Lyapunov Gramians and one point: guaranteed (seed 002 eq. 27); on the grid
  // it is reported. The report is checked against the reduced matrices themselves (complex Schur form,
  // not the real EigenSolver the library uses): count of Re λ ≥ −margin and the largest Re λ.
  ASSERT_EQ(r.points.size(), 4u);
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const Eigen::ComplexEigenSolver<Eigen::MatrixXd> ces(r.reduced.points[k].F, false);
    Eigen::Index unstable = 0;
    double max_real = -INFINITY;
    for (Eigen::Index i = 0; i < ces.eigenvalues().size(); ++i) {
      max_real = std::max(max_real, ces.eigenvalues()(i).real());
      unstable += ces.eigenvalues()(i).real() >= -o.stability_margin;
    }
    EXPECT_EQ(r.points[k].n_unstable_reduced, unstable) << "point " << k;
    // 1e-10: two eigenvalue algorithms on a well-conditioned 5 × 5 matrix agree to round-off.
    EXPECT_NEAR(r.points[k].max_real_reduced, max_real, 1e-10) << "point " << k;
  }
  // The same factors given explicitly (empirical-factor path) reproduce the result.
  ObliqueGramianFactors f;
  for (const auto& s : pts) {
    f.Lc.push_back(psdFactor(solveContinuousLyapunov(s.A, s.B * s.B.transpose())));
    f.Lo.push_back(psdFactor(solveContinuousLyapunov(s.A.transpose(), s.C.transpose() * s.C)));
  }
  const ObliqueProjectionResult rg = obliqueProjection(pts, grid, o, &f);
  for (int k = 0; k < 4; ++k) {
    FrequencyResponse a(fromLocalModel(r.reduced.points[k], 0.0)),
        b(fromLocalModel(rg.reduced.points[k], 0.0));
    EXPECT_LT((a.at(0.8) - b.at(0.8)).norm(), 1e-8 * a.at(0.8).norm()) << "point " << k;
  }
  // Frequency weighting changes the Gramians (input and output Butterworth filters, eq. 8).
  ObliqueProjectionOptions ow = o;
  ow.input_filter_order = 3;
  ow.input_filter_cutoff = 0.5;
  ow.output_filter_order = 2;
  ow.output_filter_cutoff = 0.5;
  const ObliqueProjectionResult rw = obliqueProjection(pts, grid, ow);
  EXPECT_LT(rw.max_biorthogonality_error, 1e-10);
  EXPECT_GT(std::abs(rw.points[0].hsv(0) - r.points[0].hsv(0)), 1e-6 * r.points[0].hsv(0));
  // Order from trace(Σ₂²) < ε: the chosen order meets ε at every point.
  ObliqueProjectionOptions oe;
  oe.epsilon = 1e-4;
  const ObliqueProjectionResult re = obliqueProjection(pts, grid, oe);
  for (const auto& p : re.points) EXPECT_LT(p.tail_energy, 1e-4 * p.hsv.squaredNorm());
  EXPECT_THROW(
      {
        ObliqueProjectionOptions bad;
        bad.epsilon = -1;
        obliqueProjection(pts, grid, bad);
      },
      OptionError);
}

}  // namespace
}  // namespace snaprom

namespace snaprom {
namespace {

TEST(StateSpace, AlgebraicInputTermIsAbsorbedExactly) {
  std::mt19937_64 gen(test::testSeed() + 24);
  const StateSpace g = randomSystem(7, gen, 0.05, 0.1);
  LinearModel m;
  m.A = g.A;
  m.B = g.B;
  m.C = g.C;
  m.D = Eigen::MatrixXd::Zero(3, 2);
  m.R = g.B.reverse();  // any n_x × n_u matrix
  const StateSpace s = fromLinearModel(m, 0.05);
  FrequencyResponse fr(s);
  for (double w : {0.0, 3.0, 40.0}) {
    const std::complex<double> z = std::polar(1.0, w * 0.05);
    const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(7, 7);
    const Eigen::MatrixXcd G =
        m.C.cast<std::complex<double>>() * (z * I - m.A.cast<std::complex<double>>())
                                               .partialPivLu()
                                               .solve((m.B + z * m.R).cast<std::complex<double>>());
    EXPECT_LT((fr.at(w) - G).norm(), 1e-10 * G.norm()) << "ω = " << w;  // C(zI − A)⁻¹(B + zR) + D
  }
  m.P = Eigen::MatrixXd::Ones(3, 2);
  EXPECT_THROW(fromLinearModel(m, 0.05), InputError);
}

}  // namespace
}  // namespace snaprom
