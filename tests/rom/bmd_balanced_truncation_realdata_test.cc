// The projection part of BMD (seed 003 Algorithm 1 lines 1–18) fed exact Gramian factors is
// square-root balanced truncation (issue 4 check (c)), on the SLICOT AB09AD example
// (data/slicot-examples: 7 states, 2 inputs, 3 outputs, continuous time; published HSVs and the
// order-5 reduced system). Transfer functions are compared (basis invariant), never raw matrices.
#include <gtest/gtest.h>

#include <complex>
#include <fstream>
#include <sstream>

#include "gramian/model_gramian.h"
#include "rom/bmd.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

struct Ss {
  Eigen::MatrixXd A, B, C, D;
};

// Reads `rows × cols` numbers, row by row, from the stream.
Eigen::MatrixXd readRows(std::istream& in, int rows, int cols) {
  Eigen::MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) in >> M(i, j);
  return M;
}

Ss readAb09adData(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);  // title
  int n, m, p, nr;
  double tol;
  in >> n >> m >> p >> nr >> tol;
  std::getline(in, line);  // rest: DICO JOBN EQUIL ORDSEL
  Ss s;
  s.A = readRows(in, n, n);
  s.B = readRows(in, n, m);
  s.C = readRows(in, p, n);
  s.D = Eigen::MatrixXd::Zero(p, m);
  return s;
}

// The reduced system printed in results/AB09AD.res (after the headings).
Ss readAb09adResult(const std::filesystem::path& f, Eigen::VectorXd& hsv) {
  std::ifstream in(f);
  std::string line;
  Ss r;
  while (std::getline(in, line)) {
    if (line.find("Hankel singular values") != std::string::npos) hsv = readRows(in, 1, 7).transpose();
    if (line.find("matrix Ar") != std::string::npos) r.A = readRows(in, 5, 5);
    if (line.find("matrix Br") != std::string::npos) r.B = readRows(in, 5, 2);
    if (line.find("matrix Cr") != std::string::npos) r.C = readRows(in, 3, 5);
  }
  r.D = Eigen::MatrixXd::Zero(3, 2);
  return r;
}

Eigen::MatrixXcd tf(const Ss& s, std::complex<double> z) {
  const Eigen::Index n = s.A.rows();
  Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - s.A.cast<std::complex<double>>();
  return s.C.cast<std::complex<double>>() * M.partialPivLu().solve(s.B.cast<std::complex<double>>()) +
         s.D.cast<std::complex<double>>();
}

// Bilinear (Tustin) transform with prewarp-free parameter α: s = α (z − 1)/(z + 1). It preserves the
// Gramians, hence the Hankel singular values.
Ss toDiscrete(const Ss& c, double a) {
  const Eigen::Index n = c.A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd M = (a * I - c.A).inverse();
  return {(a * I + c.A) * M, std::sqrt(2 * a) * M * c.B, std::sqrt(2 * a) * c.C * M, c.D + c.C * M * c.B};
}
Ss toContinuous(const Ss& d, double a) {
  const Eigen::Index n = d.A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd N = (d.A + I).inverse();
  return {a * (d.A - I) * N, std::sqrt(2 * a) * N * d.B, std::sqrt(2 * a) * d.C * N, d.D - d.C * N * d.B};
}

const std::vector<double> kFreqs = {0.0, 0.01, 0.1, 1.0, 3.0, 10.0, 100.0};

// max_ω ‖G1(jω) − G2(jω)‖ / max_ω ‖G2(jω)‖.
double tfError(const Ss& a, const Ss& b) {
  double num = 0, den = 0;
  for (double w : kFreqs) {
    const std::complex<double> s(0.0, w);
    num = std::max(num, (tf(a, s) - tf(b, s)).norm());
    den = std::max(den, tf(b, s).norm());
  }
  return num / den;
}

Ss petrovGalerkin(const Ss& s, const BmdProjection& p) {
  const Eigen::MatrixXd Wt = p.W[0].transpose();
  return {Wt * s.A * p.V, Wt * s.B, s.C * p.V, s.D};
}

TEST(BmdBalancedTruncation, Ab09adHsvsAndReducedTransferFunction) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  const Ss sys = readAb09adData(dir / "data" / "AB09AD.dat");
  Eigen::VectorXd hsv_pub;
  const Ss printed = readAb09adResult(dir / "results" / "AB09AD.res", hsv_pub);
  ASSERT_EQ(hsv_pub.size(), 7);

  const double alpha = 1.0;
  const Ss disc = toDiscrete(sys, alpha);
  const GramianFactors gd = gramianFactorsFromModel(disc.A, disc.B, disc.C);  // exact Stein factors
  ModelGramianOptions cont;
  cont.discrete = false;
  const GramianFactors gc = gramianFactorsFromModel(sys.A, sys.B, sys.C, Eigen::MatrixXd(), cont);
  // Published HSVs carry 4 decimals: rounding ≤ 5e-5.
  EXPECT_TRUE(test::matricesNearAbs(gd.hsv, hsv_pub, 5e-5, "HSVs of the bilinear-discretised system"));
  EXPECT_TRUE(test::matricesNearAbs(gc.hsv, hsv_pub, 5e-5, "HSVs of the continuous system"));

  // BMD projection at one grid point, order 5, on the continuous factors: Petrov–Galerkin
  // (WᵀAV, WᵀB, CV) is square-root BT. The printed model's 50 entries carry 4 decimals, i.e. an
  // entry-wise perturbation |δ| ≤ 5e-5; to first order it moves G(jω) by at most
  // ‖C R‖‖ΔA‖_F‖R B‖ + ‖ΔC‖_F‖R B‖ + ‖C R‖‖ΔB‖_F with R = (jωI − A_r)⁻¹. That bound (×1.5 for the
  // second-order terms) is the tolerance at each frequency: near the lightly damped pair at ω ≈ 3
  // it is larger than 1e-4 of the peak (measured error there 1.2e-4 of the peak, 4e-5 elsewhere).
  const BmdProjection pc = bmdProjection({gc}, 5);
  EXPECT_LT(pc.biorthogonality_error[0], 1e-10);
  const Ss bt = petrovGalerkin(sys, pc);
  const double ec = tfError(bt, printed);
  for (double w : kFreqs) {
    const std::complex<double> s(0.0, w);
    const Eigen::MatrixXcd R =
        (s * Eigen::MatrixXcd::Identity(5, 5) - printed.A.cast<std::complex<double>>()).inverse();
    const double cr = (printed.C.cast<std::complex<double>>() * R).operatorNorm();
    const double rb = (R * printed.B.cast<std::complex<double>>()).operatorNorm();
    const double bound = 1.5 * 5e-5 * (cr * 5.0 * rb + std::sqrt(15.0) * rb + cr * std::sqrt(10.0));
    EXPECT_LE((tf(bt, s) - tf(printed, s)).norm(), bound) << "omega = " << w;
  }

  // On the discretised system the projection is discrete square-root BT: biorthogonal, and the
  // BT error bound ‖G − G_r‖_∞ ≤ 2 Σ_{i>5} σ_i holds on the unit circle.
  const BmdProjection pd = bmdProjection({gd}, 5);
  EXPECT_LT(pd.biorthogonality_error[0], 1e-10);
  const Ss red = petrovGalerkin(disc, pd);
  double worst = 0;
  for (int k = 0; k <= 400; ++k) {
    const std::complex<double> z = std::polar(1.0, M_PI * k / 400.0);
    worst = std::max(worst, (tf(disc, z) - tf(red, z)).operatorNorm());
  }
  EXPECT_LE(worst, 2 * (gd.hsv(5) + gd.hsv(6)));
  // Mapped back by the inverse bilinear transform it is NOT the continuous BT model (truncation
  // and the bilinear map do not commute): reported, not asserted.
  const double eback = tfError(toContinuous(red, alpha), printed);
  std::printf(
      "AB09AD: continuous BMD projection vs printed Ar,Br,Cr: %.2e; discrete BT mapped back: %.2e; "
      "discrete ||G-Gr||_inf = %.4f <= bound %.4f\n",
      ec, eback, worst, 2 * (hsv_pub(5) + hsv_pub(6)));
}

TEST(BmdBalancedTruncation, BiorthogonalAtEveryGridPoint) {
  // Several grid points (perturbed AB09AD-like systems): W_jᵀV = I to 1e-10 at each.
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  const Ss sys = readAb09adData(dir / "data" / "AB09AD.dat");
  std::vector<GramianFactors> gs;
  for (double scale : {0.8, 1.0, 1.3, 1.7}) {
    const Ss d = toDiscrete({sys.A * scale, sys.B, sys.C, sys.D}, 1.0);
    gs.push_back(gramianFactorsFromModel(d.A, d.B, d.C));
  }
  for (bool w : {false, true}) {
    BmdOptions o;
    o.hsv_weighting = w;
    const BmdProjection p = bmdProjection(gs, 5, o);
    for (std::size_t j = 0; j < gs.size(); ++j) {
      EXPECT_TRUE(test::matricesNearAbs(p.W[j].transpose() * p.V, Eigen::MatrixXd::Identity(5, 5), 1e-10,
                                        "W_j^T V at point " + std::to_string(j)));
      EXPECT_LT(p.biorthogonality_error[j], 1e-10);
    }
    EXPECT_TRUE(
        test::matricesNearAbs(p.V.transpose() * p.V, Eigen::MatrixXd::Identity(5, 5), 1e-12, "V^T V"));
  }
}

}  // namespace
}  // namespace snaprom
