// The hostile-input probe of issue 20 as one table: every row is a command line plus the files it needs
// (made in a fresh temporary folder) and the fragments its one-line error must contain. Every row must
// exit with code 2, print exactly one line on stderr naming the file / option / value, leave nothing
// behind (no new file: no output, no `*.tmp.*`, no `*.lock`), and change nothing (every file in the
// folder keeps its bytes, special files and symlinks keep their type and target).
// SNAPROM_MEMORY_BUDGET = 2 GiB makes the memory-estimate rows independent of the machine.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "io/dataset_file.h"
#include "io/detail/h5.h"
#include "io/mat_file.h"
#include "io/text_arrays.h"
#include "linalg/gaussian_sketch.h"
#include "lpv/model_file.h"
#include "support/test_support.h"

namespace snaprom {
namespace {

namespace fs = std::filesystem;

// The library's seeded Gaussian draws (linalg/gaussian_sketch.h); the values only need to be generic.
Eigen::MatrixXd gauss(Eigen::Index r, Eigen::Index c, std::uint64_t seed) {
  return gaussianMatrix(r, c, seed);
}

// 3 grid points V = 30, 31, 32, n_x = 4, n_u = 2, n_y = 1, 80 samples, a stable discrete model at every
// point (spectral radius 0.6), dt = 0.01.
Dataset smallDataset() {
  Dataset d;
  d.dt = 0.01;
  d.parameter_names = {"V"};
  for (int i = 0; i < 3; ++i) {
    GridPoint p;
    p.rho = Eigen::VectorXd::Constant(1, 30.0 + i);
    Trajectory t;
    t.name = "train";
    t.x = gauss(4, 80, 1 + i);
    t.u = gauss(2, 80, 10 + i);
    t.y = gauss(1, 80, 20 + i);
    p.runs.push_back(t);
    p.trim = Trim{Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)};
    const Eigen::MatrixXd Q = gauss(4, 4, 30 + i).householderQr().householderQ();
    const Eigen::Vector4d lam(0.6, 0.5, -0.4, 0.2 + 0.05 * i);
    p.model = LinearModel{Q * lam.asDiagonal() * Q.transpose(),
                          gauss(4, 2, 40 + i),
                          {},
                          gauss(1, 4, 50 + i),
                          Eigen::MatrixXd::Zero(1, 2),
                          {}};
    d.points.push_back(p);
  }
  return d;
}

// A 2-state LPV model on the grid `v`, F_j = f_j I (so extrapolation far outside grows without bound).
LpvModel lineModel(double dt, std::vector<double> v, std::vector<double> f) {
  LpvModel m;
  m.method = "iorom";
  m.dt = dt;
  Eigen::MatrixXd rho(static_cast<Eigen::Index>(v.size()), 1);
  for (std::size_t k = 0; k < v.size(); ++k) rho(static_cast<Eigen::Index>(k), 0) = v[k];
  m.grid = Grid(rho, {"V"});
  for (std::size_t k = 0; k < v.size(); ++k) {
    LocalModel l;
    l.F = f[k] * Eigen::MatrixXd::Identity(2, 2);
    l.G = Eigen::MatrixXd::Ones(2, 2);
    l.H = Eigen::MatrixXd::Ones(1, 2);
    l.D = Eigen::MatrixXd::Zero(1, 2);
    l.zbar = Eigen::VectorXd::Zero(2);
    l.ubar = Eigen::VectorXd::Zero(2);
    l.ybar = Eigen::VectorXd::Zero(1);
    m.points.push_back(l);
  }
  return m;
}

struct Row {
  std::string name;
  std::function<void(const fs::path&)> setup;  // makes the files the command needs
  std::string args;                            // run in the temporary folder
  std::vector<std::string> fragments;          // each must appear in the error line
};

struct Snapshot {
  std::map<std::string, std::string> content;  // regular files: bytes
  std::map<std::string, std::string> special;  // everything else: type (+ symlink target)
};

// Every entry below `dir` by lstat (symlinks, loops and FIFOs are recorded, never followed or opened).
void snapshotInto(const fs::path& dir, const fs::path& root, Snapshot& s) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    const std::string rel = p.lexically_relative(root).string();
    struct stat ls;
    if (::lstat(p.c_str(), &ls) != 0) continue;
    if (S_ISLNK(ls.st_mode)) {
      std::error_code e2;
      s.special[rel] = "symlink -> " + fs::read_symlink(p, e2).string();
    } else if (S_ISREG(ls.st_mode)) {
      s.content[rel] = test::readText(p);
    } else if (S_ISDIR(ls.st_mode)) {
      s.special[rel] = "folder";
      snapshotInto(p, root, s);
    } else {
      s.special[rel] = S_ISFIFO(ls.st_mode) ? "fifo" : "other special";
    }
  }
}

Snapshot snapshot(const fs::path& dir) {
  Snapshot s;
  snapshotInto(dir, dir, s);
  return s;
}

void writeJson(const fs::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump(2);
}

void dataset(const fs::path& dir) {
  writeDataset(smallDataset(), (dir / "D.h5").string());
}

// FlexWing-like .mat: a struct with a large state array written last (as in simOut_V34.mat), plus the
// input CSV and a mapping; `cut` bytes are removed from the end of the .mat file.
void truncatedMat(const fs::path& dir, double keep_fraction, long cut) {
  {
    MatWriter w((dir / "sim.mat").string());
    w.addStruct("simOut", {{"cL", gauss(1, 60, 2)}, {"X", gauss(50, 60, 1)}});
    w.close();
  }
  const auto size = static_cast<long>(fs::file_size(dir / "sim.mat"));
  fs::resize_file(dir / "sim.mat",
                  static_cast<std::uintmax_t>(keep_fraction < 1 ? size * keep_fraction : size - cut));
  std::ofstream csv(dir / "u.csv");
  for (int k = 0; k < 60; ++k) csv << 0.01 * k << "\n";
  writeJson(dir / "map.json", {{"dt", 0.01},
                               {"points",
                                {{{"id", "P0"},
                                  {"rho", 30},
                                  {"runs",
                                   {{{"name", "train"},
                                     {"states", {{"file", "sim.mat"}, {"variable", "simOut.X"}}},
                                     {"inputs", {{"file", "u.csv"}}},
                                     {"outputs", {{"file", "sim.mat"}, {"variables", {"simOut.cL"}}}}}}}}}}});
}

// A dataset whose runs declare 1e9 samples (chunked, never written: the file stays small).
void hugeDeclaredDataset(const fs::path& dir) {
  dataset(dir);
  h5::silenceErrors();
  h5::Handle f(H5Fopen((dir / "D.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
  // n_x, n_u, n_y as in the rest of the file (the reader checks them first): only the length is absurd.
  for (const auto& [name, cols] :
       std::vector<std::pair<std::string, hsize_t>>{{"x", 4}, {"u", 2}, {"y", 1}}) {
    const std::string path = "/points/P000/runs/train/" + name;
    H5Ldelete(f.id(), path.c_str(), H5P_DEFAULT);
    const hsize_t dims[2] = {1000000000ULL, cols}, chunk[2] = {1024, cols};
    h5::Handle sp(H5Screate_simple(2, dims, nullptr), H5Sclose);
    h5::Handle pl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(pl.id(), 2, chunk);
    h5::Handle d(H5Dcreate2(f.id(), path.c_str(), H5T_IEEE_F64LE, sp.id(), H5P_DEFAULT, pl.id(), H5P_DEFAULT),
                 H5Dclose);
  }
}

void lockHolder(const fs::path& lockfile, int& fd) {
  fd = ::open(lockfile.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
}

int g_lock_fd = -1;

std::vector<Row> rows() {
  const auto none = [](const fs::path&) {};

  return {
      // 1. silent corruption
      {"mat_cut_by_100_bytes",
       [](const fs::path& d) { truncatedMat(d, 1.0, 100); },
       "-q import --mapping map.json -o out.h5",
       {"sim.mat", "truncated", "declares"}},
      {"mat_cut_to_half",
       [](const fs::path& d) { truncatedMat(d, 0.5, 0); },
       "-q import --mapping map.json -o out.h5",
       {"sim.mat", "truncated"}},
      // 2. unbounded sizes
      {"fit_orders_1e9",
       dataset,
       "-q fit --method iorom --orders 1:1000000000 D.h5 -o M.h5",
       {"orders", "1:1000000000", "<= 100000"}},
      {"fit_order_above_nx",
       dataset,
       "-q fit --method iorom --order 50 D.h5 -o M.h5",
       {"50", "n_x = 4", "D.h5"}},
      {"compare_orders_1e9",
       dataset,
       "-q compare --orders 1:1000000000 D.h5 -o rep",
       {"orders", "1:1000000000"}},
      {"plant_wake_rows",
       [](const fs::path& d) {
         writeJson(d / "c.json", {{"wing", {{"wake_rows", 100000}}}});
       },
       "-q --config c.json plant generate -o P.h5",
       {"wing configuration", "wake_rows = 100000", "needs about"}},
      {"plant_samples_1e9",
       [](const fs::path& d) {
         writeJson(d / "c.json", {{"samples", 1e9}});
       },
       "-q --config c.json plant generate -o P.h5",
       {"plant generate", "samples = 1000000000", "needs about"}},
      {"mpc_horizon_1e5",
       none,
       "-q mpc --model M.h5 --horizon 100000 -o out",
       {"--horizon 100000", "needs about"}},
      {"mpc_duration_1e9",
       none,
       "-q mpc --model M.h5 --duration 1e9 -o out",
       {"--duration 1e+09", "needs about"}},
      {"npy_header_1e11_by_4",
       [](const fs::path& d) {
         std::string h = "{'descr': '<f8', 'fortran_order': False, 'shape': (100000000000, 4), }";
         while ((10 + h.size() + 1) % 64) h += ' ';
         h += '\n';
         std::ofstream o(d / "x.npy", std::ios::binary);
         o.write("\x93NUMPY\x01\x00", 8);
         const char len[2] = {static_cast<char>(h.size() & 0xff), static_cast<char>(h.size() >> 8)};
         o.write(len, 2);
         o << h << std::string(64, '\0');
         std::ofstream(d / "u.npy", std::ios::binary) << test::readText(d / "x.npy");
         writeJson(d / "map.json", {{"dt", 0.01},
                                    {"points",
                                     {{{"id", "P0"},
                                       {"rho", 30},
                                       {"runs",
                                        {{{"name", "train"},
                                          {"states", {{"file", "x.npy"}}},
                                          {"inputs", {{"file", "u.npy"}}}}}}}}}});
       },
       "-q import --mapping map.json -o out.h5",
       {"x.npy", "(100000000000, 4)", "truncated data"}},
      {"dataset_declares_1e9_samples",
       hugeDeclaredDataset,
       "-q fit --method iorom --order 2 D.h5 -o M.h5",
       {"D.h5", "points/P000/runs/train/", "1000000000", "needs about"}},
      // 3. outputs only onto regular files or new paths
      {"output_onto_fifo",
       [](const fs::path& d) {
         dataset(d);
         ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
       },
       "-q fit --method iorom --order 2 D.h5 -o fifo",
       {"fifo", "FIFO", "regular files"}},
      {"output_symlink_to_dev_null",
       [](const fs::path& d) {
         dataset(d);
         fs::create_symlink("/dev/null", d / "null");
       },
       "-q fit --method iorom --order 2 D.h5 -o null",
       {"null", "character device", "through a symlink"}},
      {"output_symlink_to_proc_stdout",
       [](const fs::path& d) {
         dataset(d);
         fs::create_symlink("/proc/self/fd/1", d / "out");
       },
       "-q fit --method iorom --order 2 D.h5 -o out",
       {"out", "/proc/", "regular files"}},
      {"output_symlink_loop",
       [](const fs::path& d) {
         dataset(d);
         fs::create_symlink("loop", d / "loop");
       },
       "-q fit --method iorom --order 2 D.h5 -o loop",
       {"loop", "symlink loop"}},
      // 4. a sweep that fails at a later file leaves no earlier file
      {"sweep_fails_at_third_file",
       [](const fs::path& d) {
         dataset(d);
         fs::create_directory(d / "M_nz3.h5");
       },
       "-q fit --method iorom --orders 1:3 D.h5 -o M.h5",
       {"M_nz3.h5", "is a folder"}},
      // 5. reduce validates its report options before writing the model
      {"reduce_wmin_above_wmax",
       dataset,
       "-q reduce --method oblique --order 2 D.h5 -o R.h5 --report rep --wmin 100 --wmax 1",
       {"wmax", "1", "wmin = 100"}},
      {"reduce_wmin_zero",
       dataset,
       "-q reduce --method oblique --order 2 D.h5 -o R.h5 --report rep --wmin 0",
       {"wmin = 0", "> 0"}},
      {"reduce_bode_points_unknown",
       dataset,
       "-q reduce --method oblique --order 2 D.h5 -o R.h5 --report rep --bode-points NOPE",
       {"bode-points = NOPE", "D.h5", "P000"}},
      {"reduce_report_onto_file",
       [](const fs::path& d) {
         dataset(d);
         std::ofstream(d / "rep") << "keep me\n";
       },
       "-q reduce --method oblique --order 2 D.h5 -o R.h5 --report rep",
       {"rep", "exists and is a file"}},
      // 6. formerly "internal error" (exit 1)
      {"config_value_string",
       [](const fs::path& d) {
         dataset(d);
         writeJson(d / "c.json", {{"order", "abc"}});
       },
       "-q --config c.json fit --method iorom D.h5 -o M.h5",
       {"c.json", "order", "\"abc\""}},
      {"config_value_negative",
       [](const fs::path& d) {
         dataset(d);
         writeJson(d / "c.json", {{"order", -3}});
       },
       "-q --config c.json fit --method iorom D.h5 -o M.h5",
       {"order", "-3", "must be a number >= 0"}},
      {"config_value_fraction",
       [](const fs::path& d) {
         dataset(d);
         writeJson(d / "c.json", {{"order", 4.7}});
       },
       "-q --config c.json fit --method iorom D.h5 -o M.h5",
       {"order", "4.7"}},
      {"config_value_null",
       [](const fs::path& d) {
         dataset(d);
         writeJson(d / "c.json", {{"order", nullptr}});  // null = unset, as --print-config writes it
       },
       "-q --config c.json fit --method iorom D.h5 -o M.h5",
       {"order", "required"}},
      {"config_is_a_folder",
       [](const fs::path& d) {
         dataset(d);
         fs::create_directory(d / "cfg");
       },
       "-q --config cfg fit --method iorom --order 2 D.h5 -o M.h5",
       {"cfg", "is a folder"}},
      {"reduce_order_above_nx",
       dataset,
       "-q reduce --method oblique --order 40 D.h5 -o R.h5",
       {"order = 40", "n_x = 4", "D.h5"}},
      {"mpc_output_onto_file",
       [](const fs::path& d) { std::ofstream(d / "res") << "keep me\n"; },
       "-q mpc --model M.h5 -o res",
       {"res", "exists and is a file"}},
      // 7. quiet garbage
      {"simulate_dt_mismatch",
       [](const fs::path& d) {
         dataset(d);
         writeModelFile(lineModel(0.5, {30, 32}, {0.5, 0.4}), (d / "M.h5").string());
       },
       "-q simulate M.h5 --input D.h5 --run points/P000/runs/train -o Y.h5",
       {"D.h5", "dt = 0.01", "dt = 0.5", "M.h5"}},
      {"simulate_extrapolation_to_inf",
       [](const fs::path& d) {
         dataset(d);
         writeModelFile(lineModel(0.01, {1e6, 1e6 + 1}, {0.5, 100.5}), (d / "M.h5").string());
       },
       "-q simulate M.h5 --input D.h5 --run points/P000/runs/train --out-of-grid extrapolate -o Y.h5",
       {"M.h5", "not finite from sample", "rho = 30"}},
      {"reduce_modes_negative",
       dataset,
       "-q reduce --method align --modes -3 D.h5 -o R.h5",
       {"--modes", "-3"}},
      {"reduce_delta_negative",
       dataset,
       "-q reduce --method align --delta -1 D.h5 -o R.h5",
       {"--delta", "-1"}},
      {"reduce_input_filter_three_fields",
       dataset,
       "-q reduce --method oblique --input-filter 2:5:7 D.h5 -o R.h5",
       {"input-filter = 2:5:7"}},
      {"reduce_input_filter_fractional_order",
       dataset,
       "-q reduce --method oblique --input-filter 2.5:7 D.h5 -o R.h5",
       {"input-filter = 2.5:7", "integer"}},
      {"mpc_seed_negative", none, "-q mpc --model M.h5 --seed -1 -o out", {"--seed", "-1"}},
      {"plant_seed_negative",
       [](const fs::path& d) {
         writeJson(d / "c.json", {{"seed", -1}});
       },
       "-q --config c.json plant generate -o P.h5",
       {"seed = -1"}},
      {"memory_limit_absurd",
       dataset,
       "-q fit --method iorom --order 2 --memory-limit 99999999999999999999G D.h5 -o M.h5",
       {"memory-limit = 99999999999999999999G"}},
      {"compare_empty_study", dataset, "-q compare --study '' D.h5 -o rep", {"study", "S1"}},
      {"trim_file_missing_names_file",
       [](const fs::path& d) {
         Dataset ds = smallDataset();
         ds.attributes["snapshot.state_trim"] = "file";
         for (auto& p : ds.points) p.trim.reset();
         writeDataset(ds, (d / "D.h5").string());
       },
       "-q fit --method iorom --order 2 D.h5 -o M.h5",
       {"D.h5", "points/P000", "no trim/x"}},
      {"input_symlink_loop",
       [](const fs::path& d) { fs::create_symlink("loop.h5", d / "loop.h5"); },
       "-q info loop.h5",
       {"loop.h5", "symlink loop"}},
      {"input_is_fifo",
       [](const fs::path& d) {
         ASSERT_EQ(::mkfifo((d / "in.csv").c_str(), 0644), 0);
         writeJson(d / "map.json", {{"dt", 0.01},
                                    {"points",
                                     {{{"id", "P0"},
                                       {"rho", 30},
                                       {"runs", {{{"name", "train"}, {"inputs", {{"file", "in.csv"}}}}}}}}}});
       },
       "-q import --mapping map.json -o out.h5",
       {"in.csv", "FIFO"}},
      // 8. a second writer of the same output
      {"second_writer_locked",
       [](const fs::path& d) {
         dataset(d);
         lockHolder(d / "M.h5.lock", g_lock_fd);
       },
       "-q fit --method iorom --order 2 D.h5 -o M.h5",
       {"M.h5", "another process is writing"}},
  };
}

void PrintTo(const Row& r, std::ostream* os) {
  *os << r.name << ": snaprom " << r.args;
}

class Hostile : public ::testing::TestWithParam<Row> {
 protected:
  void SetUp() override { ::setenv("SNAPROM_MEMORY_BUDGET", "2147483648", 1); }
  void TearDown() override {
    if (g_lock_fd >= 0) ::close(g_lock_fd);
    g_lock_fd = -1;
  }
};

TEST_P(Hostile, ExitTwoOneLineNothingLeftNothingReplaced) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  const Row& row = GetParam();
  test::TempDir tmp;
  row.setup(tmp.path());
  if (HasFatalFailure()) return;
  const Snapshot before = snapshot(tmp.path());
  const auto r = test::runCli(row.args, tmp.path());
  EXPECT_EQ(r.exit_code, 2) << row.args << "\nstdout: " << r.out << "\nstderr: " << r.err;
  ASSERT_FALSE(r.err.empty()) << row.args;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
  EXPECT_LT(r.err.size(), 400u) << "not a short line: " << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  for (const auto& f : row.fragments)
    EXPECT_NE(r.err.find(f), std::string::npos) << "stderr: " << r.err << "missing: " << f;
  const Snapshot after = snapshot(tmp.path());
  for (const auto& [name, bytes] : after.content) {
    const auto it = before.content.find(name);
    EXPECT_TRUE(it != before.content.end()) << "left behind: " << name << " by " << row.args;
    if (it != before.content.end()) {
      EXPECT_TRUE(it->second == bytes) << "changed: " << name;
    }
  }
  for (const auto& [name, kind] : before.content)
    EXPECT_TRUE(after.content.count(name)) << "removed: " << name;
  EXPECT_EQ(after.special, before.special) << "a special file, symlink or folder changed";
}

INSTANTIATE_TEST_SUITE_P(Issue20, Hostile, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& i) { return i.param.name; });

// --- signals: the temporary file of an interrupted writer is removed -------------------------------

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp.") != std::string::npos || (n.size() > 5 && n.substr(n.size() - 5) == ".lock"))
      out.push_back(n);
  }
  return out;
}

// Polls until `file` exists (the writer is inside its write), at most `ms` milliseconds.
bool waitFor(const fs::path& dir, const std::string& needle, int ms) {
  for (int t = 0; t < ms; ++t) {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().filename().string().find(needle) != std::string::npos) return true;
    ::usleep(1000);
  }
  return false;
}

TEST(HostileSignals, SigintAndSigtermRemoveTheTemporaryFiles) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  for (int sig : {SIGINT, SIGTERM}) {
    test::TempDir tmp;
    // The standard typical-section set with 2000 samples per run (~175 MB): its write lasts long enough
    // (a few tenths of a second) to be interrupted inside it.
    nlohmann::json cfg =
        nlohmann::json::parse(test::readText(test::sourceDir() / "datasets/standard/typical_section.json"));
    cfg["samples"] = 2000;
    cfg["gramian_samples"] = 1000;
    writeJson(tmp / "c.json", cfg);
    const std::string cmd = "cd '" + tmp.path().string() + "' && exec '" + test::cliPath() +
                            "' -q --config c.json plant generate -o P.h5 >/dev/null 2>&1 </dev/null";
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Interrupt as soon as the temporary output exists (inside the write).
    const bool started = waitFor(tmp.path(), "P.h5.tmp.", 120000);
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(started) << "the writer never started writing";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    EXPECT_EQ(leftovers(tmp.path()), std::vector<std::string>{}) << "signal " << sig;
    EXPECT_FALSE(fs::exists(tmp / "P.h5"));
  }
}

TEST(HostileSignals, StaleTemporaryFilesOfDeadProcessesAreRemoved) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  dataset(tmp.path());
  // A pid that certainly does not exist: a child that has already been reaped.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path stale = tmp / ("M.h5.tmp." + std::to_string(dead));
  const fs::path alive = tmp / ("M.h5.tmp." + std::to_string(::getppid()));  // a live process: kept
  std::ofstream(stale) << "half a file";
  std::ofstream(alive) << "someone else's";
  const auto r = test::runCli("-q fit --method iorom --order 2 D.h5 -o M.h5", tmp.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_FALSE(fs::exists(tmp / "M.h5.lock"));
}

TEST(HostileSignals, SweepInterruptedMidwayLeavesNoFile) {
  if (test::cliPath().empty()) GTEST_SKIP() << "snaprom CLI not built";
  test::TempDir tmp;
  dataset(tmp.path());
  // Interrupted once the first staged model file exists: none of the sweep's files may remain.
  const std::string cmd = "cd '" + tmp.path().string() + "' && exec '" + test::cliPath() +
                          "' -q fit --method iorom --orders 1:4 D.h5 -o M.h5 >/dev/null 2>&1 </dev/null";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const bool started = waitFor(tmp.path(), "M_nz1.h5.tmp.", 20000);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!started) GTEST_SKIP() << "the sweep finished before it could be interrupted";
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "D.h5" || (WIFEXITED(status) && WEXITSTATUS(status) == 0)) << "left behind: " << n;
  }
}

// --- readers -----------------------------------------------------------------------------------------

TEST(HostileReaders, Utf8ByteOrderMarkIsNotAHeader) {
  test::TempDir tmp;
  std::ofstream(tmp / "b.csv") << "\xEF\xBB\xBF"
                                  "1.5,2\n3,4\n";
  const CsvTable t = readCsv((tmp / "b.csv").string());
  EXPECT_TRUE(t.header.empty());
  ASSERT_EQ(t.values.rows(), 2);
  EXPECT_EQ(t.values(0, 0), 1.5);
  EXPECT_EQ(t.values(1, 1), 4.0);
}

TEST(HostileReaders, IntactMatFileStillReads) {
  // The layout check must accept what matio itself writes (v5, uncompressed structs and arrays).
  test::TempDir tmp;
  truncatedMat(tmp.path(), 1.0, 0);
  const MatFile f((tmp / "sim.mat").string());
  const Eigen::MatrixXd X = f.read("simOut.X");
  EXPECT_EQ((X - gauss(50, 60, 1)).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace snaprom
