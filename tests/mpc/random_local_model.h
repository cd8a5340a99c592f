// Random local models for the MPC tests: standard-normal entries from the caller's seeded engine, F
// scaled to a given spectral radius so every frozen model is stable.
#pragma once

#include <Eigen/Dense>
#include <random>

#include "lpv/local_model.h"

namespace snaprom::test {

// Matrices of N(0, 1) entries drawn column-major from one engine and one distribution.
class GaussianMatrices {
 public:
  explicit GaussianMatrices(std::mt19937_64& rng) : rng_(rng) {}
  Eigen::MatrixXd operator()(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = g_(rng_);
    return m;
  }

 private:
  std::mt19937_64& rng_;
  std::normal_distribution<double> g_;
};

// F (spectral radius rho), G, L, H, D, P drawn in that order; the trim offsets are left to the caller.
inline LocalModel randomDynamics(GaussianMatrices& rnd, Eigen::Index nz, Eigen::Index nu, Eigen::Index ny,
                                 double rho) {
  LocalModel p;
  const Eigen::MatrixXd F = rnd(nz, nz);
  p.F = F * (rho / F.eigenvalues().cwiseAbs().maxCoeff());
  p.G = rnd(nz, nu);
  p.L = rnd(nz, nu);
  p.H = rnd(ny, nz);
  p.D = rnd(ny, nu);
  p.P = rnd(ny, nu);
  return p;
}

}  // namespace snaprom::test
