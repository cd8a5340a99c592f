#pragma once
// Subcommand registry of the snaprom CLI. Each tools/cmd_<name>.cc defines
//   static snaprom::cli::Registrar reg("name", "one-line help", setupFunction);
// where setupFunction(CLI::App& sub, Context& ctx) adds the options and returns the callback that
// runs the command. Global flags (--config, --print-config, --json, --threads, --quiet) live in
// Context; errors thrown as snaprom::InputError exit with code 2 and a one-line cause.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/progress.h"

namespace snaprom::cli {

struct Context {
  bool json = false;          // machine-readable output on stdout
  bool quiet = false;         // no progress, no informational lines
  bool print_config = false;  // print the effective configuration (defaults + file + flags) and exit
  int threads = 0;            // 0: OpenMP default
  std::string config_file;    // --config FILE.json
  nlohmann::json config;      // parsed config (object; empty if none)

 private:
  struct Warning {
    std::string first;  // the first message of its group
    std::string key;    // the message with its numbers replaced, the grouping key
    int count = 0, identical = 0;
  };
  mutable std::vector<Warning> warnings_;

 public:
  // Informational line on stderr unless --quiet (stdout is reserved for results / JSON).
  void info(const std::string& line) const;
  // A warning, shown on stderr when the command ends (nothing with --quiet): repeated warnings and
  // warnings that differ only in their numbers (e.g. one per grid point) are shown once with a count.
  void warn(const std::string& line) const;
  // Prints the collected warnings (main.cc calls it after the command, also when it failed).
  void flushWarnings() const;
  // A progress callback: a bar on a terminal, plain lines otherwise, nothing with --quiet/--json.
  Progress progress() const;
};

// Runs the command; returns the process exit code (0 on success).
using Runner = std::function<int()>;
// Adds options to `sub` and returns the runner. Options bound to variables captured by the runner.
using Setup = std::function<Runner(CLI::App& sub, Context& ctx)>;

struct CommandInfo {
  std::string name, help;
  Setup setup;
};

std::vector<CommandInfo>& registry();

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup);
};

// Helpers for commands.
// Value of `key` in ctx.config if present, else `fallback` (lets --config fill defaults that flags
// then override: call before CLI parsing is not possible, so commands call this in their runner
// for options the user did not give on the command line).
template <typename T>
T configValue(const Context& ctx, const std::string& key, const T& fallback) {
  if (ctx.config.is_object() && ctx.config.contains(key)) return ctx.config.at(key).get<T>();
  return fallback;
}

// Applies ctx.config to the options of `sub` that were not given on the command line (main.cc
// does this before running a command; `file` names the config in errors). Keys are the long option
// names without dashes, positionals by their name; values typed (numbers, booleans for flags,
// arrays for repeated options, null = unset). An unknown key is an error naming the nearest valid one.
void applyConfig(CLI::App& sub, const nlohmann::json& config, const std::string& file);
// What --print-config prints: the same keys with typed values, which --config reads back.
nlohmann::json effectiveConfig(const CLI::App& sub, const nlohmann::json& config);

// Validator for options that must be a number >= 0 (CLI11's NonNegativeNumber prints the whole range
// 0 … 1.8e308 as a 300-digit number).
inline const CLI::Validator kNonNegative(
    [](std::string& s) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0') return "'" + s + "' is not a number";
      if (!(v >= 0)) return "must be a number >= 0, got " + s;
      return {};
    },
    "NUMBER >= 0");
// Checks shared by the commands (tools/cli_checks.cc, issue 20): each throws OptionError / FileError
// before anything is computed or written.
// `reduce --report DIR`: DIR a folder or a new path, 0 < wmin < wmax.
void checkReduceReportOptions(const std::string& dir, double wmin, double wmax);
// Every id of the comma-separated `list` (option `field`) is one of `ids` (of `file`).
void checkListedIds(const std::string& field, const std::string& list, const std::vector<std::string>& ids,
                    const std::string& file);
// `value` parsed from `text` (option `field`) is an integer; returns it.
int integerOption(const std::string& field, const std::string& text, double value);
// Memory of a closed-loop MPC run: the condensed QP is dense in the horizon ([N n_u]^2, a few copies),
// the logged trajectories are [n_x + n_u + n_y, duration / dt] per loop. dt <= 0 (before the plant is
// built): a lower bound with dt <= 1 s.
void checkMpcSize(int horizon, double duration, double dt, long nx, long nu, long ny);

// A discrete-time model (dt > 0) run on data of another sample time: its operators do not hold there.
void checkSameSampleTime(double model_dt, const std::string& model, double data_dt, const std::string& data);
// A prediction with NaN / Inf (e.g. extrapolated far outside the grid) is refused, naming the first bad
// sample and its ρ, instead of being written.
void checkFinitePrediction(const Eigen::MatrixXd& y, const Eigen::MatrixXd& rho, const std::string& model,
                           const std::string& run);

// Prints a JSON document to stdout (pretty, one trailing newline).
void printJson(const nlohmann::json& j);

}  // namespace snaprom::cli
