#include "rom/admdc.h"

#include <algorithm>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "core/parallel_for.h"
#include "core/threading.h"
#include "gramian/detail/dense_numerics.h"

namespace snaprom {

const char* toString(BankInterpolation i) {
  return i == BankInterpolation::linear ? "linear" : "spline";
}

BankInterpolation bankInterpolationFromString(const std::string& s) {
  if (s == "linear") return BankInterpolation::linear;
  if (s == "spline") return BankInterpolation::spline;
  throw OptionError("interpolation", s, "expected linear or spline");
}

namespace {

template <typename T>
void append(std::vector<T>& to, const std::vector<T>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

// The per-point fields DmdcPoint::fit fills.
void appendPointResult(const RomResult& part, RomResult& res) {
  append(res.warnings, part.warnings);
  append(res.truncation_rank, part.truncation_rank);
  append(res.regression_rank, part.regression_rank);
  append(res.regression_columns, part.regression_columns);
  append(res.regression_residual, part.regression_residual);
  append(res.spectral_radius, part.spectral_radius);
  append(res.point_singular_values, part.point_singular_values);
}

AdmdcFit assemble(const RomData& data, const DmdcOptions& o,
                  const std::vector<std::unique_ptr<DmdcPoint>>& pts, int nz) {
  AdmdcFit fit;
  RomResult& res = fit.result;
  res.method = o.algebraic ? "admdc" : "dmdc";
  res.algebraic = o.algebraic;
  ScopedTimer t(res.timings, "local_models");
  if (nz == 0)
    for (const auto& p : pts) nz = std::max(nz, p->gavishDonohoX1Rank());
  res.order = nz;
  fit.bank.grid = data.grid;
  fit.bank.order = nz;
  fit.bank.algebraic = o.algebraic;
  fit.model.method = res.method;
  fit.model.grid = data.grid;
  // Local models in parallel (one BLAS thread each), diagnostics merged in grid order: the same
  // result as one loop over the points, whatever the thread count.
  const int n = static_cast<int>(pts.size());
  std::vector<DmdcLocal> locs(pts.size());
  std::vector<RomResult> parts(pts.size());
  parallelFor(pts.size(), [&](std::size_t j) { locs[j] = pts[j]->fit(nz, parts[j]); });
  for (int j = 0; j < n; ++j) {
    appendPointResult(parts[j], res);
    fit.model.points.push_back(locs[j].model);
    fit.bank.members.push_back(std::move(locs[j]));
  }
  if (data.points.size() > 1)
    res.warnings.push_back(
        {"not_lpv",
         "aDMDc bank: every grid point has its own POD basis, so the local models share no "
         "state and must not be interpolated; simulating the bank runs every local model "
         "and interpolates their outputs and lifted states instead"});
  fit.model.warnings = res.warnings;
  return fit;
}

// max_order: the largest n_z any fit will ask for (≤ 0: unknown, all singular vectors).
std::vector<std::unique_ptr<DmdcPoint>> factorAll(const RomData& data, const DmdcOptions& o, int max_order) {
  std::vector<std::unique_ptr<DmdcPoint>> pts(data.points.size());
  // Points are independent, one BLAS thread each: no oversubscription, the same round-off.
  parallelFor(data.points.size(), [&](std::size_t j) {
    pts[j] = std::make_unique<DmdcPoint>(data.points[j], o, internal::pointName(data, j), max_order);
  });
  return pts;
}

}  // namespace

AdmdcSweep fitAdmdcSweep(const RomData& data, const DmdcOptions& options, const std::vector<int>& orders) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  internal::checkOrders(orders);
  data.validate();
  AdmdcSweep sweep;
  sweep.orders = orders;
  std::vector<std::unique_ptr<DmdcPoint>> pts;
  {
    ScopedTimer t(sweep.timings, "svd");
    pts = factorAll(data, options, *std::max_element(orders.begin(), orders.end()));  // orders >= 1
  }
  for (int nz : orders) sweep.fits.push_back(assemble(data, options, pts, nz));
  return sweep;
}

AdmdcFit fitAdmdc(const RomData& data, const DmdcOptions& options) {
  const SerialBlas serial_blas;  // the threading policy (core/threading.h)
  options.validate();
  data.validate();
  Timings shared;
  std::vector<std::unique_ptr<DmdcPoint>> pts;
  {
    ScopedTimer t(shared, "svd");
    pts = factorAll(data, options, options.order);
  }
  AdmdcFit f = assemble(data, options, pts, options.order);
  f.result.timings.insert(f.result.timings.begin(), shared.begin(), shared.end());
  return f;
}

Eigen::VectorXd splineWeights(const std::vector<double>& xs, double rho) {
  const int n = static_cast<int>(xs.size());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  if (n == 1) {
    w(0) = 1;
    return w;
  }
  // Interval (extrapolation uses the end pieces).
  int i = 0;
  while (i < n - 2 && rho > xs[i + 1]) ++i;
  if (n == 2) {
    const double t = (rho - xs[0]) / (xs[1] - xs[0]);
    w << 1 - t, t;
    return w;
  }
  if (n == 3) {  // not-a-knot with 3 points: the interpolating parabola
    for (int a = 0; a < 3; ++a) {
      double l = 1;
      for (int b = 0; b < 3; ++b)
        if (b != a) l *= (rho - xs[b]) / (xs[a] - xs[b]);
      w(a) = l;
    }
    return w;
  }
  // Second-derivative (moment) system with not-a-knot ends; the spline is linear in the data, so
  // the weights are the spline of each unit vector evaluated at rho.
  std::vector<double> h(n - 1);
  for (int k = 0; k < n - 1; ++k) h[k] = xs[k + 1] - xs[k];
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), Bm = Eigen::MatrixXd::Zero(n, n);  // A M = Bm y
  for (int k = 1; k < n - 1; ++k) {
    A(k, k - 1) = h[k - 1];
    A(k, k) = 2 * (h[k - 1] + h[k]);
    A(k, k + 1) = h[k];
    Bm(k, k + 1) += 6 / h[k];
    Bm(k, k) += -6 / h[k] - 6 / h[k - 1];
    Bm(k, k - 1) += 6 / h[k - 1];
  }
  // (M1 − M0)/h0 = (M2 − M1)/h1 ; (M_{n−2} − M_{n−3})/h_{n−3} = (M_{n−1} − M_{n−2})/h_{n−2}
  A(0, 0) = -1 / h[0];
  A(0, 1) = 1 / h[0] + 1 / h[1];
  A(0, 2) = -1 / h[1];
  A(n - 1, n - 3) = -1 / h[n - 3];
  A(n - 1, n - 2) = 1 / h[n - 3] + 1 / h[n - 2];
  A(n - 1, n - 1) = -1 / h[n - 2];
  const Eigen::MatrixXd Mm = A.fullPivLu().solve(Bm);  // moments per unit data vector (columns)
  const double hi = h[i], a = xs[i + 1] - rho, b = rho - xs[i];
  for (int j = 0; j < n; ++j) {
    const double yi = (j == i), yi1 = (j == i + 1);
    const double Mi = Mm(i, j), Mi1 = Mm(i + 1, j);
    w(j) = Mi * a * a * a / (6 * hi) + Mi1 * b * b * b / (6 * hi) + (yi / hi - Mi * hi / 6) * a +
           (yi1 / hi - Mi1 * hi / 6) * b;
  }
  return w;
}

BankSimulationResult simulateBank(const AdmdcBank& bank, const Eigen::Ref<const Eigen::MatrixXd>& rho,
                                  const Eigen::Ref<const Eigen::MatrixXd>& u,
                                  const BankSimulationOptions& options) {
  if (bank.members.empty()) throw InputError("simulateBank: empty bank");
  const Eigen::Index N = u.cols(), nu = bank.members.front().model.nu(), ny = bank.members.front().model.ny();
  const Eigen::Index nx = bank.nx();
  if (u.rows() != nu)
    throw InputError("simulateBank: u has " + std::to_string(u.rows()) +
                     " rows, expected n_u = " + std::to_string(nu));
  if (rho.rows() != bank.grid.dimension())
    throw InputError("simulateBank: rho has " + std::to_string(rho.rows()) +
                     " rows, expected n_rho = " + std::to_string(bank.grid.dimension()));
  if (rho.cols() != N && rho.cols() != 1)
    throw InputError("simulateBank: rho has " + std::to_string(rho.cols()) + " samples, u " +
                     std::to_string(N));
  if (!u.allFinite() || !rho.allFinite()) throw InputError("simulateBank: u or rho contains NaN or Inf");
  if (options.initial_state.size() && options.initial_state.size() != nx)
    throw InputError("simulateBank: initial_state has " + std::to_string(options.initial_state.size()) +
                     " entries, expected n_x = " + std::to_string(nx));
  if (!options.initial_state.allFinite()) throw InputError("simulateBank: initial_state contains NaN or Inf");
  if (options.interpolation == BankInterpolation::spline && bank.grid.dimension() != 1)
    throw OptionError("interpolation", "spline", "needs a 1-D grid");
  const std::size_t ng = bank.members.size();
  BankSimulationResult out;
  out.y = Eigen::MatrixXd::Zero(ny, N);
  if (options.lift_states) out.x = Eigen::MatrixXd::Zero(nx, N);
  // Weights per sample.
  std::vector<double> xs;
  for (Eigen::Index j = 0; j < bank.grid.size(); ++j) xs.push_back(bank.grid.value(j));
  Eigen::MatrixXd Wt(ng, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::VectorXd r = rho.col(rho.cols() == 1 ? 0 : k);
    bool outside = false;
    if (options.interpolation == BankInterpolation::linear) {
      Wt.col(k).setZero();
      for (const auto& [idx, wt] : bank.grid.weights(r, options.out_of_grid, &outside)) Wt(idx, k) = wt;
    } else {
      bank.grid.weights(r, options.out_of_grid, &outside);  // range check / policy
      const double rv =
          options.out_of_grid == OutOfGrid::clamp ? std::clamp(r(0), xs.front(), xs.back()) : r(0);
      Wt.col(k) = splineWeights(xs, rv);
    }
    out.outside_samples += outside ? 1 : 0;
  }
  if (out.outside_samples)
    out.warnings.push_back({"outside_grid", "bank simulation: " + std::to_string(out.outside_samples) +
                                                " samples with the parameter outside the grid (" +
                                                toString(options.out_of_grid) + ")"});
  for (std::size_t j = 0; j < ng; ++j) {
    if (Wt.row(j).cwiseAbs().maxCoeff() == 0) continue;  // member never used
    const DmdcLocal& mem = bank.members[j];
    const LocalModel& m = mem.model;
    const bool alg = m.algebraic();
    Eigen::VectorXd z = options.initial_state.size()
                            ? Eigen::VectorXd(mem.Uhat.transpose() * (options.initial_state - m.xbar))
                            : Eigen::VectorXd::Zero(m.nz());
    for (Eigen::Index k = 0; k < N; ++k) {
      const Eigen::VectorXd uk = u.col(k) - m.ubar;
      const Eigen::VectorXd uk1 = u.col(std::min(k + 1, N - 1)) - m.ubar;
      Eigen::VectorXd yk = m.ybar + m.H * z + m.D * uk;
      if (alg) yk += m.P * uk1;
      const double w = Wt(j, k);
      if (w != 0) {
        out.y.col(k) += w * yk;
        if (options.lift_states) out.x.col(k) += w * (mem.Uhat * z + m.xbar);
      }
      Eigen::VectorXd zn = m.F * z + m.G * uk;
      if (alg) zn += m.L * uk1;
      z = std::move(zn);
    }
  }
  return out;
}

}  // namespace snaprom
