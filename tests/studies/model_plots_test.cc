// studies/model_plots: σ_max of a local model with algebraic terms against the transfer matrix
// H(zI − F)⁻¹(G + zL) + D + zP evaluated by a dense complex solve and a full SVD (independent of the
// Hessenberg path and of the ξ = z − Lu rewrite); the data's model at the same point, written as a
// solver model (A, B, R, C, D), gives the same curve through core's rewrite; the pole map draws one
// marker per eigenvalue; the HSV plot and the report's table follow the stored values.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <complex>
#include <random>

#include "core/error.h"
#include "studies/model_plots.h"

namespace snaprom {
namespace {

LocalModel randomLocal(std::mt19937& g, int nz, int nu, int ny, double radius, bool algebraic) {
  std::normal_distribution<double> n;
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = n(g);
    return m;
  };
  LocalModel m;
  Eigen::MatrixXd A = rnd(nz, nz);
  const double rho = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().cwiseAbs().maxCoeff();
  m.F = A * (radius / rho);
  m.G = rnd(nz, nu);
  m.H = rnd(ny, nz);
  m.D = rnd(ny, nu);
  if (algebraic) {
    m.L = rnd(nz, nu);
    m.P = 0.3 * rnd(ny, nu);
  }
  m.zbar = Eigen::VectorXd::Zero(nz);
  m.ubar = Eigen::VectorXd::Zero(nu);
  m.ybar = Eigen::VectorXd::Zero(ny);
  return m;
}

double directSigmaMax(const LocalModel& m, double dt, double omega) {
  using C = std::complex<double>;
  const C z = std::exp(C(0.0, omega * dt));
  const Eigen::Index n = m.F.rows();
  const Eigen::MatrixXcd Zi = z * Eigen::MatrixXcd::Identity(n, n) - m.F.cast<C>();
  Eigen::MatrixXcd rhs = m.G.cast<C>();
  if (m.L.size()) rhs += z * m.L.cast<C>();
  Eigen::MatrixXcd Gz = m.H.cast<C>() * Zi.fullPivLu().solve(rhs) + m.D.cast<C>();
  if (m.P.size()) Gz += z * m.P.cast<C>();
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(Gz).singularValues()(0);
}

ModelFileContent smallModel(bool algebraic) {
  std::mt19937 g(19);
  ModelFileContent c;
  c.lpv.method = "bmd";
  c.lpv.dt = 0.01;
  c.lpv.grid = Grid(Eigen::Vector3d(10.0, 20.0, 30.0), {"V"});
  for (int j = 0; j < 3; ++j) c.lpv.points.push_back(randomLocal(g, 5, 2, 3, 0.8 + 0.05 * j, algebraic));
  c.lpv.points[1].hsv = Eigen::VectorXd::LinSpaced(5, 1.0, 0.01);
  c.channels.parameter_units = {"m/s"};
  return c;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(ModelPlots, SigmaMaxEqualsTheDirectTransferMatrix) {
  const ModelFileContent c = smallModel(true);
  const Eigen::VectorXd omega = Eigen::VectorXd::LinSpaced(25, 0.1, 0.99 * M_PI / c.lpv.dt);
  for (const auto& p : c.lpv.points) {
    const Eigen::VectorXd s = localSigmaMax(p, c.lpv.dt, omega);
    for (Eigen::Index q = 0; q < omega.size(); ++q) {
      const double ref = directSigmaMax(p, c.lpv.dt, omega(q));
      EXPECT_NEAR(s(q), ref, 1e-9 * ref) << "omega " << omega(q);
    }
  }
}

TEST(ModelPlots, DataModelAtTheSamePointGivesTheSameCurve) {
  // The data's model is the local model itself as a solver model (R = L, no P): the plot must
  // match it to the grid point by rho and evaluate it through fromLinearModel's own rewrite.
  ModelFileContent c = smallModel(true);
  for (auto& p : c.lpv.points) p.P = Eigen::MatrixXd::Zero(p.D.rows(), p.D.cols());
  std::vector<ReferenceModel> refs;
  for (int j : {2, 0}) {
    const LocalModel& p = c.lpv.points[static_cast<std::size_t>(j)];
    LinearModel lm;
    lm.A = p.F, lm.B = p.G, lm.R = p.L, lm.C = p.H, lm.D = p.D, lm.dt = c.lpv.dt;
    refs.push_back({"D" + std::to_string(j), c.lpv.grid.point(j), lm});
  }
  ModelPlotOptions o;
  o.frequencies = 40;
  const SigmaMaxPlot r = sigmaMaxPlot(c, refs, o, "s");
  ASSERT_EQ(r.points, (std::vector<std::string>{"P000", "P001", "P002"}));
  ASSERT_EQ(r.reference_sigma.size(), 3u);
  EXPECT_EQ(r.reference_sigma[1].size(), 0) << "P001 has no data model";
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].message.find("P001"), std::string::npos);
  for (int j : {0, 2})
    for (Eigen::Index q = 0; q < r.frequency_hz.size(); ++q)
      EXPECT_NEAR(r.reference_sigma[j](q), r.model_sigma[j](q), 1e-9 * r.model_sigma[j](q)) << j << " " << q;
  EXPECT_NEAR(r.frequency_hz(r.frequency_hz.size() - 1), 0.5 / c.lpv.dt, 1e-6);
  EXPECT_EQ(count(r.figure.svg, "stroke-dasharray"), 2u + 2u) << "two dashed curves + their legend lines";
}

TEST(ModelPlots, PoleMapHasOneMarkerPerEigenvalueAndNamesTheParameter) {
  const ModelFileContent c = smallModel(false);
  const ModelSummary s = summarizeModel(c);
  const report::Figure f = poleMapFigure(s, c.channels, "poles");
  // 3 points × 5 eigenvalues, plus one legend marker per point.
  EXPECT_EQ(count(f.svg, "<circle"), 15u + 3u);
  EXPECT_NE(f.svg.find("V = 20 m/s"), std::string::npos);
  EXPECT_NE(f.caption.find("V (m/s)"), std::string::npos);
  report::Figure h;
  ASSERT_TRUE(hsvFigure(s, c.channels, "hsv", &h));
  EXPECT_EQ(count(h.svg, "<path"), 1u) << "only P001 stores HSVs";
}

TEST(ModelPlots, ReportTableAndBadOptions) {
  const ModelFileContent c = smallModel(false);
  const report::Report rep = modelPlotReport("m.h5", c, {}, {});
  ASSERT_EQ(rep.tables().size(), 1u);
  const ModelSummary s = summarizeModel(c);
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_EQ(rep.tables()[0].rows[j][2], report::formatNumber(s.points[j].stability, 6));
  EXPECT_EQ(rep.figures().size(), 3u);
  ModelPlotOptions o;
  o.points = {"P009"};
  EXPECT_THROW(sigmaMaxPlot(c, {}, o, "s"), InputError);
  o = {};
  o.frequencies = 1;
  EXPECT_THROW(o.validate(), InputError);
}

}  // namespace
}  // namespace snaprom
