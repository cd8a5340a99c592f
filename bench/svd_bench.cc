// Randomized vs exact thin SVD on snapshot-like matrices (issue 8): m × n = 20000 × 2000 and
// 20000 × 500 with a decaying spectrum, rank k = 20, oversampling p = 10, q = 2 power iterations.
// Prints, measured in the same run: wall times and the speed ratios of the randomized SVD against
// LAPACK gesdd, Eigen BDCSVD, scikit-learn's randomized_svd (normalizer "QR" = the same algorithm,
// and sklearn's default "auto") and NumPy's svd (bench/svd_baseline.py through /usr/bin/python3,
// skipped with a message when it or sklearn is missing); the error ratio ‖A − UΣVᵀ‖₂ / σ_{k+1} of
// each; and the achieved GFLOP/s and GB/s of the randomized SVD's products against a DGEMM, the
// AVX-512 FMA peak and a STREAM-triad measurement in the same process. Variants in the same run:
// Householder orthonormalisation, BLAS products with fused steps, and the previous default
// (per-product orthonormalisation, BLAS products), and the opt-in float32 range finder.
//
// usage: bench_svd [--sizes 20000x2000,20000x500] [--no-python] [--no-exact] [--no-bdcsvd]
//                  [--repeat 5] [--tmp DIR]
#include <omp.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <Eigen/Dense>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench/npy_writer.h"
#include "linalg/exact_svd.h"
#include "linalg/gaussian_sketch.h"
#include "linalg/randomized_svd.h"
#include "linalg/skinny_products.h"

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Snapshot-like test matrix A = G₁ diag(s) G₂ᵀ / √(m n): Gaussian factors (nearly orthogonal
// columns), s_j = 1/(1 + (j/10)²) + 1e-4 (fast algebraic decay, then a noise floor as in
// simulation snapshots). The exact singular values come from the exact SVD below.
MatrixXd snapshotLike(Index m, Index n) {
  const MatrixXd G1 = snaprom::gaussianMatrix(m, n, 1) / std::sqrt(double(m));
  MatrixXd G2 = snaprom::gaussianMatrix(n, n, 2) / std::sqrt(double(n));
  for (Index j = 0; j < n; ++j) G2.col(j) *= 1.0 / (1.0 + (j / 10.0) * (j / 10.0)) + 1e-4;
  return G1 * G2.transpose();
}

// ‖A − U diag(S) Vᵀ‖₂ exactly: λ_max(EᵀE)^{1/2} with EᵀE by a symmetric rank-k update (dsyrk).
double residualNorm(const MatrixXd& A, const MatrixXd& U, const VectorXd& S, const MatrixXd& V) {
  MatrixXd E = A;
  E.noalias() -= U * S.asDiagonal() * V.transpose();
  MatrixXd G = MatrixXd::Zero(E.cols(), E.cols());
  G.selfadjointView<Eigen::Lower>().rankUpdate(E.transpose());
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

// DGEMM 2000³ through the same Eigen → OpenBLAS path as the library, best of 5 after a warm-up.
double dgemmGflops() {
  const Index s = 2000;
  const MatrixXd A = snaprom::gaussianMatrix(s, s, 7), B = snaprom::gaussianMatrix(s, s, 8);
  MatrixXd C(s, s);
  C.noalias() = A * B;
  double best = 1e30;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = Clock::now();
    C.noalias() = A * B;
    best = std::min(best, seconds(t0));
  }
  return 2.0 * double(s) * s * s / best / 1e9;
}

#if defined(__x86_64__) && defined(__GNUC__)
// Peak of the FMA units: 16 independent chains of 512-bit FMAs per thread (no memory traffic),
// all OpenMP threads, best of 5. The roof of the AVX-512 kernel (linalg/skinny_products.h).
__attribute__((target("avx512f"))) double fmaChains(long iters) {
  __m512d acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = _mm512_set1_pd(1e-3 * i);
  const __m512d b = _mm512_set1_pd(0.999999), c = _mm512_set1_pd(1e-9);
  for (long t = 0; t < iters; ++t) {
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) acc[i] = _mm512_fmadd_pd(acc[i], b, c);
  }
  for (int i = 1; i < 16; ++i) acc[0] = _mm512_add_pd(acc[0], acc[i]);
  double lanes[8];
  _mm512_storeu_pd(lanes, acc[0]);
  return lanes[0] + lanes[7];
}

double fmaPeakGflops() {
  if (!__builtin_cpu_supports("avx512f")) return 0.0;
  const long iters = 20'000'000;
  double best = 1e30, sink = 0;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = Clock::now();
#pragma omp parallel reduction(+ : sink)
    sink += fmaChains(iters);
    best = std::min(best, seconds(t0));
  }
  if (sink == 42.0) std::printf(" ");
  return 16.0 * 16.0 * double(iters) * omp_get_max_threads() / best / 1e9;
}
#else
double fmaPeakGflops() {
  return 0.0;
}
#endif

// STREAM triad a = b + 3 c over 3 × 80 MB (OpenMP), best of 10, counting 24 bytes per element.
double triadGBs() {
  const std::size_t n = 10'000'000;
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  double best = 1e30;
  for (int r = 0; r < 11; ++r) {
    const auto t0 = Clock::now();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    if (r > 0) best = std::min(best, seconds(t0));
  }
  if (a[n / 2] != 7.0) std::printf("triad check failed\n");
  return 24.0 * double(n) / best / 1e9;
}

bool pythonAvailable() {
  return std::system("/usr/bin/python3 -c 'import numpy, sklearn' > /dev/null 2>&1") == 0;
}

std::map<std::string, double> runPython(const std::filesystem::path& npy, Index k, Index p, int q,
                                        double sigma_k1, int repeat) {
  const std::string script = std::string(SNAPROM_SOURCE_DIR) + "/bench/svd_baseline.py";
  const std::string out = npy.string() + ".txt";
  std::ostringstream cmd;
  cmd << "/usr/bin/python3 " << script << " " << npy.string() << " --rank " << k << " --oversampling " << p
      << " --power-iterations " << q << " --sigma-k1 " << sigma_k1 << " --repeat " << repeat << " > " << out;
  std::map<std::string, double> r;
  if (std::system(cmd.str().c_str()) != 0) {
    std::printf("  python baseline failed: %s\n", cmd.str().c_str());
    return r;
  }
  std::ifstream in(out);
  for (std::string key; in >> key;) {
    double v;
    if (in >> v) r[key] = v;
  }
  return r;
}

struct Timed {
  snaprom::SvdResult svd;
  double seconds = 1e30;
};

Timed bestRandomized(const MatrixXd& A, const snaprom::RandomizedSvdOptions& o, int repeat) {
  Timed best;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    snaprom::SvdResult run = snaprom::randomizedSvd(A, o);
    const double t = seconds(t0);
    if (t < best.seconds) best = {std::move(run), t};
  }
  return best;
}

double phase(const snaprom::SvdResult& r, const std::string& name) {
  double t = 0;
  for (const auto& [n, s] : r.timings)
    if (n == name) t += s;
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::pair<Index, Index>> sizes = {{20000, 2000}, {20000, 500}};
  bool python = true, exact = true, bdcsvd = true;
  int repeat = 5;
  std::filesystem::path tmp = std::filesystem::temp_directory_path();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--python") {
      python = true;
    } else if (a == "--no-python") {
      python = false;
    } else if (a == "--no-exact") {
      exact = false;
    } else if (a == "--no-bdcsvd") {
      bdcsvd = false;
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--tmp" && i + 1 < argc) {
      tmp = argv[++i];
    } else if (a == "--sizes" && i + 1 < argc) {
      sizes.clear();
      std::stringstream ss(argv[++i]);
      for (std::string item; std::getline(ss, item, ',');) {
        long m = 0, n = 0;
        if (std::sscanf(item.c_str(), "%ldx%ld", &m, &n) == 2) sizes.emplace_back(m, n);
      }
    } else {
      std::fprintf(stderr,
                   "usage: bench_svd [--sizes MxN,...] [--no-python] [--no-exact] [--no-bdcsvd] [--repeat R] "
                   "[--tmp DIR]\n");
      return 2;
    }
  }
  if (python && !pythonAvailable()) {
    std::printf("python baselines skipped: /usr/bin/python3 with numpy and scikit-learn not found\n");
    python = false;
  }
  const Index k = 20, p = 10;
  const int q = 2;
  std::printf("machine: %d OpenMP threads; BLAS: %s\n", omp_get_max_threads(),
              snaprom::lapackAvailable() ? "OpenBLAS + LAPACKE" : "Eigen kernels");
  const double gflops = dgemmGflops(), gbs = triadGBs(), peak = fmaPeakGflops();
  std::printf(
      "roofline: DGEMM 2000^3 %.1f GFLOP/s, STREAM triad %.1f GB/s, AVX-512 FMA peak %.1f GFLOP/s; "
      "skinny kernel %s\n",
      gflops, gbs, peak, snaprom::skinnyProductsAvailable() ? "on" : "off (BLAS products)");

  for (const auto& [m, n] : sizes) {
    std::printf("\n== %ld x %ld, rank %ld, p = %ld, q = %d\n", long(m), long(n), long(k), long(p), q);
    auto t0 = Clock::now();
    const MatrixXd A = snapshotLike(m, n);
    std::printf("  generate: %.2f s\n", seconds(t0));

    snaprom::RandomizedSvdOptions o;
    o.rank = k;
    o.oversampling = p;
    o.power_iterations = q;
    // The randomized runs are measured before and after the Python baselines (min of both), so that
    // a change of the machine's load in between does not bias the ratios.
    Timed rnd = bestRandomized(A, o, repeat);
    o.orthonormalisation = snaprom::RandomizedSvdOptions::Orthonormalisation::kHouseholder;
    const Timed hh = bestRandomized(A, o, repeat);
    o.orthonormalisation = snaprom::RandomizedSvdOptions::Orthonormalisation::kCholeskyQr2;
    o.native_kernel = false;  // fused steps, OpenBLAS products
    const Timed blas = bestRandomized(A, o, repeat);
    o.fused_power_steps = false;  // per-product orthonormalisation, OpenBLAS products (before 0e23a37)
    const Timed old = bestRandomized(A, o, repeat);
    o.native_kernel = true;
    o.fused_power_steps = true;
    o.single_precision_iterations = true;
    Timed mixed = bestRandomized(A, o, repeat);
    std::map<std::string, double> py;
    if (python) {
      const std::filesystem::path npy =
          tmp / ("snaprom_svd_bench_" + std::to_string(m) + "x" + std::to_string(n) + ".npy");
      snaprom::bench::writeNpy(npy, A);
      py = runPython(npy, k, p, q, 1.0, repeat);  // absolute errors; divided by σ_{k+1} below
      std::filesystem::remove(npy);
      std::filesystem::remove(npy.string() + ".txt");
      Timed again = bestRandomized(A, o, repeat);
      if (again.seconds < mixed.seconds) mixed = std::move(again);
      o.single_precision_iterations = false;
      again = bestRandomized(A, o, repeat);
      if (again.seconds < rnd.seconds) rnd = std::move(again);
    }
    const snaprom::SvdResult& rs = rnd.svd;
    const double t_rand = rnd.seconds;

    const Index l = rs.sketch_size;
    const double t_prod = phase(rs, "products");
    // Products: 2q + 2 of 2mnl flops; the kernel reads A from memory once per pair (q + 1 passes).
    const double reads = snaprom::skinnyProductsAvailable() ? double(rs.passes) / 2 : double(rs.passes);
    const double bytes = reads * double(m) * double(n) * 8.0;
    const double flops = double(rs.passes) * 2.0 * double(m) * double(n) * double(l);
    std::printf("  randomized (CholeskyQR2): %.3f s (best of 2 x %d), %ld passes, l = %ld; phases:", t_rand,
                repeat, rs.passes, long(l));
    for (const auto& [name, t] : rs.timings) std::printf(" %s %.3f s", name.c_str(), t);
    std::printf("\n  randomized (Householder): %.3f s (orthonormalise %.3f s) -> CholeskyQR2 %.2fx faster\n",
                hh.seconds, phase(hh.svd, "orthonormalise"), hh.seconds / t_rand);
    std::printf(
        "  randomized, fused steps, BLAS products: %.3f s (products %.3f s); per-product orth., BLAS "
        "(the previous default): %.3f s (products %.3f s) -> %.2fx / %.2fx faster\n",
        blas.seconds, phase(blas.svd, "products"), old.seconds, phase(old.svd, "products"),
        blas.seconds / t_rand, old.seconds / t_rand);
    for (const auto& w : rs.warnings) std::printf("  [warning %s]", w.code.c_str());
    std::printf("  randomized (float32 range finder): %.3f s, %ld passes; phases:", mixed.seconds,
                mixed.svd.passes);
    for (const auto& [name, t] : mixed.svd.timings) std::printf(" %s %.3f s", name.c_str(), t);
    for (const auto& w : mixed.svd.warnings) std::printf(" [warning %s]", w.code.c_str());
    std::printf("\n");
    std::printf(
        "  ROOFLINE products: %.1f GFLOP/s = %.0f%% of DGEMM = %.0f%% of FMA peak, %.1f GB/s = %.0f%% of "
        "triad "
        "(%.1f flop/byte read: compute-bound); whole fit %.1f GFLOP/s = %.0f%% of DGEMM = %.0f%% of FMA "
        "peak\n",
        flops / t_prod / 1e9, 100.0 * flops / t_prod / 1e9 / gflops, 100.0 * flops / t_prod / 1e9 / peak,
        bytes / t_prod / 1e9, 100.0 * bytes / t_prod / 1e9 / gbs, flops / bytes, flops / t_rand / 1e9,
        100.0 * flops / t_rand / 1e9 / gflops, 100.0 * flops / t_rand / 1e9 / peak);

    VectorXd s_exact;
    double t_exact = 0, err_exact = 0;
    if (exact) {
      t0 = Clock::now();
      const snaprom::SvdResult re = snaprom::exactSvd(A);
      t_exact = seconds(t0);
      s_exact = re.S;
      err_exact = residualNorm(A, re.U.leftCols(k), re.S.head(k), re.V.leftCols(k));
      std::printf("  exact (%s): %.3f s\n", re.method.c_str(), t_exact);
    } else {
      s_exact = snaprom::exactSvd(A, {snaprom::ExactSvdOptions::Method::kAuto, 0, false, false}).S;
    }
    double t_bdc = 0, err_bdc = 0;
    if (exact && bdcsvd) {
      snaprom::ExactSvdOptions eo;
      eo.method = snaprom::ExactSvdOptions::Method::kBdcSvd;
      t0 = Clock::now();
      const snaprom::SvdResult rb = snaprom::exactSvd(A, eo);
      t_bdc = seconds(t0);
      err_bdc = residualNorm(A, rb.U.leftCols(k), rb.S.head(k), rb.V.leftCols(k));
      std::printf("  exact (bdcsvd): %.3f s\n", t_bdc);
    }
    const double sk1 = s_exact(k);
    const double err_rand = residualNorm(A, rs.U, rs.S, rs.V);
    const double err_mixed = residualNorm(A, mixed.svd.U, mixed.svd.S, mixed.svd.V);
    const double err_old = residualNorm(A, old.svd.U, old.svd.S, old.svd.V);
    std::printf("  sigma_k = %.6e, sigma_{k+1} = %.6e\n", s_exact(k - 1), sk1);
    std::printf(
        "  error ratio ||A - U S V^T||_2 / sigma_{k+1}: randomized %.6f, previous default %.6f, float32 "
        "range %.6f",
        err_rand / sk1, err_old / sk1, err_mixed / sk1);
    if (exact) std::printf(", gesdd %.6f", err_exact / sk1);
    if (exact && bdcsvd) std::printf(", bdcsvd %.6f", err_bdc / sk1);
    std::printf("\n  max relative error of the %ld singular values: %.2e\n", long(k),
                ((rs.S - s_exact.head(k)).array() / s_exact.head(k).array()).abs().maxCoeff());
    // Ratios against the default (double) run, and [against the float32-range run].
    auto ratio = [&](const char* what, double t) {
      std::printf("  RATIO %s / randomized: %.2fx [float32 range: %.2fx]\n", what, t / t_rand,
                  t / mixed.seconds);
    };
    if (exact) ratio("gesdd", t_exact);
    if (exact && bdcsvd) ratio("bdcsvd", t_bdc);

    if (python) {
      for (const char* norm : {"QR", "auto"}) {
        const std::string key = std::string("sklearn_") + norm;
        if (!py.count(key + "_time")) continue;
        std::printf("  sklearn randomized_svd (normalizer %s): %.3f s, error ratio %.6f\n", norm,
                    py.at(key + "_time"), py.at(key + "_error_ratio") / sk1);
        ratio(("sklearn(" + std::string(norm) + ")").c_str(), py.at(key + "_time"));
        std::printf("  (sklearn(%s) / our products alone = %.2fx)\n", norm, py.at(key + "_time") / t_prod);
      }
      if (py.count("numpy_time")) {
        std::printf("  numpy svd: %.3f s, error ratio %.6f\n", py.at("numpy_time"),
                    py.at("numpy_error_ratio") / sk1);
        ratio("numpy svd", py.at("numpy_time"));
        if (exact) std::printf("  gesdd / numpy svd: %.2f\n", t_exact / py.at("numpy_time"));
      }
    }
  }
  return 0;
}
