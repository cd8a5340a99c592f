// Distributed fits (issue 15): `snaprom fit` in memory (the baseline) and under `mpirun -np 1, 2, 4`
// (oversubscribed on this machine's cores) on a synthetic data set written in-process, wall times as
// ratios to the baseline of the same run, and the cost model of rom/distributed_fit.h per rank
// (flops, bytes read, doubles exchanged, collectives) next to the measured figures.
//   build/bench/bench_mpi [--nx 10000] [--points 4] [--samples 400] [--order 10]
// The data: an order-24 stable LTI system per point lifted into n_x states by a random Gaussian map,
// (A = 0.85 I + a small perturbation), plus 1e-6 noise so that X0 has full numerical rank; 2 impulse and 2
// adjoint runs of 120 samples.
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/dataset.h"
#include "io/dataset_file.h"
#include "linalg/gaussian_sketch.h"

using namespace snaprom;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void writeData(const std::string& path, Eigen::Index nx, int points, Eigen::Index samples) {
  constexpr Eigen::Index kN = 24, kNu = 2, kNy = 2, kGramian = 120;
  std::uint64_t seed = 1515;
  auto randn = [&](Eigen::Index r, Eigen::Index c) { return gaussianMatrix(r, c, seed++); };
  const Eigen::MatrixXd T = randn(nx, kN) / std::sqrt(static_cast<double>(kN));
  Dataset d;
  d.dt = 0.01;
  d.parameter_names = {"V"};
  for (int j = 0; j < points; ++j) {
    const Eigen::MatrixXd A =
        0.85 * Eigen::MatrixXd::Identity(kN, kN) + 0.005 * randn(kN, kN).cwiseMax(-1.0).cwiseMin(1.0);
    const Eigen::MatrixXd B = randn(kN, kNu), R = 0.3 * randn(kN, kNu), C = randn(kNy, kN),
                          D = randn(kNy, kNu), P = 0.3 * randn(kNy, kNu);
    GridPoint p;
    p.id = "P" + std::to_string(j);
    p.rho = Eigen::VectorXd::Constant(1, 20.0 + 10.0 * j);
    p.trim = Trim{Eigen::VectorXd::Zero(nx), Eigen::VectorXd::Zero(kNu), Eigen::VectorXd::Zero(kNy)};
    const Eigen::MatrixXd u = randn(kNu, samples + 1);
    Trajectory t;
    t.name = "train";
    t.u = u.leftCols(samples);
    t.y.resize(kNy, samples);
    Eigen::MatrixXd Xi(kN, samples);
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(kN);
    for (Eigen::Index k = 0; k < samples; ++k) {
      Xi.col(k) = xi;
      t.y.col(k) = C * xi + D * u.col(k) + P * u.col(k + 1);
      xi = A * xi + B * u.col(k) + R * u.col(k + 1);
    }
    t.x = T * Xi + 1e-6 * randn(nx, samples);
    p.runs.push_back(std::move(t));
    for (int i = 0; i < kNu; ++i) {
      Trajectory imp;
      imp.name = "impulse_" + std::to_string(i);
      imp.role = RunRole::impulse;
      imp.channel = i;
      imp.amplitude = 1.0;
      imp.u = Eigen::MatrixXd::Zero(kNu, kGramian);
      imp.u(i, 0) = 1.0;
      imp.y = Eigen::MatrixXd::Zero(kNy, kGramian);
      Eigen::MatrixXd Z(kN, kGramian);
      Eigen::VectorXd z = R.col(i);
      for (Eigen::Index k = 0; k < kGramian; ++k) {
        Z.col(k) = z;
        z = A * z + (k == 0 ? Eigen::VectorXd(B.col(i)) : Eigen::VectorXd::Zero(kN));
      }
      imp.x = T * Z;
      p.runs.push_back(std::move(imp));
    }
    for (int i = 0; i < kNy; ++i) {
      Trajectory adj;
      adj.name = "adjoint_" + std::to_string(i);
      adj.role = RunRole::adjoint;
      adj.channel = i;
      adj.amplitude = 1.0;
      adj.u = Eigen::MatrixXd::Zero(kNu, kGramian);
      adj.y = Eigen::MatrixXd::Zero(kNy, kGramian);
      Eigen::MatrixXd Z(kN, kGramian);
      Eigen::VectorXd z = C.row(i).transpose();
      for (Eigen::Index k = 0; k < kGramian; ++k) {
        Z.col(k) = z;
        z = A.transpose() * z;
      }
      adj.x = T * Z;
      p.runs.push_back(std::move(adj));
    }
    d.points.push_back(std::move(p));
  }
  writeDataset(d, path);
}

// Wall time of one command (best of `repeat`); its stdout in *out.
double timed(const std::string& cmd, int repeat, std::string* out) {
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const std::string file = "/tmp/bench_mpi_out." + std::to_string(getpid());
    const double t0 = now();
    const int rc = std::system((cmd + " >'" + file + "' 2>/dev/null </dev/null").c_str());
    const double t = now() - t0;
    if (rc != 0) {
      std::fprintf(stderr, "bench_mpi: failed (%d): %s\n", rc, cmd.c_str());
      std::exit(1);
    }
    best = std::min(best, t);
    std::ifstream in(file);
    *out = std::string(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(file);
  }
  return best;
}

// Cost model per rank (rom/distributed_fit.h; bench/README.md): n = n_x / P local rows, N columns of
// the stacked X0 (n_g points × (n_s − 1) pairs), k = n_z.
struct Cost {
  double local_flops, root_flops, read_bytes, doubles, collectives;
};
Cost ioromCost(double nx, double N, double ng, double P, double k, double ns) {
  const double n = nx / P, m = std::min(n, N), M = P * m;
  Cost c;
  // Local Householder QR (2nN² − 2N³/3 when n ≥ N), Q_loc applied to the N × k block (4nNk),
  // projections Uᵀ[X0 X1 x̄] (2kn(2N + n_g)), reshaping copies not counted.
  c.local_flops = (n >= N ? 2 * n * N * N - 2 * N * N * N / 3 : 2 * N * n * n - 2 * n * n * n / 3) +
                  4 * n * m * k + 2 * k * n * (2 * N + ng);
  // Rank 0: QR of the stacked R factors (M × N), SVD of the N × N factor (≈ 8N³/3 bidiagonalization and
  // σ's + leading vectors), Q2 Ũ (2MNk).
  const double m2 = std::min(M, N);
  c.root_flops = 2 * M * N * N - 2 * N * N * N / 3 + 8 * m2 * m2 * m2 / 3 + 2 * M * m2 * k;
  c.read_bytes = 8 * n * ng * ns;  // this rank's rows of every training run
  // Gather of R (m N), broadcast of Q2 Ũ (M k) and σ (N), reduction of the projections
  // (k (2N + n_g)), gathers of V (n k) and x̄ (n n_g).
  c.doubles = m * N + M * k + N + k * (2 * N + ng) + n * k + n * ng;
  // allgather of the row counts, gather R, agree, 2 broadcasts, 1 reduction, 2 gathers.
  c.collectives = 8;
  return c;
}

// BMD with run Gramians: m_c = m_o = 2 · 120 columns per point; per point the local H (2n m_c m_o),
// the TSQR-SVD of L_c Ũ (n × k), then of Q̄ (n × k n_g), L_oᵀV, W = L_o K and Wᵀ[X0 X1 x̄ V].
Cost bmdCost(double nx, double ng, double P, double k, double ns, double mc, double mo) {
  const double n = nx / P, c2 = k * ng;
  auto tsqr = [&](double cols, double* flops, double* dbl) {
    const double m = std::min(n, cols), M = P * m;
    *flops += 2 * n * cols * cols + 4 * n * m * std::min(k, cols);
    *dbl += m * cols + M * std::min(k, cols) + std::min(M, cols);
  };
  Cost c{0, 0, 8 * n * ng * (ns + 2 * 120.0 + 2 * 120.0), 0, 0};
  for (int j = 0; j < static_cast<int>(ng); ++j) {
    c.local_flops += 2 * n * mc * mo + 2 * n * mo * k * 2 + 2 * k * n * (2 * (ns - 1) + 1 + k);
    tsqr(k, &c.local_flops, &c.doubles);
    c.doubles += mc * mo + mo * k + k * (2 * (ns - 1) + 1 + k) + n * k;  // H, L_oᵀV, projections, W
  }
  tsqr(c2, &c.local_flops, &c.doubles);
  c.doubles += n * ng + n * k;  // gathers of x̄ and V
  c.collectives = 0;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  Eigen::Index nx = 10000, samples = 400;
  int points = 4, order = 10, repeat = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--nx") nx = std::atol(argv[i + 1]);
    if (a == "--points") points = std::atoi(argv[i + 1]);
    if (a == "--samples") samples = std::atol(argv[i + 1]);
    if (a == "--order") order = std::atoi(argv[i + 1]);
    if (a == "--repeat") repeat = std::atoi(argv[i + 1]);
  }
  const std::string cli = SNAPROM_CLI, mpi = SNAPROM_MPIEXEC;
  const auto dir = std::filesystem::temp_directory_path() / ("bench_mpi_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "data.h5").string();
  double t0 = now();
  writeData(data, nx, points, samples);
  std::printf(
      "data: n_x = %ld, n_g = %d, n_s = %ld training samples, 2 impulse + 2 adjoint runs of 120 per point "
      "(written in %.1f s)\n",
      static_cast<long>(nx), points, static_cast<long>(samples), now() - t0);
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  std::printf("cores online: %ld (ranks beyond that are oversubscribed); best of %d runs each\n", cores,
              repeat);
  const std::string run_as = geteuid() == 0 ? " --allow-run-as-root" : "";
  const double N = static_cast<double>(points) * static_cast<double>(samples - 1);
  for (const char* method : {"iorom", "bmd"}) {
    const std::string args = std::string(" --json -q fit --method ") + method +
                             (std::string(method) == "bmd" ? " --gramian runs" : "") + " --order " +
                             std::to_string(order) + " '" + data + "' -o '" + (dir / "m.h5").string() + "'";
    std::string out;
    const double base = timed("'" + cli + "'" + args, repeat, &out);
    std::printf("\n%s: in-memory fit (baseline) %.2f s wall\n", method, base);
    std::printf("  %-6s %-9s %-10s %-14s %-14s %-12s %-16s %-16s\n", "ranks", "wall [s]", "/baseline",
                "rank-0 coll.", "rank-0 doubles", "model dbl.", "model flops/rank", "model flops r0");
    for (int P : {1, 2, 4}) {
      const double t = timed(
          "'" + mpi + "' --oversubscribe" + run_as + " -np " + std::to_string(P) + " '" + cli + "'" + args,
          repeat, &out);
      const auto j = nlohmann::json::parse(out);
      const bool io = std::string(method) == "iorom";
      const Cost c = io ? ioromCost(static_cast<double>(nx), N, points, P, order, samples)
                        : bmdCost(static_cast<double>(nx), points, P, order, samples, 240, 240);
      std::printf("  %-6d %-9.2f %-10.3f %-14ld %-14.0f %-12.0f %-16.3g %-16.3g\n", P, t, t / base,
                  j["memory"]["rank0_collectives"].get<long>(),
                  j["memory"]["rank0_reduced_doubles"].get<double>(), c.doubles, c.local_flops, c.root_flops);
    }
  }
  std::filesystem::remove_all(dir);
  return 0;
}
