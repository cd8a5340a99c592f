// Fit times at the seed's size (issue 8, SPEC §12: "a full BMD fit in milliseconds"): the plant's
// standard training set (solvers/dataset_generator.h, wing REF, 16 speeds 20…50 m/s, n_s = 500
// steps per point, impulse / adjoint / initial-state runs for the Gramians) generated in-process,
// then IOROM, BMD (Gramian factors from the dataset's runs, then the projection and regressions)
// and aDMDc fitted at one order. Every fit is repeated and the best wall time is printed with its
// phases (RomResult timings) and the per-point cost.
//
// usage: bench_fit [--order 14] [--repeat 5] [--threads N]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include "gramian/dataset_gramians.h"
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

}  // namespace

int main(int argc, char** argv) {
  int order = 14, repeat = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--order" && i + 1 < argc) {
      order = std::atoi(argv[++i]);
    } else if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      omp_set_num_threads(std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: bench_fit [--order N] [--repeat R] [--threads N]\n");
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
      "(%ld snapshot pairs), order n_z = %d, best of %d\n",
      omp_get_max_threads(), long(data.nx()), long(data.nu()), long(data.ny()), ng, ns / ng, ns, order,
      repeat);
  std::printf("  %-30s %9.2f ms  (training, impulse, adjoint and initial-state runs)\n",
              "plant generate (standard set)", 1e3 * t_gen);

  Timings ph;
  IoromOptions io;
  io.order = order;
  const double t_iorom = best(
      repeat, [&] { return fitIorom(data, io).result.timings; }, ph);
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
      repeat, [&] { return fitBmd(data, g.points, bo).result.timings; }, ph);
  print("BMD (projection + regr.)", t_bmd, ng, ph);
  print("BMD total (Gramians + fit)", t_gram + t_bmd, ng, {});

  DmdcOptions dopt;
  dopt.order = order;
  const double t_admdc = best(
      repeat, [&] { return fitAdmdc(data, dopt).result.timings; }, ph);
  print("aDMDc (16 local DMDc)", t_admdc, ng, ph);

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
