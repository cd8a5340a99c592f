// snaprom command-line program: dispatches to the registered subcommands (tools/command.h).
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>

#include "command.h"
#include "core/communicator.h"
#include "core/error.h"
#include "core/temp_files.h"
#include "core/threading.h"

#ifndef SNAPROM_VERSION
#define SNAPROM_VERSION "0.0.0"
#endif

namespace snaprom::cli {

std::vector<CommandInfo>& registry() {
  static std::vector<CommandInfo> r;
  return r;
}

Registrar::Registrar(std::string name, std::string help, Setup setup) {
  registry().push_back({std::move(name), std::move(help), std::move(setup)});
}

void Context::info(const std::string& line) const {
  if (!quiet) std::cerr << line << "\n";
}

void Context::warn(const std::string& line) const {
  if (quiet) return;
  std::string key;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const bool digit = std::isdigit(static_cast<unsigned char>(line[i])) != 0;
    if (digit || (line[i] == '.' && !key.empty() && key.back() == '#')) {
      if (key.empty() || key.back() != '#') key += '#';
    } else {
      key += line[i];
    }
  }
  for (Warning& w : warnings_)
    if (w.key == key) {
      ++w.count;
      if (w.first == line) ++w.identical;
      return;
    }
  warnings_.push_back({line, key, 1, 1});
}

void Context::flushWarnings() const {
  for (const Warning& w : warnings_) {
    std::cerr << "warning: " << w.first;
    if (w.count > 1 && w.identical == w.count) {
      std::cerr << " (" << w.count << " times)";
    } else if (w.count > 1) {
      std::cerr << " (and " << w.count - 1 << " more like it)";
    }
    std::cerr << "\n";
  }
  warnings_.clear();
}

namespace {
class Bar {
 public:
  explicit Bar(bool tty) : tty_(tty) {}
  void operator()(const std::string& stage, std::size_t done, std::size_t total) {
    if (tty_) {
      const int width = 30;
      const double f = total ? double(done) / double(total) : 1.0;
      const int fill = static_cast<int>(f * width + 0.5);
      std::fprintf(stderr, "\r%-28.28s [%.*s%*s] %3d%%", stage.c_str(), fill,
                   "==============================", width - fill, "", static_cast<int>(100 * f + 0.5));
      if (done >= total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    } else if (stage != last_ || done >= total) {
      // Plain lines: one at the start and one at the end of each stage.
      if (stage != last_) std::fprintf(stderr, "%s ...\n", stage.c_str());
      if (done >= total && total > 0) std::fprintf(stderr, "%s done\n", stage.c_str());
      last_ = stage;
    }
  }

 private:
  bool tty_;
  std::string last_;
};
}  // namespace

Progress Context::progress() const {
  if (quiet || json) return {};
  auto bar = std::make_shared<Bar>(isatty(fileno(stderr)) != 0);
  return [bar](const std::string& s, std::size_t d, std::size_t t) { (*bar)(s, d, t); };
}

void printJson(const nlohmann::json& j) {
  std::cout << j.dump(2) << std::endl;
}

namespace {
// The config key of an option: its first long name, else a positional's name, else its short name.
std::string optionKey(const CLI::Option* o) {
  if (!o->get_lnames().empty()) return o->get_lnames().front();
  if (o->get_positional()) return o->get_name(true, false);
  if (!o->get_snames().empty()) return o->get_snames().front();
  return {};
}

bool isFlag(const CLI::Option* o) {
  return o->get_expected_max() == 0;
}
bool isList(const CLI::Option* o) {
  return o->get_items_expected_max() > 1;
}

// CLI11's message without its 300-digit range bounds ("[0 - 1.79769e+308]" of NonNegativeNumber).
std::string cliReason(const CLI::Error& e) {
  std::string m = e.what();
  const std::string key = "not in range ";
  const auto r = m.find(key);
  const auto to = r == std::string::npos ? r : m.find(" to ", r + key.size());
  if (to == std::string::npos) return m;
  const auto hi_end = m.find_first_of(" ]", to + 4);
  const std::string hi = m.substr(to + 4, hi_end == std::string::npos ? std::string::npos : hi_end - to - 4);
  if (hi.size() < 30) return m;
  std::string lo = m.substr(r + key.size(), to - r - key.size());
  if (lo.find('.') != std::string::npos) {
    while (!lo.empty() && lo.back() == '0') lo.pop_back();
    if (!lo.empty() && lo.back() == '.') lo.pop_back();
  }
  m.replace(r, (hi_end == std::string::npos ? m.size() : hi_end) - r, "must be a number >= " + lo);
  return m;
}

// The first positional argument of the command that names an existing file (its main input), "" if none.
std::string mainInputFile(const CLI::App& sub) {
  for (const CLI::Option* o : sub.get_options()) {
    if (!o->get_lnames().empty() || !o->get_snames().empty() || o->count() == 0) continue;
    std::error_code ec;
    if (std::filesystem::is_regular_file(o->results().front(), ec)) return o->results().front();
  }
  return "";
}

// Library messages about a dataset path ("points/P001: no trim/x in the file") do not know the file
// name; the CLI adds it.
std::string withInputFile(const std::string& message, const std::string& file) {
  if (file.empty() || message.find(file) != std::string::npos) return message;
  if (message.rfind("points/", 0) == 0 || message.rfind("sweeps/", 0) == 0) return file + ": " + message;
  return message;
}

std::string scalarString(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.dump();
}

// "14" -> 14, "1e-13" -> 1e-13, "true" -> true (flags only), else the string itself.
nlohmann::json typed(const std::string& s, bool flag) {
  if (flag) return s == "true" || s == "1" || s.empty();
  if (s.empty()) return nullptr;
  char* end = nullptr;
  const long long i = std::strtoll(s.c_str(), &end, 10);
  if (*end == '\0' && s.find_first_not_of("+-0123456789") == std::string::npos) return i;
  const double d = std::strtod(s.c_str(), &end);
  if (*end == '\0' && s.find_first_not_of("+-.0123456789eE") == std::string::npos) return d;
  return s;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

const std::vector<std::string>& globalKeys() {
  static const std::vector<std::string> k = {"json", "quiet", "threads"};
  return k;
}
}  // namespace

// Options the user did not give on the command line take their value from the config file
// (keys = long option names without dashes; flags given on the command line win).
void applyConfig(CLI::App& sub, const nlohmann::json& config, const std::string& file) {
  if (!config.is_object()) return;
  // `plant` reads --config as the generator's own document (datasets/standard/*.json), not as options.
  if (sub.get_name() == "plant") return;
  std::vector<std::string> keys = globalKeys();
  for (const CLI::Option* o : sub.get_options()) {
    const std::string key = optionKey(o);
    if (!key.empty() && key != "help") keys.push_back(key);
  }
  for (const auto& [key, value] : config.items()) {
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
    std::string nearest;
    std::size_t best = std::string::npos;
    for (const auto& k : keys)
      if (editDistance(key, k) < best) best = editDistance(key, k), nearest = k;
    throw snaprom::FileError(file, "",
                             "unknown key '" + key + "' for 'snaprom " + sub.get_name() + "'" +
                                 (best <= 3 ? " (did you mean '" + nearest + "'?)" : ""));
  }
  for (CLI::Option* o : sub.get_options()) {
    const std::string key = optionKey(o);
    if (key.empty() || key == "help" || o->count() > 0 || !config.contains(key)) continue;
    const auto& v = config.at(key);
    if (v.is_null()) continue;  // null = unset (what --print-config prints for options without a default)
    if (isFlag(o) && !v.is_boolean())
      throw snaprom::FileError(file, "", "key '" + key + "' = " + v.dump() + ": must be true or false");
    if (isFlag(o) && !v.get<bool>()) continue;
    if (v.is_object() || (v.is_array() && !isList(o)))
      throw snaprom::FileError(file, "", "key '" + key + "' = " + v.dump() + ": must be a single value");
    try {
      if (v.is_array()) {
        for (const auto& e : v) o->add_result(scalarString(e));
      } else {
        o->add_result(scalarString(v));
      }
      o->run_callback();
    } catch (const CLI::Error& e) {
      throw snaprom::FileError(file, "", "key '" + key + "' = " + v.dump() + ": " + cliReason(e));
    }
  }
}

nlohmann::json effectiveConfig(const CLI::App& sub, const nlohmann::json& config) {
  nlohmann::json j = config.is_object() ? config : nlohmann::json::object();
  for (const CLI::Option* o : sub.get_options()) {
    const std::string key = optionKey(o);
    if (key.empty() || key == "help") continue;
    if (o->count() > 0) {
      nlohmann::json values = nlohmann::json::array();
      for (const auto& r : o->results()) values.push_back(typed(r, isFlag(o)));
      j[key] = isFlag(o) ? nlohmann::json(true) : isList(o) ? values : values.front();
    } else if (!j.contains(key)) {
      j[key] = isFlag(o) ? nlohmann::json(false) : typed(o->get_default_str(), false);
      if (isList(o) && !j[key].is_null() && !j[key].is_array()) j[key] = nlohmann::json::array({j[key]});
    }
  }
  return j;
}

}  // namespace snaprom::cli

int main(int argc, char** argv) {
  using namespace snaprom::cli;
  // Under mpirun: MPI_Init / MPI_Finalize (core/communicator.h); rank 0 alone prints and writes.
  const snaprom::ParallelSession mpi(&argc, &argv);
  const bool root = snaprom::worldCommunicator().rank() == 0;
  const bool many = snaprom::worldCommunicator().size() > 1;
  if (mpi.launchedWithoutMpi()) {
    std::cerr
        << "snaprom: error: started by mpirun with several processes, but this snaprom was built without "
           "MPI (SNAPROM_WITH_MPI=OFF): run it without mpirun, or rebuild with OpenMPI installed\n";
    return 2;
  }
  CLI::App app{"snaprom: state-consistent LPV reduced-order models from simulator output"};
  app.set_version_flag("--version", std::string("snaprom ") + SNAPROM_VERSION);
  app.require_subcommand(1);
  Context ctx;
  app.add_option("--config", ctx.config_file, "JSON configuration file (keys = long option names)");
  app.add_flag("--print-config", ctx.print_config, "print the effective configuration as JSON and exit");
  app.add_flag("--json", ctx.json, "machine-readable JSON on stdout");
  app.add_option("--threads", ctx.threads, "number of threads (0 = all cores)")->check(kNonNegative);
  app.add_flag("-q,--quiet", ctx.quiet, "no progress or informational output");
  // Global flags are accepted after the subcommand too; defaults are captured for --print-config.
  app.fallthrough();
  app.option_defaults()->always_capture_default();

  std::vector<std::pair<CLI::App*, Runner>> runners;
  for (auto& c : registry()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    runners.emplace_back(sub, c.setup(*sub, ctx));
  }
  // With --config (or --print-config) required options may come from the file: CLI11 must not
  // insist on them while parsing; they are checked after the config is applied.
  bool config_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string t = argv[i];
    if (t == "--config" || t.rfind("--config=", 0) == 0 || t == "--print-config") config_given = true;
  }
  std::vector<std::pair<CLI::App*, CLI::Option*>> required;
  if (config_given)
    for (auto& [sub, run] : runners)
      for (CLI::Option* o : sub->get_options())
        if (o->get_required()) {
          required.emplace_back(sub, o);
          o->required(false);
        }
  try {
    app.parse(argc, argv);
    if (!root) ctx.quiet = true;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "snaprom: error: " << cliReason(e) << " (see --help)\n";
    return 2;
  }
  const auto finish = [&ctx](int rc) {
    ctx.flushWarnings();
    return rc;
  };
  snaprom::installTempFileCleanup();
  std::string input_file;
  try {
    if (!ctx.config_file.empty()) {
      std::error_code ec;
      if (std::filesystem::is_directory(ctx.config_file, ec))
        throw snaprom::FileError(ctx.config_file, "", "is a folder, not a JSON configuration file");
      std::ifstream in(ctx.config_file);
      if (!in) throw snaprom::FileError(ctx.config_file, "", "cannot open configuration file");
      try {
        in >> ctx.config;
      } catch (const nlohmann::json::exception& e) {
        throw snaprom::FileError(ctx.config_file, "", std::string("invalid JSON: ") + e.what());
      }
      if (!ctx.config.is_object())
        throw snaprom::FileError(ctx.config_file, "", "configuration must be a JSON object");
      // Global flags from the file unless given on the command line.
      const auto global = [&](const char* key) -> const nlohmann::json* {
        return ctx.config.contains(key) && !ctx.config.at(key).is_null() ? &ctx.config.at(key) : nullptr;
      };
      try {
        if (auto* v = global("json"); v && app.get_option("--json")->count() == 0) ctx.json = v->get<bool>();
        if (auto* v = global("quiet"); v && app.get_option("--quiet")->count() == 0)
          ctx.quiet = v->get<bool>();
        if (auto* v = global("threads"); v && app.get_option("--threads")->count() == 0) {
          ctx.threads = v->get<int>();
          if (ctx.threads < 0) throw snaprom::FileError(ctx.config_file, "", "key 'threads' must be >= 0");
        }
      } catch (const nlohmann::json::exception&) {
        throw snaprom::FileError(ctx.config_file, "",
                                 "keys 'json' and 'quiet' must be true or false, 'threads' an integer >= 0");
      }
    }
    // One threading policy for the whole run (core/threading.h): OpenMP threads, BLAS on one.
    snaprom::applyThreadingPolicy(ctx.threads);
    for (auto& [sub, run] : runners) {
      if (!sub->parsed()) continue;
      applyConfig(*sub, ctx.config, ctx.config_file);
      input_file = mainInputFile(*sub);
      if (ctx.print_config) {
        printJson(effectiveConfig(*sub, ctx.config));
        return 0;
      }
      for (const auto& [owner, o] : required)
        if (owner == sub && o->count() == 0)
          throw snaprom::InputError(sub->get_name() + ": " +
                                    (o->get_positional() ? o->get_name(true, false) : o->get_name()) +
                                    " is required (on the command line or in --config)");
      return finish(run());
    }
  } catch (const snaprom::InputError& e) {
    ctx.flushWarnings();
    // A CollectiveError was raised on every rank alike: rank 0 reports it and all end normally;
    // any other error under mpirun happened on this rank only and ends every rank (MPI_Abort).
    const bool everywhere = dynamic_cast<const snaprom::CollectiveError*>(&e) != nullptr;
    if (root || !everywhere) std::cerr << "snaprom: error: " << withInputFile(e.what(), input_file) << "\n";
    if (many && !everywhere) mpi.abortAll(2);
    return 2;
  } catch (const nlohmann::json::exception& e) {
    ctx.flushWarnings();
    std::cerr << "snaprom: error: configuration: " << e.what() << "\n";
    return 2;
  } catch (const CLI::Error& e) {
    std::cerr << "snaprom: error: " << cliReason(e) << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "snaprom: error: out of memory: the inputs or options ask for more memory than this machine "
                 "has (check the sizes, orders and lengths requested)\n";
    return 2;
  } catch (const std::length_error& e) {
    std::cerr << "snaprom: error: a requested size is too large (" << e.what() << ")\n";
    return 2;
  } catch (const snaprom::NumericalError& e) {
    // Valid input on which a computation failed (a singular solve, no convergence): exit 1, named as
    // such, neither "bad input" (exit 2) nor an internal error.
    ctx.flushWarnings();
    std::cerr << "snaprom: error: numerical failure: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    ctx.flushWarnings();
    std::cerr << "snaprom: internal error: " << e.what() << "\n";
    if (many) mpi.abortAll(1);
    return 1;
  }
  return 0;
}
