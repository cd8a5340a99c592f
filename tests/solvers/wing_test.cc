// The A3D wing plant at REF (docs/plant.md §2.7): configuration errors, n_x, trim, the two simulation
// paths (structured step vs explicit E⁻¹F operators), V8 steady consistency, V9 structure and
// symmetry, V10 step responses, static flexible gains and the V7 spectral radii.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>

#include <omp.h>

#include "core/error.h"
#include "solvers/wing.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Tolerance for a [P] table value printed with `decimals` decimals: the docs/plant.md relative
// tolerance, plus half a unit of the last printed digit (the printed value itself is rounded).
double printedTol(double ref, int decimals, double rel = 1e-3) {
  return rel * std::abs(ref) + 0.5 * std::pow(10.0, -decimals);
}

TEST(WingConfig, ValidationNamesTheField) {
  auto expectField = [](WingConfig c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const OptionError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  WingConfig c;
  c.chord_panels = 0;
  expectField(c, "chord_panels");
  c = WingConfig();
  c.span_panels = 0;
  expectField(c, "span_panels");
  c = WingConfig();
  c.dt = 0.0;
  expectField(c, "dt");
  c = WingConfig();
  c.dt = -0.006;
  expectField(c, "dt");
  c = WingConfig();
  c.density = -1.0;
  expectField(c, "density");
  c = WingConfig();
  c.modes = 12;
  expectField(c, "modes");
  EXPECT_THROW(WingPlant(WingConfig(), -20.0), OptionError);
  EXPECT_THROW(WingPlant(WingConfig(), 0.0), OptionError);
}

TEST(WingConfig, JsonRoundTripAndUnknownKey) {
  WingConfig c;
  c.span_panels = 12;
  c.EI = 1.5e4;
  c.far_last = false;
  const WingConfig d = WingConfig::fromJson(c.toJson());
  EXPECT_EQ(d.toJson(), c.toJson());
  nlohmann::json j = c.toJson();
  j["chord_panel"] = 4;
  EXPECT_THROW(WingConfig::fromJson(j), OptionError);
  j = c.toJson();
  j["wake_rows"] = "thirty";
  EXPECT_THROW(WingConfig::fromJson(j), OptionError);
  test::TempDir tmp;
  c.save((tmp / "w.json").string());
  EXPECT_EQ(WingConfig::load((tmp / "w.json").string()).toJson(), c.toJson());
  EXPECT_THROW(WingConfig::load((tmp / "missing.json").string()), FileError);
}

TEST(WingPlant, StateSizeIsFixedAcrossSpeed) {
  const WingConfig c;
  EXPECT_EQ(c.stateSize(), 565);  // docs/plant.md §2.7
  WingConfig p = c;
  p.wake_rows = 33;
  p.modes = 4;
  EXPECT_EQ(p.stateSize(), 619);
  for (double V : {20.0, 50.0}) {
    const WingPlant w(c, V);
    EXPECT_EQ(w.nx(), 565);
    EXPECT_EQ(static_cast<long>(w.stateNames().size()), 565);
  }
}

TEST(WingPlant, TrimMatchesReference) {
  const WingPlant w(WingConfig(), 30.0);
  EXPECT_NEAR(w.trim().CLalpha_rigid, 4.5197, printedTol(4.5197, 4, 1e-4));
  EXPECT_NEAR(w.trim().CL, 0.3155, printedTol(0.3155, 4, 1e-4));
}

// Random inputs at the docs/plant.md §2.6 training amplitudes.
Eigen::MatrixXd randomInputs(Eigen::Index n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> N01;
  const double amp[6] = {kPi / 180.0, 0.2, 0.2, 0.2, 2.0 * kPi / 180.0, 2.0 * kPi / 180.0};
  Eigen::MatrixXd U(6, n);
  for (Eigen::Index k = 0; k < n; ++k)
    for (int i = 0; i < 6; ++i) U(i, k) = amp[i] * N01(gen);
  U.col(0).setZero();
  return U;
}

Trajectory simulateExplicit(const LinearModel& m, const Eigen::MatrixXd& U) {
  Trajectory t;
  const Eigen::Index n = U.cols();
  t.x = Eigen::MatrixXd::Zero(m.nx(), n);
  t.y.resize(m.ny(), n);
  for (Eigen::Index k = 0; k < n; ++k) {
    t.y.col(k) = m.C * t.x.col(k) + m.D * U.col(k);
    if (k + 1 < n) t.x.col(k + 1) = m.A * t.x.col(k) + m.B * U.col(k) + m.R * U.col(k + 1);
  }
  return t;
}

TEST(WingPlant, StructuredStepMatchesExplicitOperatorsOver500Steps) {
  for (double V : {20.0, 50.0}) {
    const WingPlant w(WingConfig(), V);
    const LinearModel m = w.explicitOperators();
    const Eigen::MatrixXd U = randomInputs(501, test::testSeed() + static_cast<std::uint64_t>(V));
    const Trajectory s = w.simulate(U);
    const Trajectory e = simulateExplicit(m, U);
    // Both are exact solutions of E x_{k+1} = F x_k + G u_k + H u_{k+1}; only round-off of two
    // different factorisations separates them (docs/plant.md §2.5 requires 1e-12).
    EXPECT_TRUE(test::matricesNear(s.x, e.x, 1e-12, "x (structured vs explicit)")) << "V = " << V;
    EXPECT_TRUE(test::matricesNear(s.y, e.y, 1e-12, "y (structured vs explicit)")) << "V = " << V;
    // The explicit operators solve the descriptor equations.
    const WingPlant::Descriptor d = w.descriptor();
    EXPECT_LT((d.E * m.A - d.F).norm(), 1e-10 * d.F.norm());
    EXPECT_LT((d.E * m.R - d.H).norm(), 1e-10 * d.H.norm());
  }
}

TEST(WingPlant, AdjointStepIsTheTransposeOfTheExplicitOperators) {
  for (double V : {20.0, 50.0}) {
    const WingPlant w(WingConfig(), V);
    const LinearModel m = w.explicitOperators();
    std::mt19937_64 gen(test::testSeed() + 17u * static_cast<std::uint64_t>(V));
    std::normal_distribution<double> nd;
    Eigen::MatrixXd P(w.nx(), 4), X(w.nx(), 4);
    for (Eigen::Index i = 0; i < P.size(); ++i) P.data()[i] = nd(gen), X.data()[i] = nd(gen);
    Eigen::MatrixXd AtP(w.nx(), 4), BtP(6, 4), RtP(6, 4);
    for (Eigen::Index c = 0; c < 4; ++c) {
      Eigen::VectorXd bt, rt;
      w.adjointStep(P.col(c), AtP.col(c), &bt, &rt);
      BtP.col(c) = bt;
      RtP.col(c) = rt;
      // Duality with the structured forward step itself: <A x, p> = <x, Aᵀ p> (round-off only).
      const double lhs = w.applyA(X.col(c)).dot(P.col(c)), rhs = X.col(c).dot(AtP.col(c));
      EXPECT_NEAR(lhs, rhs, 1e-12 * X.col(c).norm() * AtP.col(c).norm()) << "V = " << V;
    }
    // Same relative round-off bound as the forward paths (docs/plant.md §2.5: 1e-12).
    EXPECT_TRUE(test::matricesNear(AtP, m.A.transpose() * P, 1e-12, "A^T p (adjoint step vs explicit)"));
    EXPECT_TRUE(test::matricesNear(BtP, m.B.transpose() * P, 1e-12, "B^T p (adjoint step vs explicit)"));
    EXPECT_TRUE(test::matricesNear(RtP, m.R.transpose() * P, 1e-12, "R^T p (adjoint step vs explicit)"));
    // The generator's adjoint runs p_{k+1} = Aᵀ p_k from p_0 = Cᵀ e_j, 300 steps.
    for (Eigen::Index j = 0; j < m.C.rows(); ++j) {
      Eigen::MatrixXd Ps(w.nx(), 301), Pe(w.nx(), 301);
      Ps.col(0) = Pe.col(0) = m.C.row(j).transpose();
      for (int k = 0; k < 300; ++k) {
        w.adjointStep(Ps.col(k), Ps.col(k + 1));
        Pe.col(k + 1) = m.A.transpose() * Pe.col(k);
      }
      EXPECT_TRUE(test::matricesNear(Ps, Pe, 1e-12, "adjoint run " + std::to_string(j))) << "V = " << V;
    }
  }
}

TEST(WingPlant, BatchedStepsAreBitIdenticalToSingleSteps) {
  // The generator runs independent trajectories side by side; each column must be exactly what one
  // step gives (the byte-identical dataset guarantee), including zero entries skipped per column.
  const WingPlant w(WingConfig(), 36.0);
  std::mt19937_64 gen(test::testSeed() + 5u);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd X(w.nx(), 5), Uk(6, 5), Uk1(6, 5);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = nd(gen);
  for (Eigen::Index i = 0; i < Uk.size(); ++i) Uk.data()[i] = nd(gen), Uk1.data()[i] = nd(gen);
  X.col(1).setZero();  // trim state, zero inputs: exercises the zero skips
  Uk.col(1).setZero();
  Uk1.col(1).setZero();
  X.col(2).segment(w.layout().wake, w.layout().Kw).setZero();  // empty wake
  Eigen::MatrixXd Xn(w.nx(), 5), Pn(w.nx(), 5);
  w.stepBatch(X, Uk, Uk1, Xn);
  w.adjointStepBatch(X, Pn);
  for (Eigen::Index c = 0; c < 5; ++c) {
    const Eigen::VectorXd xn = w.step(X.col(c), Uk.col(c), Uk1.col(c)), pn = w.applyAdjoint(X.col(c));
    EXPECT_EQ(std::memcmp(xn.data(), Xn.col(c).data(), sizeof(double) * static_cast<std::size_t>(w.nx())), 0)
        << "step column " << c;
    EXPECT_EQ(std::memcmp(pn.data(), Pn.col(c).data(), sizeof(double) * static_cast<std::size_t>(w.nx())), 0)
        << "adjoint column " << c;
  }
  EXPECT_EQ(Xn.col(1).cwiseAbs().maxCoeff(), 0.0);
  // In place (X_next aliases X) gives the same.
  Eigen::MatrixXd Y = X;
  w.stepBatch(Y, Uk, Uk1, Y);
  EXPECT_EQ(std::memcmp(Y.data(), Xn.data(), sizeof(double) * static_cast<std::size_t>(Y.size())), 0);
  Y = X;
  w.adjointStepBatch(Y, Y);
  EXPECT_EQ(std::memcmp(Y.data(), Pn.data(), sizeof(double) * static_cast<std::size_t>(Y.size())), 0);
}

TEST(WingPlant, LargeWingStepsAreIndependentOfTheThreadCount) {
  // Products with ≥ 2^21 matrix entries (here A_w: K = 256 bound × K_w = 9600 wake panels) are shared
  // by the OpenMP threads: forward in 16 fixed column slices whose partial sums are added in slice
  // order, adjoint by columns (one fixed-order dot product each). The association does not depend
  // on the thread count, so 1 and 2 threads must give the same bits.
  WingConfig c;
  c.span_panels = 16;
  c.chord_panels = 8;
  c.wake_rows = 300;
  const WingPlant w(c, 35.0);
  ASSERT_GE(w.layout().K * w.layout().Kw, Eigen::Index(1) << 21);
  std::mt19937_64 gen(test::testSeed() + 6u);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd X(w.nx(), 2), Uk(6, 2), Uk1(6, 2);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = nd(gen);
  for (Eigen::Index i = 0; i < Uk.size(); ++i) Uk.data()[i] = nd(gen), Uk1.data()[i] = nd(gen);
  const int saved = omp_get_max_threads();
  Eigen::MatrixXd Xn[2], Pn[2];
  for (int t : {1, 2}) {
    omp_set_num_threads(t);
    Xn[t - 1].resize(w.nx(), 2);
    Pn[t - 1].resize(w.nx(), 2);
    w.stepBatch(X, Uk, Uk1, Xn[t - 1]);
    w.adjointStepBatch(X, Pn[t - 1]);
  }
  omp_set_num_threads(saved);
  const auto bytes = sizeof(double) * static_cast<std::size_t>(X.size());
  EXPECT_EQ(std::memcmp(Xn[0].data(), Xn[1].data(), bytes), 0) << "forward step, 1 vs 2 threads";
  EXPECT_EQ(std::memcmp(Pn[0].data(), Pn[1].data(), bytes), 0) << "adjoint step, 1 vs 2 threads";
  // The split must not lose work: a batch column equals a single step (bitwise, as at REF).
  const Eigen::VectorXd x1 = w.step(X.col(1), Uk.col(1), Uk1.col(1));
  EXPECT_EQ(std::memcmp(x1.data(), Xn[1].col(1).data(), sizeof(double) * static_cast<std::size_t>(w.nx())),
            0);
  EXPECT_GT(Xn[1].col(1).segment(w.layout().bound, w.layout().K).norm(), 0.0);
}

TEST(WingPlant, V9StructuralZerosAndPredictorTwin) {
  const WingPlant w(WingConfig(), 30.0);
  const LinearModel m = w.explicitOperators();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(m.B.col(i).cwiseAbs().maxCoeff(), 0.0) << "B column " << i;
  for (int i = 4; i < 6; ++i) EXPECT_GT(m.B.col(i).cwiseAbs().maxCoeff(), 0.0) << "B column " << i;
  for (int i = 0; i < 6; ++i) EXPECT_GT(m.R.col(i).cwiseAbs().maxCoeff(), 0.0) << "R column " << i;
  for (int i = 0; i < 6; ++i)
    if (i != kYawRate) {
      EXPECT_EQ(m.D.col(i).cwiseAbs().maxCoeff(), 0.0) << "D column " << i;
    }
  EXPECT_GT(m.D(kRollMoment, kYawRate), 0.0);  // C_lr > 0
  EXPECT_EQ(m.P.cwiseAbs().maxCoeff(), 0.0);

  const LinearModel h = predictorRemoved(m);
  const Eigen::MatrixXd U = randomInputs(501, test::testSeed());
  const Trajectory e = simulateExplicit(m, U);
  Eigen::MatrixXd yh(6, U.cols());
  Eigen::VectorXd hk = Eigen::VectorXd::Zero(m.nx()) - m.R * U.col(0);  // h_0 = x_0 − R u_0
  for (Eigen::Index k = 0; k < U.cols(); ++k) {
    yh.col(k) = h.C * hk + h.D * U.col(k);
    hk = h.A * hk + h.B * U.col(k);
  }
  EXPECT_TRUE(test::matricesNear(yh, e.y, 1e-12, "y of the predictor-removed twin"));
}

TEST(WingPlant, V9SymmetricAndAntisymmetricInputs) {
  const WingPlant w(WingConfig(), 40.0);
  const Eigen::Index nm = w.config().modes;
  const Eigen::Index n = 200;
  for (int ch = 0; ch < 6; ++ch) {
    Eigen::MatrixXd U = Eigen::MatrixXd::Zero(6, n);
    U.row(ch) = randomInputs(n, 7 + ch).row(4);
    const Trajectory t = w.simulate(U);
    const Eigen::MatrixXd qR = t.x.middleRows(0, nm), qL = t.x.middleRows(nm, nm);
    const bool sym = (ch == kAlpha || ch == kPitchRate || ch == kMorphSym);
    const double scale = std::max(qR.cwiseAbs().maxCoeff(), 1e-300);
    if (sym) {
      EXPECT_LT((qR - qL).cwiseAbs().maxCoeff(), 1e-10 * scale) << "q_R = q_L, input " << ch;
      EXPECT_LT(t.y.row(kRollMoment).cwiseAbs().maxCoeff(), 1e-10 * t.y.row(kLift).cwiseAbs().maxCoeff())
          << "C_l = 0, input " << ch;
    } else {
      EXPECT_LT((qR + qL).cwiseAbs().maxCoeff(), 1e-10 * scale) << "q_R = -q_L, input " << ch;
      const double cl = t.y.row(kRollMoment).cwiseAbs().maxCoeff();
      EXPECT_LT(t.y.row(kLift).cwiseAbs().maxCoeff(), 1e-10 * cl) << "C_L = 0, input " << ch;
      EXPECT_LT(t.y.row(kPitchMoment).cwiseAbs().maxCoeff(), 1e-10 * cl) << "C_m = 0, input " << ch;
    }
  }
}

TEST(WingPlant, V8RigidSteadyConsistency) {
  WingConfig c;
  c.modes = 0;
  for (double V : {20.0, 50.0}) {
    const WingPlant w(c, V);
    const LinearModel m = w.explicitOperators();
    const Eigen::Index n = m.nx();
    const Eigen::VectorXd xs =
        (Eigen::MatrixXd::Identity(n, n) - m.A).partialPivLu().solve(m.B.col(0) + m.R.col(0));
    const double gain = (m.C * xs + m.D.col(0))(kLift);
    EXPECT_NEAR(gain, 4.5197, 1e-4) << "V = " << V;  // docs/plant.md V8 with far_last
    EXPECT_NEAR(gain, w.trim().CLalpha_rigid, 1e-10) << "steady state = folded-wake trim";
    EXPECT_TRUE(
        test::matricesNear(xs, w.steadyState(Eigen::VectorXd::Unit(6, 0)), 1e-10, "structured steady state"));
  }
  // Plain truncation (no far_last): 4.4583 at V = 20 and 4.5085 at V = 50 [P].
  c.far_last = false;
  EXPECT_NEAR(WingPlant(c, 20.0).staticGain()(kLift, kAlpha), 4.4583, printedTol(4.4583, 4));
  EXPECT_NEAR(WingPlant(c, 50.0).staticGain()(kLift, kAlpha), 4.5085, printedTol(4.5085, 4));
}

TEST(WingPlant, StaticFlexibleGains) {
  // docs/plant.md §2.7 [P]: flexible C_Lα and tip deflection per rad of α.
  const double V[] = {20, 30, 40, 50};
  const double cla[] = {4.6018, 4.7099, 4.8723, 5.1027};
  const double tip[] = {0.0524, 0.1214, 0.2252, 0.3728};
  for (int i = 0; i < 4; ++i) {
    const Eigen::MatrixXd G = WingPlant(WingConfig(), V[i]).staticGain();
    EXPECT_NEAR(G(kLift, kAlpha), cla[i], printedTol(cla[i], 4)) << "V = " << V[i];
    EXPECT_NEAR(G(kTipDeflection, kAlpha), tip[i], printedTol(tip[i], 4)) << "V = " << V[i];
  }
}

// Step of unit amplitude in channel ch at k = 1 (u_0 = 0, x_0 = 0).
Trajectory stepResponse(const WingPlant& w, int ch, Eigen::Index n = 500) {
  Eigen::MatrixXd U = Eigen::MatrixXd::Zero(6, n);
  U.block(ch, 1, 1, n - 1).setOnes();
  return w.simulate(U);
}

struct StepRef {
  int input, output, k, decimals;
  double value;
};

TEST(WingPlant, V10StepResponsesAtV20) {
  const WingPlant w(WingConfig(), 20.0);
  const StepRef refs[] = {{kAlpha, kLift, 1, 3, 9.623},
                          {kAlpha, kPitchMoment, 1, 3, -1.747},
                          {kAlpha, kLift, 10, 3, 4.250},
                          {kAlpha, kTipDeflection, 499, 4, 0.0524},
                          {kAlpha, kLift, 499, 3, 4.602},
                          {kAlpha, kPitchMoment, 499, 3, 0.039},
                          {kRollRate, kRollMoment, 1, 4, -0.1414},
                          {kRollRate, kRollMoment, 10, 4, -0.0560},
                          {kRollRate, kRollMoment, 499, 4, -0.0526},
                          {kPitchRate, kLift, 1, 4, 0.0925},
                          {kPitchRate, kPitchMoment, 1, 4, -0.0305},
                          {kPitchRate, kLift, 499, 4, 0.0678},
                          {kPitchRate, kPitchMoment, 499, 4, -0.0103},
                          {kYawRate, kRollMoment, 1, 4, 0.0143},
                          {kYawRate, kRollMoment, 499, 4, 0.0083},
                          {kMorphSym, kLift, 1, 3, 3.139},
                          {kMorphSym, kPitchMoment, 1, 3, -1.403},
                          {kMorphSym, kLift, 499, 3, 2.316},
                          {kMorphSym, kPitchMoment, 499, 3, -0.584},
                          {kMorphAsym, kRollMoment, 1, 3, -0.853},
                          {kMorphAsym, kRollMoment, 499, 3, -0.527}};
  Trajectory t[6];
  for (int ch = 0; ch < 6; ++ch) t[ch] = stepResponse(w, ch);
  for (const StepRef& r : refs)
    EXPECT_NEAR(t[r.input].y(r.output, r.k), r.value, printedTol(r.value, r.decimals))
        << "input " << WingPlant::inputNames()[r.input] << " output " << WingPlant::outputNames()[r.output]
        << " k = " << r.k;
}

TEST(WingPlant, V10StepResponseAtV50) {
  const WingPlant w(WingConfig(), 50.0);
  const Trajectory t = stepResponse(w, kAlpha);
  EXPECT_NEAR(t.y(kLift, 1), 5.671, printedTol(5.671, 3));
  EXPECT_NEAR(t.y(kLift, 499), 5.103, printedTol(5.103, 3));
  EXPECT_NEAR(t.y(kTipDeflection, 499), 0.3728, printedTol(0.3728, 4));
}

TEST(WingPlant, V7SpectralRadiiOnTheGrid) {
  const double V[] = {20, 30, 40, 50};
  const double rho[] = {0.97497, 0.96423, 0.95443, 0.94967};  // [P], 5 decimals
  for (int i = 0; i < 4; ++i) {
    const WingEigenResult e = eigenAnalysis(WingPlant(WingConfig(), V[i]));
    EXPECT_NEAR(e.spectral_radius, rho[i], 1e-5) << "V = " << V[i];
    EXPECT_LT(e.spectral_radius, 1.0);
    // matrix-free Arnoldi on the structured step gives the same dominant root
    const Eigen::VectorXcd lam = largestEigenvalues(WingPlant(WingConfig(), V[i]));
    EXPECT_NEAR(std::abs(lam[0]), e.spectral_radius, 1e-10) << "V = " << V[i];
    if (i == 0) {  // bending-like least-damped root: 9.94 Hz, ζ = 0.068 at V = 20
      EXPECT_NEAR(e.critical_frequency / (2.0 * kPi), 9.94, 0.005 + 1e-3 * 9.94);
      EXPECT_NEAR(e.critical_damping, 0.068, 0.0005 + 1e-3 * 0.068);
    }
    if (i == 3) {  // torsion-like at V = 50: 16.6 Hz
      EXPECT_NEAR(e.critical_frequency / (2.0 * kPi), 16.6, 0.05 + 1e-3 * 16.6);
    }
  }
}

}  // namespace
}  // namespace snaprom
