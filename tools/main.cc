// snaprom command-line program: dispatches to the registered subcommands (tools/command.h).
#include <omp.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "command.h"
#include "core/error.h"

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
  std::cerr << "warning: " << line << "\n";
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
std::string optionKey(const CLI::Option* o) {
  std::string n = o->get_name(false, true);  // long name if any
  while (!n.empty() && n.front() == '-') n.erase(n.begin());
  return n;
}

std::string scalarString(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return v.dump();
}
}  // namespace

// Options the user did not give on the command line take their value from the config file
// (keys = long option names without dashes; flags given on the command line win).
void applyConfig(CLI::App& sub, const nlohmann::json& config) {
  if (!config.is_object()) return;
  for (CLI::Option* o : sub.get_options()) {
    const std::string key = optionKey(o);
    if (key.empty() || key == "help" || o->count() > 0 || !config.contains(key)) continue;
    const auto& v = config.at(key);
    if (v.is_array()) {
      for (const auto& e : v) o->add_result(scalarString(e));
    } else {
      o->add_result(scalarString(v));
    }
    o->run_callback();
  }
}

nlohmann::json effectiveConfig(const CLI::App& sub, const nlohmann::json& config) {
  nlohmann::json j = config.is_object() ? config : nlohmann::json::object();
  for (const CLI::Option* o : sub.get_options()) {
    const std::string key = optionKey(o);
    if (key.empty() || key == "help") continue;
    if (o->count() > 0) {
      const auto& r = o->results();
      j[key] = r.size() == 1 ? nlohmann::json(r.front()) : nlohmann::json(r);
    } else if (!j.contains(key)) {
      j[key] = o->get_default_str();
    }
  }
  return j;
}

}  // namespace snaprom::cli

int main(int argc, char** argv) {
  using namespace snaprom::cli;
  CLI::App app{"snaprom: state-consistent LPV reduced-order models from simulator output"};
  app.set_version_flag("--version", std::string("snaprom ") + SNAPROM_VERSION);
  app.require_subcommand(1);
  Context ctx;
  app.add_option("--config", ctx.config_file, "JSON configuration file (keys = long option names)");
  app.add_flag("--print-config", ctx.print_config, "print the effective configuration as JSON and exit");
  app.add_flag("--json", ctx.json, "machine-readable JSON on stdout");
  app.add_option("--threads", ctx.threads, "number of threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("-q,--quiet", ctx.quiet, "no progress or informational output");
  // Global flags are accepted after the subcommand too; defaults are captured for --print-config.
  app.fallthrough();
  app.option_defaults()->always_capture_default();

  std::vector<std::pair<CLI::App*, Runner>> runners;
  for (auto& c : registry()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    runners.emplace_back(sub, c.setup(*sub, ctx));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (!ctx.config_file.empty()) {
      std::ifstream in(ctx.config_file);
      if (!in) throw snaprom::FileError(ctx.config_file, "", "cannot open configuration file");
      try {
        in >> ctx.config;
      } catch (const nlohmann::json::exception& e) {
        throw snaprom::FileError(ctx.config_file, "", std::string("invalid JSON: ") + e.what());
      }
      if (!ctx.config.is_object())
        throw snaprom::FileError(ctx.config_file, "", "configuration must be a JSON object");
    }
    if (ctx.threads > 0) omp_set_num_threads(ctx.threads);
    for (auto& [sub, run] : runners) {
      if (!sub->parsed()) continue;
      applyConfig(*sub, ctx.config);
      if (ctx.print_config) {
        printJson(effectiveConfig(*sub, ctx.config));
        return 0;
      }
      return run();
    }
  } catch (const snaprom::InputError& e) {
    std::cerr << "snaprom: error: " << e.what() << "\n";
    return 2;
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "snaprom: error: configuration: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "snaprom: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
