#include "solvers/lti_simulator.h"

#include <cmath>

#include "core/error.h"

namespace snaprom {
namespace {

std::string dims(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

void expect(const Eigen::MatrixXd& M, Eigen::Index r, Eigen::Index c, const std::string& name,
            const std::string& what) {
  if (M.rows() != r || M.cols() != c)
    throw InputError(what + ": " + name + " is " + dims(M) + ", expected " + std::to_string(r) + "x" +
                     std::to_string(c));
}

}  // namespace

LinearModel toExplicit(const DescriptorSystem& s) {
  const Eigen::Index n = s.F.rows();
  if (n == 0 || s.F.cols() != n)
    throw InputError("descriptor system: F is " + dims(s.F) + ", expected square and non-empty");
  LinearModel m;
  const Eigen::Index nu = s.G.cols();
  expect(s.G, n, nu, "G", "descriptor system");
  if (s.H.size()) expect(s.H, n, nu, "H", "descriptor system");
  if (s.E.size()) {
    expect(s.E, n, n, "E", "descriptor system");
    Eigen::FullPivLU<Eigen::MatrixXd> lu(s.E);
    if (!lu.isInvertible())
      throw NumericalError("descriptor system: E (" + dims(s.E) + ") is singular (rank " +
                           std::to_string(lu.rank()) + ")");
    Eigen::PartialPivLU<Eigen::MatrixXd> plu(s.E);
    m.A = plu.solve(s.F);
    m.B = plu.solve(s.G);
    m.R = s.H.size() ? Eigen::MatrixXd(plu.solve(s.H)) : Eigen::MatrixXd::Zero(n, nu);
  } else {
    m.A = s.F;
    m.B = s.G;
    m.R = s.H.size() ? s.H : Eigen::MatrixXd::Zero(n, nu);
  }
  m.C = s.C;
  m.D = s.D;
  m.P = s.P;
  return m;
}

LtiSimulator::LtiSimulator(const DescriptorSystem& sys) {
  const LinearModel m = toExplicit(sys);
  A_ = m.A;
  B_ = m.B;
  R_ = m.R;
  C_ = m.C;
  D_ = m.D;
  P_ = m.P;
  checkAndFill("descriptor system");
}

LtiSimulator::LtiSimulator(const LinearModel& m) : A_(m.A), B_(m.B), R_(m.R), C_(m.C), D_(m.D), P_(m.P) {
  checkAndFill("linear model");
}

void LtiSimulator::checkAndFill(const std::string& what) {
  const Eigen::Index n = A_.rows(), nu = B_.cols();
  if (n == 0) throw InputError(what + ": A is empty");
  expect(A_, n, n, "A", what);
  expect(B_, n, nu, "B", what);
  if (R_.size() == 0) R_ = Eigen::MatrixXd::Zero(n, nu);
  expect(R_, n, nu, "R", what);
  if (C_.size() == 0) throw InputError(what + ": C is empty (need at least one output)");
  const Eigen::Index ny = C_.rows();
  expect(C_, ny, n, "C", what);
  if (D_.size() == 0) D_ = Eigen::MatrixXd::Zero(ny, nu);
  if (P_.size() == 0) P_ = Eigen::MatrixXd::Zero(ny, nu);
  expect(D_, ny, nu, "D", what);
  expect(P_, ny, nu, "P", what);
}

LinearModel LtiSimulator::explicitModel() const {
  LinearModel m;
  m.A = A_;
  m.B = B_;
  m.R = R_;
  m.C = C_;
  m.D = D_;
  m.P = P_;
  return m;
}

Trajectory LtiSimulator::simulate(const Eigen::Ref<const Eigen::MatrixXd>& U,
                                  const Eigen::Ref<const Eigen::VectorXd>& x0,
                                  const LtiSimulationOptions& o) const {
  if (U.rows() != nu())
    throw InputError("LTI simulation: inputs have " + std::to_string(U.rows()) +
                     " rows, expected n_u = " + std::to_string(nu()));
  if (U.cols() < 1) throw InputError("LTI simulation: no input samples");
  if (x0.size() != 0 && x0.size() != nx())
    throw InputError("LTI simulation: x0 has " + std::to_string(x0.size()) +
                     " entries, expected n_x = " + std::to_string(nx()));
  const Eigen::Index T1 = U.cols();
  Trajectory t;
  t.u = U;
  t.x.resize(nx(), T1);
  if (x0.size())
    t.x.col(0) = x0;
  else
    t.x.col(0).setZero();
  for (Eigen::Index k = 0; k + 1 < T1; ++k) {
    t.x.col(k + 1).noalias() = A_ * t.x.col(k) + B_ * U.col(k) + R_ * U.col(k + 1);
    if (o.check_finite && !t.x.col(k + 1).allFinite())
      throw NumericalError("LTI simulation: state is not finite at sample " + std::to_string(k + 1) +
                           " (unstable system or overflow)");
  }
  t.y.noalias() = C_ * t.x + D_ * U;
  if (P_.cwiseAbs().maxCoeff() > 0.0) {
    t.y.leftCols(T1 - 1).noalias() += P_ * U.rightCols(T1 - 1);
    if (o.last_input == LastInput::hold) t.y.col(T1 - 1).noalias() += P_ * U.col(T1 - 1);
  }
  return t;
}

Eigen::VectorXd LtiSimulator::steadyState(const Eigen::Ref<const Eigen::VectorXd>& u0) const {
  if (u0.size() != nu())
    throw InputError("steadyState: u0 has " + std::to_string(u0.size()) +
                     " entries, expected n_u = " + std::to_string(nu()));
  const Eigen::MatrixXd IA = Eigen::MatrixXd::Identity(nx(), nx()) - A_;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(IA);
  if (!lu.isInvertible()) throw NumericalError("steadyState: I - A is singular (A has an eigenvalue 1)");
  return lu.solve((B_ + R_) * u0);
}

}  // namespace snaprom
