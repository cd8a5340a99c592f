// Lyapunov solvers against the SLICOT reference examples (../shared/data/slicot-examples, BSD-3):
// SB03MD (Stein), SB03QD (continuous, unstable A), SB03OD (continuous, Cholesky factor) and the
// Hankel singular values of the AB09AD system from results/AB09AD.res.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "linalg/lyapunov.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

// A SLICOT example data file: line 1 title, line 2 scalar parameters, then numbers read row by row.
struct SlicotData {
  std::vector<std::string> params;
  std::vector<double> numbers;
  std::size_t next = 0;
  Eigen::MatrixXd rowMajor(Eigen::Index r, Eigen::Index c) {
    if (next + std::size_t(r * c) > numbers.size()) throw std::runtime_error("SLICOT data: too few numbers");
    Eigen::MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < c; ++j) M(i, j) = numbers[next++];
    return M;
  }
};

SlicotData readDat(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  SlicotData d;
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::istringstream ps(line);
  for (std::string t; ps >> t;) d.params.push_back(t);
  for (std::string t; in >> t;) d.numbers.push_back(std::stod(t));
  return d;
}

// The matrix printed after `header` in a .res file (rows of numbers until a blank line).
Eigen::MatrixXd readRes(const std::filesystem::path& file, const std::string& header) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && line.find(header) == std::string::npos) {
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> r;
    for (double v; ls >> v;) r.push_back(v);
    if (r.empty()) break;
    rows.push_back(r);
  }
  if (rows.empty()) throw std::runtime_error("no matrix after '" + header + "' in " + file.string());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(Eigen::Index(rows.size()), Eigen::Index(rows.back().size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size(); ++j) M(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return M;
}

// Results are printed with 4 decimals: half a unit in the last digit, plus round-off.
constexpr double kPrinted = 0.5e-4 + 1e-12;

TEST(LyapunovSlicot, SB03MD_Stein) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  SlicotData d = readDat(dir / "data/SB03MD.dat");
  ASSERT_EQ(d.params[0], "3");
  ASSERT_EQ(d.params[1], "D");  // DICO = D, TRANA = N: Aᵀ X A − X = C
  const Eigen::MatrixXd A = d.rowMajor(3, 3), C = d.rowMajor(3, 3);
  LyapunovOptions o;
  o.require_stable = false;  // λ(A) = 2, 3, 4: not stable, but λ_i λ_j ≠ 1
  // Aᵀ X A − X = C is our form Ã X Ãᵀ − X + Q = 0 with Ã = Aᵀ, Q = −C.
  const LyapunovResult r = solveDiscreteLyapunov(A.transpose(), -C, o);
  const Eigen::MatrixXd Xref = readRes(dir / "results/SB03MD.res", "solution matrix X");
  EXPECT_TRUE(test::matricesNearAbs(r.X, Xref, kPrinted, "SB03MD X"));
  // The printed solution is integer and exact: check it to round-off too.
  EXPECT_TRUE(test::matricesNear(r.X, Xref.array().round().matrix(), 1e-13, "SB03MD X (exact)"));
  EXPECT_LE(r.relative_residual, 1e-14);
}

TEST(LyapunovSlicot, SB03QD_ContinuousUnstable) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  SlicotData d = readDat(dir / "data/SB03QD.dat");
  const Eigen::MatrixXd A = d.rowMajor(3, 3), C = d.rowMajor(3, 3);
  LyapunovOptions o;
  o.require_stable = false;
  // SB03QD (DICO = C via SB03MY conventions, TRANA = N): Aᵀ X + X A = C.
  const LyapunovResult r = solveContinuousLyapunov(A.transpose(), -C, o);
  EXPECT_TRUE(test::matricesNearAbs(r.X, readRes(dir / "results/SB03QD.res", "solution matrix X"), kPrinted,
                                    "SB03QD X"));
  EXPECT_LE(r.relative_residual, 1e-14);
  EXPECT_THROW(solveContinuousLyapunov(A.transpose(), -C), NumericalError);  // A is unstable
}

TEST(LyapunovSlicot, SB03OD_CholeskyFactor) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  SlicotData d = readDat(dir / "data/SB03OD.dat");
  ASSERT_EQ(d.params[0], "4");
  ASSERT_EQ(d.params[1], "5");
  const Eigen::MatrixXd A = d.rowMajor(4, 4), B = d.rowMajor(5, 4);
  // SB03OD, DICO = C, TRANS = N: Aᵀ X + X A = −Bᵀ B, X = Uᵀ U.
  const LyapunovResult r = solveContinuousLyapunov(A.transpose(), B.transpose() * B, LyapunovOptions{});
  const Eigen::MatrixXd Xref = readRes(dir / "results/SB03OD.res", "solution matrix X");
  EXPECT_TRUE(test::matricesNearAbs(r.X, Xref, kPrinted, "SB03OD X"));
  EXPECT_TRUE(test::matricesNear(r.X, Xref.array().round().matrix(), 1e-12, "SB03OD X (exact integers)"));
  const Eigen::MatrixXd L = psdFactor(r.X);
  EXPECT_EQ(L.cols(), 4);
  EXPECT_TRUE(test::matricesNear(L * L.transpose(), Xref, 1e-12, "L L^T"));
  // The printed Cholesky factor Uᵀ (lower triangular) satisfies Uᵀ U = X too.
  const Eigen::MatrixXd Ut = readRes(dir / "results/SB03OD.res", "Cholesky factor U");
  EXPECT_TRUE(test::matricesNear(Ut * Ut.transpose(), Xref, 1e-12, "SLICOT U^T U"));
}

TEST(LyapunovSlicot, AB09AD_HankelSingularValues) {
  SNAPROM_REQUIRE_DATA(dir, "slicot-examples");
  SlicotData d = readDat(dir / "data/AB09AD.dat");
  ASSERT_EQ(d.params[0], "7");
  ASSERT_EQ(d.params[5], "C");
  const Eigen::MatrixXd A = d.rowMajor(7, 7), B = d.rowMajor(7, 2), C = d.rowMajor(3, 7);
  const Eigen::MatrixXd Wc = solveContinuousLyapunov(A, B * B.transpose());
  const Eigen::MatrixXd Wo = solveContinuousLyapunov(A.transpose(), C.transpose() * C);
  const Eigen::MatrixXd hsv_ref = readRes(dir / "results/AB09AD.res", "Hankel singular values");
  ASSERT_EQ(hsv_ref.size(), 7);
  // Square-root form: σ(Loᵀ Lc).
  const Eigen::MatrixXd Lc = psdFactor(Wc), Lo = psdFactor(Wo);
  Eigen::VectorXd hsv = Eigen::VectorXd::Zero(7);
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(Lo.transpose() * Lc).singularValues();
  hsv.head(s.size()) = s;
  EXPECT_TRUE(test::matricesNearAbs(hsv, hsv_ref.transpose(), kPrinted, "HSV sv(Lo^T Lc)"));
  // sqrt(eig(Wc Wo)).
  Eigen::VectorXd ev = (Wc * Wo).eigenvalues().real();
  std::sort(ev.data(), ev.data() + ev.size(), std::greater<double>());
  EXPECT_TRUE(test::matricesNearAbs(ev.cwiseMax(0.0).cwiseSqrt(), hsv_ref.transpose(), kPrinted,
                                    "HSV sqrt(eig(Wc Wo))"));
}

}  // namespace
}  // namespace snaprom
