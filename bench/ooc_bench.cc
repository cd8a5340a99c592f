// The full out-of-core pipeline (issue 8, SPEC §12) on the A3D wing plant's n_x ≈ 1e5 stress
// configuration (PLANT.md §6: 32 × 4 bound panels, M_w = 1560 wake rows, 6 modes): generate a
// 16-speed training set point by point into an HDF5 dataset, then fit IOROM and BMD (identified
// Gramians, r_g = 40) out of core under a memory limit. Each phase runs in its own child process,
// so the peak RSS printed (wait4 ru_maxrss) is that phase's alone.
// Usage: bench_ooc [--samples N] [--points G] [--memory-limit 1G] [--dataset FILE] [--keep]
//        [--fit-only] [--iorom-order K] [--bmd-order K]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>

#include "io/dataset_reader.h"
#include "io/h5.h"
#include "io/memory_usage.h"
#include "linalg/gaussian_sketch.h"
#include "rom/out_of_core.h"
#include "solvers/wing.h"

using namespace snaprom;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Runs `f` in a child process; returns its peak RSS (bytes) and prints wall time.
std::size_t inChild(const char* what, const std::function<int()>& f) {
  std::fflush(stdout);
  const double t0 = now();
  const pid_t pid = fork();
  if (pid == 0) {
    int rc = 1;
    try {
      rc = f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", what, e.what());
    }
    std::fflush(stdout);
    _exit(rc);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  const std::size_t peak = static_cast<std::size_t>(ru.ru_maxrss) * 1024;
  std::printf("%-10s %8.1f s wall, peak RSS %s%s\n", what, now() - t0, formatBytes(peak).c_str(),
              WIFEXITED(status) && WEXITSTATUS(status) == 0 ? "" : "  ** FAILED **");
  return peak;
}

WingConfig stressConfig() {
  WingConfig c;
  c.span_panels = 32;
  c.chord_panels = 4;
  c.wake_rows = 1560;
  c.modes = 6;
  return c;
}

// Training inputs: Gaussian at the amplitudes of PLANT.md §2.6 (α 1°, rates 0.2, morphing 2°).
Eigen::MatrixXd inputs(Eigen::Index n, std::uint64_t seed) {
  const Eigen::VectorXd amp = (Eigen::VectorXd(6) << 0.0175, 0.2, 0.2, 0.2, 0.035, 0.035).finished();
  return amp.asDiagonal() * gaussianMatrix(6, n, seed);
}

// One point at a time: only one trajectory (8 n_x (T+1) bytes) is in memory.
int generate(const std::string& path, int points, int samples) {
  const WingConfig cfg = stressConfig();
  const h5::File f = h5::File::create(path);
  const h5::Group root = f.root();
  root.setAttribute("format", "snaprom-dataset");
  root.setAttribute("version", 1);
  root.setAttribute("dt", cfg.dt);
  root.setAttribute("parameter_names", std::vector<std::string>{"V"});
  const h5::Group pts = root.createGroup("points");
  double t_plant = 0, t_write = 0;
  for (int j = 0; j < points; ++j) {
    const double V = points > 1 ? 20.0 + 30.0 * j / (points - 1) : 35.0;
    double t0 = now();
    const WingPlant w(cfg, V);
    const Trajectory tr = w.simulate(inputs(samples + 1, 100 + j));
    t_plant += now() - t0;
    t0 = now();
    char id[16];
    std::snprintf(id, sizeof id, "P%03d", j);
    const h5::Group g = pts.createGroup(id);
    g.setAttribute("rho", std::vector<double>{V});
    const h5::Group t = g.createGroup("trim");
    t.writeVector("x", Eigen::VectorXd::Zero(w.nx()));
    t.writeVector("u", Eigen::VectorXd::Zero(w.nu()));
    t.writeVector("y", Eigen::VectorXd::Zero(w.ny()));
    const h5::Group r = g.createGroup("runs").createGroup("train");
    r.setAttribute("role", "training");
    h5::WriteMatrixOptions mo;
    mo.chunk_rows = 16;
    r.writeMatrix("x", tr.x, h5::Layout::time_major, mo);
    r.writeMatrix("u", tr.u, h5::Layout::time_major);
    r.writeMatrix("y", tr.y, h5::Layout::time_major);
    t_write += now() - t0;
    if (j == 0)
      std::printf("           n_x = %ld, %d samples per point, %.0f MB of states per point\n",
                  static_cast<long>(w.nx()), samples + 1, 8e-6 * static_cast<double>(tr.x.size()));
  }
  std::printf("           plant (assembly + steps) %.1f s, HDF5 writes %.1f s\n", t_plant, t_write);
  return 0;
}

void printReport(const RomSweep& s, const OutOfCoreReport& rep) {
  std::printf("           %s\n", rep.summary().c_str());
  for (const auto& t : s.timings) std::printf("           %-20s %.2f s\n", t.first.c_str(), t.second);
  for (const auto& f : s.fits) {
    double rmax = 0, res = 0;
    for (double v : f.result.spectral_radius) rmax = std::max(rmax, v);
    for (double v : f.result.regression_residual) res = std::max(res, v);
    double t = 0;
    for (const auto& x : f.result.timings) t += x.second;
    std::printf("           n_z = %2d: max spectral radius %.4f, max regression residual %.3e, %.2f s\n",
                f.result.order, rmax, res, t);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 300, points = 16, iorom_order = 20, bmd_order = 10;
  std::string limit = "1G", path;
  bool keep = false, fit_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--samples")
      samples = std::stoi(next());
    else if (a == "--points")
      points = std::stoi(next());
    else if (a == "--memory-limit")
      limit = next();
    else if (a == "--dataset")
      path = next();
    else if (a == "--keep")
      keep = true;
    else if (a == "--fit-only")
      fit_only = true;
    else if (a == "--iorom-order")
      iorom_order = std::stoi(next());
    else if (a == "--bmd-order")
      bmd_order = std::stoi(next());
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (path.empty()) path = (std::filesystem::temp_directory_path() / "snaprom_ooc_bench.h5").string();
  const std::size_t lim = parseByteSize(limit);
  std::printf("out-of-core pipeline: wing stress configuration, %d points, dataset %s, memory limit %s\n",
              points, path.c_str(), formatBytes(lim).c_str());
  if (!fit_only) inChild("generate", [&]() { return generate(path, points, samples); });
  std::printf("           file size %s\n", formatBytes(std::filesystem::file_size(path)).c_str());

  OutOfCoreOptions ooc;
  ooc.memory_limit = lim;
  ooc.snapshot.state_trim = TrimSource::file;
  inChild("iorom", [&]() {
    const DatasetReader r(path);
    IoromOptions o;
    OutOfCoreReport rep;
    const RomSweep s = fitIoromOutOfCore(r, o, {iorom_order / 2, iorom_order}, ooc, &rep);
    printReport(s, rep);
    return 0;
  });
  inChild("bmd", [&]() {
    const DatasetReader r(path);
    BmdOptions o;
    IdentifiedGramianOptions go;  // authors' r_g = 40
    OutOfCoreReport rep;
    const RomSweep s = fitBmdOutOfCore(r, o, go, {bmd_order}, ooc, &rep);
    printReport(s, rep);
    return 0;
  });
  if (!keep && !fit_only) std::filesystem::remove(path);
  return 0;
}
