// Modal matching on the built-in plant's grid (issue 7): the REF wing's exact operators (n_x = 565) at
// 16 speeds 20..50 m/s, the seed-000 setting "n_x ≈ 600, 16 points".
//   bench_mor [points] [--python]
// Measures, in one process:
//  * per-point eigendecomposition: LAPACK dgeev (the default backend) vs Eigen's EigenSolver (the
//    baseline), and their agreement (well-conditioned eigenvalues, residuals ‖Av − λv‖, a Markov
//    parameter from the modal form);
//  * modalDecomposition per point (eigen-solve + left vectors + κ₁(V)) with either backend;
//  * the whole modalMatching with either backend (decompositions with OpenMP over the points, the
//    rank-one metric of eq. 23 from W_kᵀV_{k+1} and V_kᵀW_{k+1}, grouping; match_only);
//  * --python: numpy.linalg.eig on the same matrices through /usr/bin/python3 (scipy/numpy LAPACK).
// Environment: BENCH_MOR_DUMP=DIR writes the matrices A_k as DIR/A<k>.npy and stops; BENCH_MOR_KEEP=1
// keeps the temporary .npy files of --python.
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <unistd.h>

#include "core/grid.h"
#include "core/linear_model.h"
#include "mor/modal_decomposition.h"
#include "mor/modal_matching.h"
#include "mor/state_space.h"
#include "solvers/wing.h"

using namespace snaprom;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Wall and process CPU time (all threads): on a loaded shared machine the CPU time of a serial phase is
// the better estimate of its time on a quiet one.
struct Timer {
  Clock::time_point wall = Clock::now();
  std::clock_t cpu = std::clock();
};
struct Elapsed {
  double wall = 0, cpu = 0;
  void add(const Timer& t) {
    wall += since(t.wall);
    cpu += double(std::clock() - t.cpu) / CLOCKS_PER_SEC;
  }
};

// Largest relative eigen-residual ‖A v − λ v‖ / (‖A‖₁ ‖v‖).
double residual(const Eigen::MatrixXd& A, const ModalDecomposition& md) {
  const Eigen::MatrixXcd R = A.cast<std::complex<double>>() * md.V - md.V * md.lambda.asDiagonal();
  return R.colwise().norm().maxCoeff() / A.cwiseAbs().colwise().sum().maxCoeff();
}

// Largest distance from an eigenvalue of a to the nearest eigenvalue of b, relative to max(1, |λ|).
double eigenvalueDistance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double d = INFINITY;
    for (Eigen::Index j = 0; j < b.size(); ++j) d = std::min(d, std::abs(a(i) - b(j)));
    worst = std::max(worst, d / std::max(1.0, std::abs(a(i))));
  }
  return worst;
}

void writeNpy(const std::filesystem::path& p, const Eigen::MatrixXd& A) {
  // NumPy .npy v1.0, float64 little endian, Fortran order (Eigen's column-major storage).
  std::string hdr = "{'descr': '<f8', 'fortran_order': True, 'shape': (" + std::to_string(A.rows()) + ", " +
                    std::to_string(A.cols()) + "), }";
  while ((10 + hdr.size() + 1) % 64 != 0) hdr += ' ';
  hdr += '\n';
  std::ofstream f(p, std::ios::binary);
  f.write("\x93NUMPY\x01\x00", 8);
  const unsigned short len = static_cast<unsigned short>(hdr.size());
  f.write(reinterpret_cast<const char*>(&len), 2);
  f << hdr;
  f.write(reinterpret_cast<const char*>(A.data()), static_cast<std::streamsize>(A.size() * sizeof(double)));
}

}  // namespace

int main(int argc, char** argv) {
  int npts = 16;
  bool python = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--python")
      python = true;
    else
      npts = std::max(2, std::atoi(argv[i]));
  }
  std::vector<double> speeds;
  for (int k = 0; k < npts; ++k) speeds.push_back(20.0 + 30.0 * k / (npts - 1));
  auto t0 = Clock::now();
  std::vector<StateSpace> pts(speeds.size());
#pragma omp parallel for schedule(dynamic)
  for (int k = 0; k < npts; ++k) {
    const WingPlant plant(WingConfig{}, speeds[k]);  // the REF wing
    pts[k] = fromLinearModel(plant.explicitOperators(), plant.dt());
  }
  const Eigen::Index n = pts[0].nx();
  if (const char* d = std::getenv("BENCH_MOR_DUMP")) {  // write the matrices as .npy and stop
    for (int k = 0; k < npts; ++k)
      writeNpy(std::filesystem::path(d) / ("A" + std::to_string(k) + ".npy"), pts[k].A);
    return 0;
  }
  std::printf("plant operators: %d speeds, n_x = %ld, n_u = %ld, n_y = %ld, built in %.2f s\n", npts,
              static_cast<long>(n), static_cast<long>(pts[0].nu()), static_cast<long>(pts[0].ny()),
              since(t0));

  // Per point, serial: the raw solvers (values + right vectors) and modalDecomposition (adds the left
  // vectors W = V⁻ᵀ, κ₁(V) and the biorthogonality check) with either backend.
  Elapsed tEigen, tGeev, tMdL, tMdE;
  double worstLambda = 0, worstResE = 0, worstResL = 0, worstMarkov = 0, worstCond = 0;
  long wellConditioned = 0;
  for (int k = 0; k < npts; ++k) {
    const Timer te;
    Eigen::EigenSolver<Eigen::MatrixXd> es(pts[k].A, true);
    tEigen.add(te);
#ifdef EIGEN_USE_LAPACKE
    {
      Eigen::MatrixXd a = pts[k].A, vr(n, n);
      Eigen::VectorXd wr(n), wi(n);
      double dummy = 0;
      const Timer tg;
      LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'V', static_cast<lapack_int>(n), a.data(),
                    static_cast<lapack_int>(n), wr.data(), wi.data(), &dummy, 1, vr.data(),
                    static_cast<lapack_int>(n));
      tGeev.add(tg);
    }
#endif
    ModalDecompositionOptions oe, ol;
    oe.backend = EigenBackend::eigen;
    ol.backend = EigenBackend::lapack;
    const Timer tl;
    const ModalDecomposition ml = modalDecomposition(pts[k].A, ol);
    tMdL.add(tl);
    const Timer tE;
    const ModalDecomposition me = modalDecomposition(pts[k].A, oe);
    tMdE.add(tE);
    // Eigenvalues compared where they are well conditioned: κ_i = ‖v_i‖‖w_i‖ < 1e6 (the wake's
    // eigenvalues of this plant have κ up to 1e17: no solver can place them, their spread is ε^{1/m}).
    Eigen::VectorXcd good(n);
    Eigen::Index ng = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (ml.W.col(i).norm() * ml.V.col(i).norm() < 1e6) good(ng++) = ml.lambda(i);
    wellConditioned += ng;
    worstLambda = std::max(worstLambda, eigenvalueDistance(good.head(ng), me.lambda));
    worstResE = std::max(worstResE, residual(pts[k].A, me));
    worstResL = std::max(worstResL, residual(pts[k].A, ml));
    worstCond = std::max(worstCond, ml.cond_V);
    // Basis invariant: Σ_a λ_a c_a b_aᵀ = C A B, exact for a diagonalizable A with a usable V⁻¹.
    const Eigen::MatrixXcd CAB = (pts[k].C * pts[k].A * pts[k].B).cast<std::complex<double>>();
    for (const ModalDecomposition* md : {&ml, &me}) {
      const PoleResidue p = poleResidue(pts[k], *md);
      worstMarkov = std::max(worstMarkov, (p.c * p.lambda.asDiagonal() * p.b - CAB).norm() / CAB.norm());
    }
  }
  std::printf("\nper-point eigendecomposition, %d points, one after the other:\n", npts);
  auto line = [&](const char* what, const Elapsed& e) {
    std::printf("  %-44s wall %7.3f s (%.3f s per point), CPU %7.3f s (%.3f s per point)\n", what, e.wall,
                e.wall / npts, e.cpu, e.cpu / npts);
  };
  line("Eigen EigenSolver (values + right vectors):", tEigen);
  line("LAPACK dgeev (values + right vectors):", tGeev);
  std::printf("  ratio EigenSolver / dgeev: wall %.2f, CPU %.2f\n", tEigen.wall / tGeev.wall,
              tEigen.cpu / tGeev.cpu);
  line("modalDecomposition, LAPACK backend:", tMdL);
  line("modalDecomposition, Eigen backend:", tMdE);
  std::printf("  ratio Eigen backend / LAPACK backend: wall %.2f, CPU %.2f\n", tMdE.wall / tMdL.wall,
              tMdE.cpu / tMdL.cpu);
  std::printf(
      "  agreement: %ld well-conditioned eigenvalues (κ < 1e6) of %ld, max distance to Eigen's %.2e "
      "(relative); residual ‖Av − λv‖/‖A‖₁ dgeev %.2e, Eigen %.2e\n",
      wellConditioned, static_cast<long>(n) * npts, worstLambda, worstResL, worstResE);
  std::printf(
      "  eigenvector basis: max κ₁(V) = %.2e; ‖Σ λ_a c_a b_aᵀ − CAB‖/‖CAB‖ = %.2e (V⁻¹ unusable when "
      "κ₁(V) ≳ 1e16)\n",
      worstCond, worstMarkov);

  // Whole modal matching with each backend (OpenMP over the points in the decompositions).
  const Grid grid = Grid::fromValues(speeds);
  Elapsed tm[2];
  for (int b = 0; b < 2; ++b) {
    ModalMatchingOptions o;
    o.modal.backend = b == 0 ? EigenBackend::lapack : EigenBackend::eigen;
    o.band_high = 200.0;
    o.match_only = true;
    const Timer tt;
    const ModalMatchingResult r = modalMatching(pts, grid, o);
    tm[b].add(tt);
    std::printf("\nmodal matching (%s): wall %.2f s, CPU %.2f s;", b == 0 ? "dgeev" : "Eigen", tm[b].wall,
                tm[b].cpu);
    for (const auto& [name, s] : r.timings) std::printf(" %s %.2f s;", name.c_str(), s);
    std::printf("\n  %s\n", r.summary().substr(0, 400).c_str());
  }
  std::printf("ratio modal matching Eigen / dgeev: wall %.2f, CPU %.2f\n", tm[1].wall / tm[0].wall,
              tm[1].cpu / tm[0].cpu);
  {
    ModalMatchingOptions o;
    const ModalDecomposition a = modalDecomposition(pts[0].A, o.modal),
                             b = modalDecomposition(pts[1].A, o.modal);
    t0 = Clock::now();
    const Eigen::MatrixXd M = rankOneMatchingMetric(a, b);
    std::printf("rank-one metric of one step (%ld × %ld entries, two n × n complex products): %.1f ms\n",
                static_cast<long>(M.rows()), static_cast<long>(M.cols()), 1e3 * since(t0));
  }

  if (python) {
    const auto dir = std::filesystem::temp_directory_path() / ("bench_mor_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    for (int k = 0; k < npts; ++k) writeNpy(dir / ("A" + std::to_string(k) + ".npy"), pts[k].A);
    const std::string script =
        "import numpy as np, time, glob\n"
        "fs = sorted(glob.glob('" +
        dir.string() +
        "/A*.npy'))\n"
        "As = [np.load(f) for f in fs]\n"
        "t = time.perf_counter()\n"
        "for A in As: np.linalg.eig(A)\n"
        "print('%.3f' % (time.perf_counter() - t))\n";
    std::ofstream(dir / "eig.py") << script;
    t0 = Clock::now();
    const std::string cmd = "/usr/bin/python3 " + (dir / "eig.py").string() + " > " + (dir / "out").string();
    if (std::system(cmd.c_str()) == 0) {
      std::ifstream f(dir / "out");
      double tp = 0;
      f >> tp;
      std::printf(
          "\nnumpy.linalg.eig (LAPACK dgeev via NumPy) on the same %d matrices: %.3f s; ratio "
          "numpy / dgeev %.2f, numpy / EigenSolver %.2f\n",
          npts, tp, tp / tGeev.wall, tp / tEigen.wall);
    } else {
      std::printf("\n/usr/bin/python3 with numpy not available\n");
    }
    if (!std::getenv("BENCH_MOR_KEEP"))
      std::filesystem::remove_all(dir);
    else
      std::printf("matrices kept in %s\n", dir.c_str());
  }
  return 0;
}
