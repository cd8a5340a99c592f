// Fit times at the seed's size (issue 8, docs/design.md §12: "a full BMD fit in milliseconds"): the plant's
// standard training set (solvers/dataset_generator.h, wing REF, 16 speeds 20…50 m/s, n_s = 500
// steps per point, impulse / adjoint / initial-state runs for the Gramians) generated in-process,
// then IOROM, BMD (Gramian factors from the dataset's runs, then the projection and regressions)
// and aDMDc fitted at one order. Every fit is repeated and the best wall time is printed with its
// phases (RomResult timings) and the per-point cost.
//
// Then, in the same run (issue 14): the flop count of each exact algorithm at these shapes against the
// DGEMM rate measured here (the fits run BLAS on one thread per OpenMP thread, core/threading.h, so
// the limit is flops / (serial DGEMM rate × OpenMP threads)), and the dense NumPy references of the
// same algorithms on the same snapshot matrices (bench/fit_numpy.py, /usr/bin/python3; skipped with
// a message without NumPy), whose Markov parameters are compared with ours.
//
// usage: bench_fit [--order 14] [--repeat 5] [--threads N] [--no-python]
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "bench/npy_writer.h"
#include "core/threading.h"
#include "gramian/dataset_gramians.h"
#include "gramian/impulse_gramian.h"
#include "io/snapshot_conventions.h"
#include "linalg/exact_svd.h"
#include "linalg/randomized_svd.h"
#include "rom/admdc.h"
#include "rom/bmd.h"
#include "rom/iorom.h"
#include "solvers/dataset_generator.h"

using namespace snaprom;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Best wall time of `repeat` calls; `keep` receives the timings of the best call.
double best(int repeat, const std::function<Timings()>& run, Timings& keep) {
  double b = 1e30;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    Timings t = run();
    const double s = seconds(t0);
    if (s < b) {
      b = s;
      keep = std::move(t);
    }
  }
  return b;
}

void print(const char* name, double t, int points, const Timings& phases) {
  std::printf("  %-30s %9.2f ms  (%6.3f ms per grid point)", name, 1e3 * t, 1e3 * t / points);
  for (const auto& [phase, s] : phases) std::printf("  %s %.2f ms", phase.c_str(), 1e3 * s);
  std::printf("\n");
}

// Flops of the dense kernels (Golub & Van Loan, 4th ed.): Householder QR of m × n (m ≥ n)
// 2mn² − 2n³/3; bidiagonalization 4mn² − 4n³/3 (m ≥ n); a product of m × k and k × n 2mkn.
double qrFlops(double m, double n) {
  if (m < n) std::swap(m, n);
  return 2 * m * n * n - 2 * n * n * n / 3;
}
double bidiagFlops(double m, double n) {
  if (m < n) std::swap(m, n);
  return 4 * m * n * n - 4 * n * n * n / 3;
}
double gemmFlops(double m, double k, double n) { return 2 * m * k * n; }

// DGEMM 1500³ on one BLAS thread (the fits' setting), best of 3 [GFLOP/s].
double serialDgemmRate() {
  const SerialBlas serial;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(1500, 1500), B = Eigen::MatrixXd::Random(1500, 1500);
  Eigen::MatrixXd C(1500, 1500);
  double b = 1e30;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = Clock::now();
    C.noalias() = A * B;
    b = std::min(b, seconds(t0));
  }
  return gemmFlops(1500, 1500, 1500) / b / 1e9;
}

// Markov parameters [D, HG, HFG, HF²G] of every point stacked (basis invariant), as fit_numpy.py.
Eigen::MatrixXd markov(const LpvModel& m) {
  const auto& p0 = m.points.front();
  const Eigen::Index ny = p0.D.rows(), nu = p0.D.cols();
  Eigen::MatrixXd out(ny * static_cast<Eigen::Index>(m.points.size()), 4 * nu);
  for (std::size_t j = 0; j < m.points.size(); ++j) {
    const auto& p = m.points[j];
    Eigen::MatrixXd g = p.G;
    out.block(ny * static_cast<Eigen::Index>(j), 0, ny, nu) = p.D;
    for (int k = 1; k < 4; ++k) {
      out.block(ny * static_cast<Eigen::Index>(j), k * nu, ny, nu) = p.H * g;
      g = p.F * g;
    }
  }
  return out;
}

bool numpyAvailable() { return std::system("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") == 0; }

// Runs bench/fit_numpy.py on `dir`; returns its JSON line ("" on failure).
std::string runNumpy(const std::filesystem::path& dir, int points, int order, int rtilde, int repeat) {
  const std::filesystem::path out = dir / "numpy.json";
  std::ostringstream cmd;
  cmd << "/usr/bin/python3 " << SNAPROM_SOURCE_DIR << "/bench/fit_numpy.py " << dir.string() << " --points "
      << points << " --order " << order << " --rtilde " << rtilde << " --repeat " << repeat << " > "
      << out.string();
  if (std::system(cmd.str().c_str()) != 0) return "";
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  return line;
}

// The number after "key": in a flat JSON line (fit_numpy.py's output), NaN when absent.
double jsonNumber(const std::string& line, const std::string& key) {
  const auto at = line.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(line.c_str() + at + key.size() + 3, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  int order = 14, repeat = 5;
  bool python = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--order" && i + 1 < argc) {
      order = std::atoi(argv[++i]);
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      omp_set_num_threads(std::atoi(argv[++i]));
    } else if (a == "--no-python") {
      python = false;
    } else {
      std::fprintf(stderr, "usage: bench_fit [--order N] [--repeat R] [--threads N] [--no-python]\n");
      return 2;
    }
  }
  DatasetGeneratorOptions go;
  go.validation = false;
  go.sweeps = false;
  auto t0 = Clock::now();
  const DatasetGeneratorResult gen = generateDataset(go);
  const double t_gen = seconds(t0);
  const Dataset& ds = gen.dataset;
  const RomData data = RomData::fromDataset(ds, snapshotOptionsFromAttributes(ds));
  const int ng = static_cast<int>(data.points.size());
  long ns = 0;
  for (const auto& p : data.points) ns += static_cast<long>(p.X0.cols());
  std::printf(
      "fit bench: %d OpenMP threads; n_x = %ld, n_u = %ld, n_y = %ld, n_g = %d, n_s = %ld per point "
      "(%ld snapshot pairs), order n_z = %d, best of %d; %s\n",
      omp_get_max_threads(), long(data.nx()), long(data.nu()), long(data.ny()), ng, ns / ng, ns, order,
      repeat, threadingState().summary().c_str());
  std::printf("  %-30s %9.2f ms  (training, impulse, adjoint and initial-state runs)\n",
              "plant generate (standard set)", 1e3 * t_gen);

  Timings ph;
  IoromOptions io;
  io.order = order;
  LpvModel m_iorom, m_bmd, m_admdc;
  const double t_iorom = best(
      repeat,
      [&] {
        RomFit f = fitIorom(data, io);
        m_iorom = std::move(f.model);
        return f.result.timings;
      },
      ph);
  print("IOROM (stacked POD + regr.)", t_iorom, ng, ph);

  DatasetGramianOptions gopt;
  gopt.identified.nz_hint = order;
  DatasetGramians g;
  const double t_gram = best(
      repeat,
      [&] {
        g = gramiansForDataset(ds, data.points, gopt);
        return Timings{};
      },
      ph);
  // Per-point phases summed over the points (thread time, not wall: the points run in parallel).
  Timings gph;
  for (const auto& gp : g.points)
    for (const auto& [phase, s] : gp.timings) {
      auto it =
          std::find_if(gph.begin(), gph.end(), [&](const auto& e) { return e.first == phase + " (sum)"; });
      if (it == gph.end())
        gph.emplace_back(phase + " (sum)", s);
      else
        it->second += s;
    }
  print(("BMD Gramian factors (" + std::string(toString(g.used)) + ")").c_str(), t_gram, ng, gph);
  BmdOptions bo;
  bo.order = order;
  const double t_bmd = best(
      repeat,
      [&] {
        RomFit f = fitBmd(data, g.points, bo);
        m_bmd = std::move(f.model);
        return f.result.timings;
      },
      ph);
  print("BMD (projection + regr.)", t_bmd, ng, ph);
  print("BMD total (Gramians + fit)", t_gram + t_bmd, ng, {});

  DmdcOptions dopt;
  dopt.order = order;
  const double t_admdc = best(
      repeat,
      [&] {
        AdmdcFit f = fitAdmdc(data, dopt);
        m_admdc = std::move(f.model);
        return f.result.timings;
      },
      ph);
  print("aDMDc (16 local DMDc)", t_admdc, ng, ph);

  // Flop counts of the exact algorithms at these shapes and the limit they imply on this machine.
  const double n = static_cast<double>(data.nx()), nzd = order, nud = static_cast<double>(data.nu());
  const double nreg = nzd + 2 * nud;
  std::vector<Eigen::MatrixXd> raw_c(static_cast<std::size_t>(ng)), raw_o(static_cast<std::size_t>(ng));
  double f_iorom = qrFlops(static_cast<double>(ns), n) + bidiagFlops(n, n) + 2 * gemmFlops(nzd, n, ns);
  double f_gram = 0, f_bmd = bidiagFlops(n, nzd * ng), f_admdc = 0;
  for (int j = 0; j < ng; ++j) {
    const GridPoint& gp = ds.points[static_cast<std::size_t>(j)];
    const SnapshotSet& sj = data.points[static_cast<std::size_t>(j)];
    const Eigen::VectorXd xbar = (gp.trim && gp.trim->x.size() == sj.nx()) ? gp.trim->x : sj.trim.x;
    raw_c[static_cast<std::size_t>(j)] =
        factorFromImpulseRuns(gp.runsWithRole(RunRole::impulse), xbar, gopt.impulse).L;
    raw_o[static_cast<std::size_t>(j)] =
        factorFromImpulseRuns(gp.runsWithRole(RunRole::adjoint), Eigen::VectorXd::Zero(sj.nx()), gopt.impulse).L;
    const double np = static_cast<double>(sj.pairs());
    const double mc = static_cast<double>(raw_c[static_cast<std::size_t>(j)].cols());
    const double mo = static_cast<double>(raw_o[static_cast<std::size_t>(j)].cols());
    f_iorom += bidiagFlops(np, nreg);
    f_gram += (mc > n ? qrFlops(mc, n) : 0) + (mo > n ? qrFlops(mo, n) : 0) + gemmFlops(n, n, n) / 3 +
              bidiagFlops(n, n);
    f_bmd += gemmFlops(n, n, nzd) + qrFlops(n, nzd) + 2 * gemmFlops(nzd, n, n) + 2 * gemmFlops(nzd, n, np) +
             bidiagFlops(np, nreg);
    f_admdc += bidiagFlops(np, n + 2 * nud) + bidiagFlops(np, n) + 2 * gemmFlops(nzd, n, np) + bidiagFlops(np, nreg);
  }
  const double rate = serialDgemmRate();
  const double machine = rate * omp_get_max_threads();
  std::printf("flop limits: serial DGEMM %.1f GFLOP/s x %d OpenMP threads = %.1f GFLOP/s\n", rate,
              omp_get_max_threads(), machine);
  const auto limit = [&](const char* what, double flops, double t) {
    std::printf("  %-30s %7.2f GFLOP  limit %8.2f ms  measured %8.2f ms  = %.2f x the limit\n", what,
                flops / 1e9, 1e3 * flops / machine / 1e9, 1e3 * t, t / (flops / machine / 1e9));
  };
  limit("IOROM", f_iorom, t_iorom);
  limit("BMD Gramian factors", f_gram, t_gram);
  limit("BMD fit", f_bmd, t_bmd);
  limit("aDMDc", f_admdc, t_admdc);

  if (python && !numpyAvailable()) {
    std::printf("NumPy references skipped: /usr/bin/python3 with numpy not found\n");
    python = false;
  }
  if (python) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("snaprom_fit_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    for (int j = 0; j < ng; ++j) {
      const SnapshotSet& sj = data.points[static_cast<std::size_t>(j)];
      const std::string k = "_" + std::to_string(j) + ".npy";
      bench::writeNpy(dir / ("X0" + k), sj.X0);
      bench::writeNpy(dir / ("X1" + k), sj.X1);
      bench::writeNpy(dir / ("U0" + k), sj.U0);
      bench::writeNpy(dir / ("U1" + k), sj.U1);
      bench::writeNpy(dir / ("Y0" + k), sj.Y0);
      bench::writeNpy(dir / ("Lc" + k), raw_c[static_cast<std::size_t>(j)]);
      bench::writeNpy(dir / ("Lo" + k), raw_o[static_cast<std::size_t>(j)]);
    }
    bench::writeNpy(dir / "markov_iorom.npy", markov(m_iorom));
    bench::writeNpy(dir / "markov_bmd.npy", markov(m_bmd));
    bench::writeNpy(dir / "markov_admdc.npy", markov(m_admdc));
    const std::string j = runNumpy(dir, ng, order, order + dopt.truncation_offset, std::min(repeat, 3));
    std::filesystem::remove_all(dir);
    if (j.empty()) {
      std::printf("NumPy references failed (bench/fit_numpy.py)\n");
    } else {
      std::printf("dense NumPy references, same snapshot matrices (bench/fit_numpy.py, best of %d):\n",
                  std::min(repeat, 3));
      const auto row = [&](const char* what, double ours, const char* key, const char* diff) {
        const double theirs = jsonNumber(j, key);
        std::printf("  %-30s NumPy %9.2f ms  snaprom %9.2f ms  = %.2f x faster", what, 1e3 * theirs, 1e3 * ours,
                    theirs / ours);
        if (diff) std::printf("  (Markov parameters differ by %.1e relative)", jsonNumber(j, diff));
        std::printf("\n");
      };
      row("IOROM", t_iorom, "iorom", "iorom_markov_diff");
      row("BMD Gramian factors", t_gram, "bmd_gramians", nullptr);
      row("BMD fit", t_bmd, "bmd_fit", "bmd_markov_diff");
      row("BMD total", t_gram + t_bmd, "bmd_total", nullptr);
      row("aDMDc", t_admdc, "admdc", "admdc_markov_diff");
    }
  }

  // Where the time goes: the dense SVDs of the fits at their shapes, by the linalg kernels a fit can
  // call — Eigen BDCSVD (thin U), LAPACK gesdd (thin U, V), kLeading (every σ, the leading n_z left
  // vectors: what IOROM and BMD now call) and the randomized SVD at rank n_z.
  std::printf("SVD kernels at the fits' shapes (best of %d):\n", repeat);
  Eigen::MatrixXd X0(data.nx(), ns);
  Eigen::Index col = 0;
  for (const auto& pt : data.points) {
    X0.middleCols(col, pt.X0.cols()) = pt.X0;
    col += pt.X0.cols();
  }
  const SnapshotSet& s0 = data.points.front();
  Eigen::MatrixXd Omega(s0.nx() + 2 * s0.nu(), s0.X0.cols());
  Omega << s0.X0, s0.U0, s0.U1;
  const Eigen::MatrixXd H = g.points.front().Lc.transpose() * g.points.front().Lo;
  const std::vector<std::pair<const char*, const Eigen::MatrixXd*>> shapes = {
      {"stacked X0 (IOROM basis)", &X0},
      {"H = Lc^T Lo, one point (BMD)", &H},
      {"Omega, one point (aDMDc)", &Omega}};
  for (const auto& [what, M] : shapes) {
    ExactSvdOptions bdc;
    bdc.method = ExactSvdOptions::Method::kBdcSvd;
    bdc.compute_v = false;
    RandomizedSvdOptions ro;
    ro.rank = std::min<Eigen::Index>(order, std::min(M->rows(), M->cols()));
    const double tb = best(
        repeat, [&] { return exactSvd(*M, bdc).timings; }, ph);
    const double tg = best(
        repeat, [&] { return exactSvd(*M).timings; }, ph);
    ExactSvdOptions lead;
    lead.method = ExactSvdOptions::Method::kLeading;
    lead.vectors = std::min<Eigen::Index>(order, std::min(M->rows(), M->cols()));
    lead.compute_v = false;
    const double tl = best(
        repeat, [&] { return exactSvd(*M, lead).timings; }, ph);
    const double tr = best(
        repeat, [&] { return randomizedSvd(*M, ro).timings; }, ph);
    std::printf(
        "  %-30s %5ld x %-5ld BDCSVD %8.2f ms, gesdd %8.2f ms, leading (all sigma, %ld vectors) %7.2f ms, "
        "randomized (k = %ld) %7.2f ms\n",
        what, long(M->rows()), long(M->cols()), 1e3 * tb, 1e3 * tg, long(lead.vectors), 1e3 * tl,
        long(ro.rank), 1e3 * tr);
  }
  return 0;
}
