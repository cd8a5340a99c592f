#include "mor/csdp_solver.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.h"

extern char** environ;

namespace snaprom {

void SdpProblem::add(Eigen::Index matrix, Eigen::Index block, const Eigen::Ref<const Eigen::MatrixXd>& F) {
  for (Eigen::Index j = 0; j < F.cols(); ++j)
    for (Eigen::Index i = 0; i <= j && i < F.rows(); ++i)
      if (F(i, j) != 0.0) entries.push_back({matrix, block, i, j, F(i, j)});
}

void SdpProblem::validate() const {
  if (variables <= 0) throw InputError("SDP: " + std::to_string(variables) + " variables");
  if (c.size() != variables)
    throw InputError("SDP: objective has " + std::to_string(c.size()) + " entries for " +
                     std::to_string(variables) + " variables");
  if (block_sizes.empty()) throw InputError("SDP: no blocks");
  for (std::size_t b = 0; b < block_sizes.size(); ++b)
    if (block_sizes[b] <= 0)
      throw InputError("SDP: block " + std::to_string(b) + " has size " + std::to_string(block_sizes[b]));
  for (const Entry& e : entries) {
    const bool ok = e.matrix >= 0 && e.matrix <= variables && e.block >= 0 &&
                    e.block < static_cast<Eigen::Index>(block_sizes.size()) && e.row >= 0 && e.row <= e.col &&
                    e.col < block_sizes[e.block] && std::isfinite(e.value);
    if (!ok)
      throw InputError("SDP: bad entry (matrix " + std::to_string(e.matrix) + ", block " +
                       std::to_string(e.block) + ", " + std::to_string(e.row) + ", " + std::to_string(e.col) +
                       ") = " + std::to_string(e.value));
  }
}

void CsdpOptions::validate() const {
  if (executable.empty()) throw OptionError("csdp.executable", "\"\"", "must name the csdp program");
  if (log_lines < 0) throw OptionError("csdp.log_lines", std::to_string(log_lines), "must be ≥ 0");
}

namespace {

std::string tail(const std::filesystem::path& file, int lines) {
  std::ifstream in(file);
  std::deque<std::string> keep;
  for (std::string l; std::getline(in, l);) {
    keep.push_back(l);
    if (static_cast<int>(keep.size()) > lines) keep.pop_front();
  }
  std::string s;
  for (const auto& l : keep) s += l + "\n";
  return s;
}

// Runs `exe problem.dat-s solution.sol` in `dir` with its output in `log`; returns the exit code or
// -1 with `err` set.
int run(const std::string& exe, const std::filesystem::path& dir, std::string& err) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addchdir_np(&fa, dir.c_str());
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "csdp.log", O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::string a0 = exe, a1 = "problem.dat-s", a2 = "solution.sol";
  char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, exe.c_str(), &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    err = "cannot run \"" + exe + "\": " + std::strerror(rc) +
          " (install the Debian package coinor-csdp or set the solver path)";
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      err = std::string("waitpid: ") + std::strerror(errno);
      return -1;
    }
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    if (code == 127) err = "\"" + exe + "\" could not be executed (exit code 127)";
    return code == 127 ? -1 : code;
  }
  err = "\"" + exe + "\" was killed by signal " + std::to_string(WTERMSIG(status));
  return -1;
}

const char* codeMeaning(int code) {
  switch (code) {
    case 0:
      return "success";
    case 1:
      return "primal infeasible";
    case 2:
      return "dual infeasible";
    case 3:
      return "partial success (full accuracy not reached)";
    case 4:
      return "maximum iterations reached";
    case 5:
      return "stuck at the edge of primal feasibility";
    case 6:
      return "stuck at the edge of dual infeasibility";
    case 7:
      return "lack of progress";
    case 8:
      return "X, Z or O singular";
    case 9:
      return "NaN or Inf detected";
    default:
      return "unknown exit code";
  }
}

}  // namespace

SdpSolution solveWithCsdp(const SdpProblem& p, const CsdpOptions& opt) {
  p.validate();
  opt.validate();
  namespace fs = std::filesystem;
  SdpSolution sol;
  std::string tmpl = (fs::temp_directory_path() / "snaprom-csdp-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) {
    sol.message = "cannot create a temporary directory from " + tmpl + ": " + std::strerror(errno);
    return sol;
  }
  const fs::path dir(tmpl);
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup{dir};
  {
    std::ofstream out(dir / "problem.dat-s");
    out << std::setprecision(17);
    out << p.variables << "\n" << p.block_sizes.size() << "\n";
    for (std::size_t b = 0; b < p.block_sizes.size(); ++b) out << (b ? " " : "") << p.block_sizes[b];
    out << "\n";
    for (Eigen::Index i = 0; i < p.variables; ++i) out << (i ? " " : "") << p.c(i);
    out << "\n";
    for (const auto& e : p.entries)
      out << e.matrix << " " << e.block + 1 << " " << e.row + 1 << " " << e.col + 1 << " " << e.value << "\n";
    if (!out) {
      sol.message = "cannot write " + (dir / "problem.dat-s").string();
      return sol;
    }
  }
  std::string err;
  sol.code = run(opt.executable, dir, err);
  sol.log = tail(dir / "csdp.log", opt.log_lines);
  if (sol.code < 0) {
    sol.message = err;
    return sol;
  }
  if (sol.code != 0)
    sol.message =
        std::string("csdp: ") + codeMeaning(sol.code) + " (exit code " + std::to_string(sol.code) + ")";
  std::ifstream in(dir / "solution.sol");
  std::string line;
  if (in && std::getline(in, line)) {
    std::istringstream ss(line);
    std::vector<double> y;
    for (std::string tok; ss >> tok;) {
      try {
        y.push_back(std::stod(tok));
      } catch (const std::logic_error&) {
        y.clear();
        break;
      }
    }
    if (static_cast<Eigen::Index>(y.size()) == p.variables) {
      sol.y = Eigen::Map<const Eigen::VectorXd>(y.data(), p.variables);
      sol.has_solution = sol.y.allFinite();
    }
  }
  if (!sol.has_solution && sol.message.empty())
    sol.message = "csdp wrote no readable solution of " + std::to_string(p.variables) + " values";
  return sol;
}

}  // namespace snaprom
