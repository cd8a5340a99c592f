#include "studies/model_diagnostics.h"

#include <algorithm>
#include <cmath>

#include "studies/error_metrics.h"

namespace snaprom {

namespace {

template <typename Member>
Eigen::MatrixXd trimAlong(const RomData& data, const Eigen::Ref<const Eigen::MatrixXd>& rho, Member member) {
  const Eigen::Index n = data.points.empty() ? 0 : (data.points.front().trim.*member).size();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, rho.cols());
  for (Eigen::Index k = 0; k < rho.cols(); ++k)
    for (auto [i, w] : data.grid.weights(Eigen::VectorXd(rho.col(k)), OutOfGrid::clamp))
      out.col(k) += w * (data.points[i].trim.*member);
  return out;
}

// Accumulates ‖X‖² and ‖(I − VVᵀ)X‖² (V orthonormal columns).
struct Capture {
  double total = 0, outside = 0;
  void add(const Eigen::MatrixXd& V, const Eigen::Ref<const Eigen::MatrixXd>& X) {
    total += X.squaredNorm();
    outside += (X - V * (V.transpose() * X)).squaredNorm();
  }
  double percent() const { return total > 0 ? 100.0 * std::sqrt(outside / total) : ModelDiagnostic::kNaN; }
};

// The fitted model's basis with the exact operators of every point (see the header).
LpvModel exactProjection(const LpvModel& fitted, const std::vector<const LinearModel*>& ops) {
  LpvModel m = fitted;
  const Eigen::MatrixXd& V = fitted.V;
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    LocalModel& lm = m.points[j];
    const LinearModel& op = *ops[j];
    const Eigen::MatrixXd Wt = (lm.W.size() ? lm.W : V).transpose();
    lm.F = Wt * (op.A * V);
    lm.G = Wt * op.B;
    lm.L = op.R.size() ? Eigen::MatrixXd(Wt * op.R) : Eigen::MatrixXd::Zero(V.cols(), op.nu());
    lm.H = op.C * V;
    lm.D = op.D;
    lm.P = op.P.size() ? op.P : Eigen::MatrixXd::Zero(op.ny(), op.nu());
  }
  return m;
}

// ‖c(ρ)(x − V z)‖² and ‖c(ρ)x‖² over a run, z = Σ_i w_i W_iᵀ x (states about the trim at ρ_k).
void outputLoss(const LpvModel& m, const std::vector<const LinearModel*>& ops, const RomData& data,
                const DiagnosticCase& c, int po, double& lost, double& total) {
  const Eigen::MatrixXd X = c.run->x - stateTrimAlong(data, c.rho);
  for (Eigen::Index k = 0; k < X.cols(); ++k) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(m.V.cols());
    Eigen::RowVectorXd crow = Eigen::RowVectorXd::Zero(X.rows());
    for (auto [i, w] : data.grid.weights(Eigen::VectorXd(c.rho.col(k)), OutOfGrid::clamp)) {
      const Eigen::MatrixXd& W = m.points[i].W.size() ? m.points[i].W : m.V;
      z += w * (W.transpose() * X.col(k));
      crow += w * ops[i]->C.row(po);
    }
    const double y = crow.dot(X.col(k)), e = y - crow.dot(m.V * z);
    lost += e * e;
    total += y * y;
  }
}

double caseError(const StudyModel& m, const DiagnosticCase& c, const RomData& data, int po, int lag,
                 const ErrorNormalisation& scale) {
  const Trajectory& r = *c.run;
  const Eigen::Index M = r.u.cols() - lag;
  Eigen::VectorXd x0;
  if (r.hasStates()) x0 = r.x.col(0);
  const Prediction p = predict(m, c.rho, r.u, r.hasStates() ? &x0 : nullptr);
  return relativeError(r.y.middleCols(lag, M), p.y.leftCols(M),
                       outputTrimAlong(data, c.rho.middleCols(lag, M)), scale)
      .percent(po);
}

}  // namespace

Eigen::MatrixXd outputTrimAlong(const RomData& data, const Eigen::Ref<const Eigen::MatrixXd>& rho) {
  return trimAlong(data, rho, &Trim::y);
}

Eigen::MatrixXd stateTrimAlong(const RomData& data, const Eigen::Ref<const Eigen::MatrixXd>& rho) {
  return trimAlong(data, rho, &Trim::x);
}

std::vector<ModelDiagnostic> modelDiagnostics(const std::vector<MethodSweep>& sweeps, const RomData& training,
                                              const std::vector<const LinearModel*>& operators,
                                              const std::vector<DiagnosticCase>& cases,
                                              const std::vector<int>& orders, int po, int lag,
                                              const ErrorNormalisation& scale) {
  std::vector<ModelDiagnostic> out;
  const bool exact =
      !operators.empty() && operators.size() == training.points.size() &&
      std::all_of(operators.begin(), operators.end(), [&](const LinearModel* op) {
        return op && op->nx() == training.nx() && op->nu() == training.nu() && op->ny() == training.ny();
      });
  for (const auto& s : sweeps)
    for (const auto& m : s.models) {
      if (std::find(orders.begin(), orders.end(), m.order) == orders.end()) continue;
      ModelDiagnostic d;
      d.method = toString(s.method);
      d.order = m.order;
      const RomResult& res = m.result;
      d.points = static_cast<int>(res.spectral_radius.size());
      if (!res.regression_residual.empty()) {
        d.median_residual = medianOfFinite(res.regression_residual);
        d.max_residual = *std::max_element(res.regression_residual.begin(), res.regression_residual.end());
      }
      if (!res.spectral_radius.empty()) {
        d.max_spectral_radius = *std::max_element(res.spectral_radius.begin(), res.spectral_radius.end());
        d.unstable_points = static_cast<int>(std::count_if(
            res.spectral_radius.begin(), res.spectral_radius.end(), [](double r) { return !(r < 1.0); }));
      }
      if (m.lpv && m.lpv->hasBasis()) {
        const Eigen::MatrixXd& V = m.lpv->V;
        Capture train, val;
        for (const auto& p : training.points) train.add(V, p.X0);
        for (const auto& c : cases)
          if (c.run->hasStates()) val.add(V, c.run->x - stateTrimAlong(training, c.rho));
        d.train_unexplained = train.percent();
        d.validation_unexplained = val.percent();
      }
      std::vector<double> fitted, projected;
      double lost = 0, total = 0;
      for (const auto& c : cases) {
        fitted.push_back(caseError(m, c, training, po, lag, scale));
        if (exact && m.lpv && m.lpv->hasBasis()) {
          StudyModel pm = m;
          pm.lpv = std::make_shared<const LpvModel>(exactProjection(*m.lpv, operators));
          projected.push_back(caseError(pm, c, training, po, lag, scale));
          if (c.run->hasStates()) outputLoss(*m.lpv, operators, training, c, po, lost, total);
        }
      }
      if (total > 0) d.output_projection_loss = 100.0 * std::sqrt(lost / total);
      d.fitted_error = medianOfFinite(fitted);
      d.exact_projection_error = medianOfFinite(projected);
      out.push_back(std::move(d));
    }
  return out;
}

}  // namespace snaprom
