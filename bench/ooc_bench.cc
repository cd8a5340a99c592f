// The full out-of-core pipeline (issues 8 and 13, docs/design.md §12) on the A3D wing plant's n_x ≈ 1e5
// stress configuration (docs/plant.md §6: 32 × 4 bound panels, M_w = 1560 wake rows, 6 modes): generate a
// 16-speed set point by point into an HDF5 dataset — a training run, impulse runs on the first
// `channels` inputs (x_0 = R u_0, docs/design.md §4.1) and adjoint runs for the first `channels` outputs
// (p_{k+1} = Aᵀp_k by the wing's structured adjoint step, docs/design.md §4.2) — then fit IOROM and BMD with
// the run Gramians (the in-memory default) out of core under a memory limit, and BMD with
// identified-model Gramians (r_g = 40). Each phase runs in its own child process, so the peak RSS
// printed (wait4 ru_maxrss) is that phase's alone. --compare-wake-rows W: the same pipeline on a
// configuration with W wake rows small enough to fit in memory too, and the largest relative
// difference of the in-memory and out-of-core BMD models' outputs along a speed ramp.
// Usage: bench_ooc [--samples N] [--points G] [--memory-limit 1G] [--dataset FILE] [--keep]
//        [--fit-only] [--iorom-order K] [--bmd-order K] [--gramian-samples N] [--channels C]
//        [--wake-rows W] [--compare-wake-rows W] [--skip-identified]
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

#include "gramian/dataset_gramians.h"
#include "io/dataset_file.h"
#include "io/dataset_reader.h"
#include "io/detail/h5.h"
#include "io/memory_usage.h"
#include "linalg/gaussian_sketch.h"
#include "lpv/lpv_simulator.h"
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

WingConfig stressConfig(int wake_rows) {
  WingConfig c;
  c.span_panels = 32;
  c.chord_panels = 4;
  c.wake_rows = wake_rows;
  c.modes = 6;
  return c;
}

void writeRun(const h5::Group& runs, const std::string& name, const std::string& role, int channel,
              double amplitude, const Trajectory& tr) {
  const h5::Group r = runs.createGroup(name);
  r.setAttribute("role", role);
  if (channel >= 0) {
    r.setAttribute("channel", channel);
    r.setAttribute("amplitude", amplitude);
  }
  h5::WriteMatrixOptions mo;
  mo.chunk_rows = 16;
  r.writeMatrix("x", tr.x, h5::Layout::time_major, mo);
  r.writeMatrix("u", tr.u, h5::Layout::time_major);
  r.writeMatrix("y", tr.y, h5::Layout::time_major);
}

// Training inputs: Gaussian at the amplitudes of docs/plant.md §2.6 (α 1°, rates 0.2, morphing 2°).
Eigen::MatrixXd inputs(Eigen::Index n, std::uint64_t seed) {
  const Eigen::VectorXd amp = (Eigen::VectorXd(6) << 0.0175, 0.2, 0.2, 0.2, 0.035, 0.035).finished();
  return amp.asDiagonal() * gaussianMatrix(6, n, seed);
}

// One point at a time: only one trajectory (8 n_x (T+1) bytes) is in memory.
int generate(const std::string& path, int points, int samples, int gramian_samples, int channels,
             int wake_rows) {
  const WingConfig cfg = stressConfig(wake_rows);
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
    const h5::Group runs = g.createGroup("runs");
    writeRun(runs, "train", "training", -1, 0.0, tr);
    t_write += now() - t0;
    // Impulse runs: u_0 = a e_c from the state consistent with it, x_0 = R u_0 (step from trim).
    const Eigen::VectorXd amp = (Eigen::VectorXd(6) << 0.0175, 0.2, 0.2, 0.2, 0.035, 0.035).finished();
    for (int c = 0; c < channels; ++c) {
      t0 = now();
      Eigen::MatrixXd U = Eigen::MatrixXd::Zero(w.nu(), gramian_samples);
      U(c, 0) = amp(c);
      const Eigen::VectorXd x0 =
          w.step(Eigen::VectorXd::Zero(w.nx()), Eigen::VectorXd::Zero(w.nu()), U.col(0));
      const Trajectory ti = w.simulate(U, x0);
      t_plant += now() - t0;
      t0 = now();
      writeRun(runs, "impulse_" + std::to_string(c), "impulse", c, amp(c), ti);
      t_write += now() - t0;
    }
    // Adjoint runs p_0 = Cᵀe_j, p_{k+1} = Aᵀp_k.
    t0 = now();
    const Eigen::MatrixXd Ct = w.outputMatrix().transpose();
    for (int c = 0; c < channels && c < Ct.cols(); ++c) {
      Trajectory ta;
      ta.x.resize(w.nx(), gramian_samples);
      ta.u = Eigen::MatrixXd::Zero(w.nu(), gramian_samples);
      ta.y = Eigen::MatrixXd::Zero(w.ny(), gramian_samples);
      Eigen::VectorXd pk = Ct.col(c);
      for (int k = 0; k < gramian_samples; ++k) {
        ta.x.col(k) = pk;
        if (k + 1 < gramian_samples) pk = w.applyAdjoint(pk);
      }
      t_plant += now() - t0;
      t0 = now();
      writeRun(runs, "adjoint_" + std::to_string(c), "adjoint", c, 1.0, ta);
      t_write += now() - t0;
      t0 = now();
    }
    t_write += now() - t0;
    if (j == 0)
      std::printf(
          "           n_x = %ld, %d training samples per point (%.0f MB of states), %d impulse + %d adjoint "
          "runs of %d samples\n",
          static_cast<long>(w.nx()), samples + 1, 8e-6 * static_cast<double>(tr.x.size()), channels, channels,
          gramian_samples);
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

// In memory vs out of core on a configuration where both run: BMD with the run Gramians, the
// largest relative output difference along a 20 → 50 m/s ramp with Gaussian inputs.
int compare(int points, int samples, int gramian_samples, int channels, int wake_rows, int nz) {
  const std::string path = (std::filesystem::temp_directory_path() / "snaprom_ooc_bench_compare.h5").string();
  std::printf("in memory vs out of core: %d wake rows, %d points\n", wake_rows, points);
  inChild("generate",
          [&]() { return generate(path, points, samples, gramian_samples, channels, wake_rows); });
  std::printf("           file size %s\n", formatBytes(std::filesystem::file_size(path)).c_str());
  inChild("compare", [&]() {
    SnapshotOptions so;
    so.state_trim = TrimSource::file;
    double t0 = now();
    const Dataset ds = readDataset(path);
    const RomData data = RomData::fromDataset(ds, so);
    DatasetGramianOptions go;
    const DatasetGramians g = gramiansForDataset(ds, data.points, go);
    const RomSweep mem = fitBmdSweep(data, g.points, BmdOptions{}, {nz});
    const double t_mem = now() - t0;
    t0 = now();
    OutOfCoreOptions ooc;
    ooc.snapshot = so;
    OutOfCoreReport rep;
    const RomSweep out = fitBmdOutOfCore(DatasetReader(path), BmdOptions{}, go, {nz}, ooc, &rep);
    const double t_ooc = now() - t0;
    const Eigen::Index T = 500;
    Eigen::MatrixXd rho(1, T);
    for (Eigen::Index k = 0; k < T; ++k) rho(0, k) = 20.0 + 30.0 * static_cast<double>(k) / (T - 1);
    const Eigen::MatrixXd u = inputs(T, 7);
    const auto ym = simulate(mem.fits[0].model, rho, u, Eigen::VectorXd::Zero(nz)).y;
    const auto yo = simulate(out.fits[0].model, rho, u, Eigen::VectorXd::Zero(nz)).y;
    std::printf("           gramians %s (in memory) / %s (out of core); n_z = %d\n", toString(g.used),
                rep.gramian_source.c_str(), nz);
    std::printf(
        "           max |y_ooc - y_mem| / max |y_mem| = %.3e; fit time out of core / in memory = %.2f\n",
        (yo - ym).cwiseAbs().maxCoeff() / ym.cwiseAbs().maxCoeff(), t_ooc / t_mem);
    std::printf("           %s\n", rep.summary().c_str());
    return 0;
  });
  std::filesystem::remove(path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 300, points = 16, iorom_order = 20, bmd_order = 10, gramian_samples = 100, channels = 3;
  int wake_rows = 1560, compare_wake_rows = 0;
  std::string limit = "1G", path;
  bool keep = false, fit_only = false, skip_identified = false;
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
    else if (a == "--gramian-samples")
      gramian_samples = std::stoi(next());
    else if (a == "--channels")
      channels = std::stoi(next());
    else if (a == "--wake-rows")
      wake_rows = std::stoi(next());
    else if (a == "--compare-wake-rows")
      compare_wake_rows = std::stoi(next());
    else if (a == "--skip-identified")
      skip_identified = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (compare_wake_rows > 0)
    return compare(points, samples, gramian_samples, channels, compare_wake_rows, bmd_order);
  if (path.empty()) path = (std::filesystem::temp_directory_path() / "snaprom_ooc_bench.h5").string();
  const std::size_t lim = parseByteSize(limit);
  std::printf("out-of-core pipeline: wing stress configuration, %d points, dataset %s, memory limit %s\n",
              points, path.c_str(), formatBytes(lim).c_str());
  if (!fit_only)
    inChild("generate",
            [&]() { return generate(path, points, samples, gramian_samples, channels, wake_rows); });
  std::printf("           file size %s\n", formatBytes(std::filesystem::file_size(path)).c_str());

  OutOfCoreOptions ooc;
  ooc.memory_limit = lim;
  ooc.snapshot.state_trim = TrimSource::file;
  inChild("bmd_runs", [&]() {
    const DatasetReader r(path);
    BmdOptions o;
    DatasetGramianOptions go;  // automatic: the impulse and adjoint runs, as in memory
    OutOfCoreReport rep;
    const RomSweep s = fitBmdOutOfCore(r, o, go, {bmd_order}, ooc, &rep);
    printReport(s, rep);
    return 0;
  });
  inChild("iorom", [&]() {
    const DatasetReader r(path);
    IoromOptions o;
    OutOfCoreReport rep;
    const RomSweep s = fitIoromOutOfCore(r, o, {iorom_order / 2, iorom_order}, ooc, &rep);
    printReport(s, rep);
    return 0;
  });
  if (!skip_identified)
    inChild("bmd_ident", [&]() {
      const DatasetReader r(path);
      BmdOptions o;
      DatasetGramianOptions go;  // identified-model Gramians, authors' r_g = 40
      go.source = GramianSource::identified;
      OutOfCoreReport rep;
      const RomSweep s = fitBmdOutOfCore(r, o, go, {bmd_order}, ooc, &rep);
      printReport(s, rep);
      return 0;
    });
  if (!keep && !fit_only) std::filesystem::remove(path);
  return 0;
}
