#include "io/importer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_checks.h"
#include "io/dataset_file.h"
#include "io/mat_file.h"
#include "io/snapshot_conventions.h"
#include "io/text_arrays.h"

namespace snaprom {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Ctx {
  std::string what, base;
  std::map<std::string, std::unique_ptr<MatFile>> mats;
  std::map<std::string, CsvTable> csvs;
  std::map<std::string, Eigen::MatrixXd> npys;
  std::vector<std::string> sources;

  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    throw InputError(what + ": " + key + ": " + msg);
  }
  void allowKeys(const json& o, const std::string& key, const std::set<std::string>& allowed) const {
    if (!o.is_object()) fail(key, "expected a JSON object, got " + o.dump());
    for (const auto& [k, v] : o.items()) {
      (void)v;
      if (allowed.count(k) || k.rfind("_", 0) == 0 || k == "comment" || k == "description") continue;
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key, "unknown key '" + k + "' (allowed: " + list + ")");
    }
  }
  std::string str(const json& o, const std::string& name, const std::string& key) const {
    if (!o.contains(name)) fail(key, "missing key '" + name + "'");
    if (!o.at(name).is_string()) fail(key + "." + name, "expected a string, got " + o.at(name).dump());
    return o.at(name).get<std::string>();
  }
  std::string resolve(const std::string& f) const {
    const fs::path p(f);
    return (p.is_absolute() || base.empty() ? p : fs::path(base) / p).lexically_normal().string();
  }
  void addSource(const std::string& f) {
    for (const auto& s : sources)
      if (s == f) return;
    sources.push_back(f);
  }
  const MatFile& mat(const std::string& f) {
    auto it = mats.find(f);
    if (it == mats.end()) it = mats.emplace(f, std::make_unique<MatFile>(f)).first;
    return *it->second;
  }
};

struct Signal {
  Eigen::MatrixXd data;  // channels × samples
  std::vector<std::string> names;
  std::string files;
};

std::string extensionFormat(const std::string& file) {
  std::string ext = fs::path(file).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".mat") return "mat";
  if (ext == ".csv" || ext == ".txt" || ext == ".dat" || ext == ".tsv") return "csv";
  if (ext == ".npy") return "npy";
  return "";
}

bool isVector(const Eigen::MatrixXd& M) {
  return M.rows() == 1 || M.cols() == 1;
}

// Rows/columns of the file array → channels × samples.
Eigen::MatrixXd orient(const Eigen::MatrixXd& A, const std::string& orientation) {
  if (isVector(A)) return Eigen::Map<const Eigen::RowVectorXd>(A.data(), A.size());
  return orientation == "columns" ? A : Eigen::MatrixXd(A.transpose());
}

Signal readSource(const json& src, Ctx& ctx, const std::string& key) {
  ctx.allowKeys(src, key,
                {"file", "format", "variable", "variables", "orientation", "columns", "delimiter", "header"});
  const std::string file = ctx.resolve(ctx.str(src, "file", key));
  std::string format = src.contains("format") ? ctx.str(src, "format", key) : extensionFormat(file);
  if (format.empty())
    ctx.fail(key + ".file",
             "cannot tell the format of '" + file + "' from its extension; set \"format\": mat, csv or npy");
  if (format != "mat" && format != "csv" && format != "npy")
    ctx.fail(key + ".format", "'" + format + "': expected mat, csv or npy");
  std::string orientation = format == "mat" ? "columns" : "rows";
  if (src.contains("orientation")) {
    orientation = ctx.str(src, "orientation", key);
    if (orientation != "rows" && orientation != "columns")
      ctx.fail(key + ".orientation",
               "'" + orientation +
                   "': expected \"rows\" (one row per sample) or \"columns\" (one column per sample)");
  }
  if (!fs::is_regular_file(file)) ctx.fail(key + ".file", "'" + file + "': " + missingFileReason(file));
  ctx.addSource(file);
  Signal s;
  s.files = file;
  if (format == "mat") {
    std::vector<std::string> vars;
    if (src.contains("variable") == src.contains("variables"))
      ctx.fail(key, "a .mat source needs exactly one of \"variable\" or \"variables\"");
    if (src.contains("variable")) {
      vars.push_back(ctx.str(src, "variable", key));
    } else {
      if (!src.at("variables").is_array() || src.at("variables").empty())
        ctx.fail(key + ".variables", "expected a non-empty array of variable names");
      for (const auto& v : src.at("variables")) {
        if (!v.is_string()) ctx.fail(key + ".variables", "expected strings, got " + v.dump());
        vars.push_back(v.get<std::string>());
      }
    }
    const MatFile& m = ctx.mat(file);
    std::vector<Eigen::MatrixXd> blocks;
    Eigen::Index rows = 0;
    for (std::size_t i = 0; i < vars.size(); ++i) {
      const std::string vkey =
          src.contains("variable") ? key + ".variable" : key + ".variables[" + std::to_string(i) + "]";
      Eigen::MatrixXd A;
      try {
        A = m.read(vars[i]);
      } catch (const FileError& e) {
        ctx.fail(vkey, e.what());
      }
      Eigen::MatrixXd B = orient(A, orientation);
      if (!blocks.empty() && B.cols() != blocks.front().cols())
        ctx.fail(vkey, "'" + vars[i] + "' in " + file + " has " + std::to_string(B.cols()) +
                           " samples, expected " + std::to_string(blocks.front().cols()) + " (as '" +
                           vars.front() + "')");
      const std::string leaf = vars[i].substr(vars[i].find_last_of('.') + 1);
      if (B.rows() == 1) {
        s.names.push_back(leaf);
      } else {
        for (Eigen::Index r = 0; r < B.rows(); ++r) s.names.push_back(leaf + "_" + std::to_string(r));
      }
      rows += B.rows();
      blocks.push_back(std::move(B));
    }
    s.data.resize(rows, blocks.front().cols());
    Eigen::Index r = 0;
    for (const auto& b : blocks) {
      s.data.middleRows(r, b.rows()) = b;
      r += b.rows();
    }
    if (vars.size() == 1 && s.data.rows() > 1) s.names.clear();  // one matrix variable: no per-row names
  } else {
    if (src.contains("variable") || src.contains("variables"))
      ctx.fail(key, "\"variable(s)\" only apply to .mat files; select columns of a " + format +
                        " file with \"columns\"");
    Eigen::MatrixXd A;
    std::vector<std::string> header;
    if (format == "csv") {
      CsvOptions o;
      if (src.contains("delimiter")) {
        const std::string d = ctx.str(src, "delimiter", key);
        o.delimiter = d == "whitespace" ? ' ' : (d == "tab" ? '\t' : (d.size() == 1 ? d[0] : '?'));
      }
      if (src.contains("header")) {
        if (!src.at("header").is_boolean()) ctx.fail(key + ".header", "expected true or false");
        o.header = src.at("header").get<bool>() ? 1 : 0;
      }
      try {
        o.validate();
      } catch (const OptionError& e) {
        ctx.fail(key, e.what());
      }
      auto it = ctx.csvs.find(file);
      if (it == ctx.csvs.end()) it = ctx.csvs.emplace(file, readCsv(file, o)).first;
      A = it->second.values;
      header = it->second.header;
    } else {
      auto it = ctx.npys.find(file);
      if (it == ctx.npys.end()) it = ctx.npys.emplace(file, readNpy(file)).first;
      A = it->second;
    }
    s.data = orient(A, orientation);
    if (!header.empty() && orientation == "rows" && !isVector(A)) s.names = header;
    if (!header.empty() && isVector(A) && header.size() == 1) s.names = header;
  }
  if (src.contains("columns")) {
    const json& c = src.at("columns");
    if (!c.is_array() || c.empty())
      ctx.fail(key + ".columns", "expected a non-empty array of channel indices or names");
    Eigen::MatrixXd sel(static_cast<Eigen::Index>(c.size()), s.data.cols());
    std::vector<std::string> names;
    for (std::size_t i = 0; i < c.size(); ++i) {
      Eigen::Index idx = -1;
      if (c[i].is_number_integer()) {
        idx = c[i].get<Eigen::Index>();
      } else if (c[i].is_string()) {
        for (std::size_t k = 0; k < s.names.size(); ++k)
          if (s.names[k] == c[i].get<std::string>()) idx = static_cast<Eigen::Index>(k);
        if (idx < 0)
          ctx.fail(key + ".columns[" + std::to_string(i) + "]",
                   "no channel named '" + c[i].get<std::string>() + "' in " + file);
      }
      if (idx < 0 || idx >= s.data.rows())
        ctx.fail(key + ".columns[" + std::to_string(i) + "]",
                 c[i].dump() + " outside 0.." + std::to_string(s.data.rows() - 1) + " (" +
                     std::to_string(s.data.rows()) + " channels in " + file + ")");
      sel.row(static_cast<Eigen::Index>(i)) = s.data.row(idx);
      if (!s.names.empty()) names.push_back(s.names[static_cast<std::size_t>(idx)]);
    }
    s.data = std::move(sel);
    s.names = names;
  }
  return s;
}

Eigen::VectorXd readTrim(const json& t, Ctx& ctx, const std::string& key) {
  if (t.is_array()) {
    Eigen::VectorXd v(static_cast<Eigen::Index>(t.size()));
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!t[i].is_number())
        ctx.fail(key + "[" + std::to_string(i) + "]", "expected a number, got " + t[i].dump());
      v(static_cast<Eigen::Index>(i)) = t[i].get<double>();
    }
    return v;
  }
  const Signal s = readSource(t, ctx, key);
  if (s.data.rows() != 1 && s.data.cols() != 1)
    ctx.fail(key, "a trim must be a vector; " + s.files + " gives " + std::to_string(s.data.rows()) + " x " +
                      std::to_string(s.data.cols()));
  return Eigen::Map<const Eigen::VectorXd>(s.data.data(), s.data.size());
}

std::vector<std::string> stringList(const json& j, Ctx& ctx, const std::string& key) {
  if (!j.is_array()) ctx.fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : j) {
    if (!e.is_string()) ctx.fail(key, "expected strings, got " + e.dump());
    out.push_back(e.get<std::string>());
  }
  return out;
}

std::string scalarString(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

}  // namespace

std::string ImportResult::summary() const {
  const Dataset& d = dataset;
  std::ostringstream os;
  std::size_t runs = 0;
  long samples = 0;
  for (const auto& p : d.points) {
    runs += p.runs.size();
    for (const auto& r : p.runs) samples += r.samples();
  }
  os << d.points.size() << " points";
  if (!d.points.empty() && d.points.front().rho.size() == 1)
    os << " (" << (d.parameter_names.empty() ? "rho" : d.parameter_names.front()) << " = "
       << d.points.front().rho(0) << " … " << d.points.back().rho(0) << ")";
  os << ", n_x = " << d.nx() << ", n_u = " << d.nu() << ", n_y = " << d.ny() << ", " << runs << " runs, "
     << samples << " samples, " << sources.size() << " source files";
  return os.str();
}

ImportResult importWithMapping(const json& m, const std::string& base_dir, const std::string& what,
                               const Progress& progress) {
  ImportResult res;
  ScopedTimer timer(res.timings, "import");
  Ctx ctx;
  ctx.what = what;
  ctx.base = base_dir;
  ctx.allowKeys(m, "mapping",
                {"format", "base_dir", "dt", "parameter_names", "channels", "snapshot", "output_lag",
                 "attributes", "points"});
  if (m.contains("base_dir")) ctx.base = ctx.resolve(ctx.str(m, "base_dir", "mapping"));
  Dataset& d = res.dataset;
  if (!m.contains("dt") || !m.at("dt").is_number())
    ctx.fail("dt", "missing or not a number (sample time in seconds)");
  d.dt = m.at("dt").get<double>();
  if (m.contains("parameter_names"))
    d.parameter_names = stringList(m.at("parameter_names"), ctx, "parameter_names");
  if (m.contains("attributes") && !m.at("attributes").is_object())
    ctx.fail("attributes", "expected an object of string values");
  if (m.contains("channels")) {
    const json& c = m.at("channels");
    ctx.allowKeys(
        c, "channels",
        {"states", "inputs", "outputs", "state_units", "input_units", "output_units", "parameter_units"});
    auto get = [&](const char* k, std::vector<std::string>& dst) {
      if (c.contains(k)) dst = stringList(c.at(k), ctx, std::string("channels.") + k);
    };
    get("states", d.channels.states);
    get("inputs", d.channels.inputs);
    get("outputs", d.channels.outputs);
    get("state_units", d.channels.state_units);
    get("input_units", d.channels.input_units);
    get("output_units", d.channels.output_units);
    get("parameter_units", d.channels.parameter_units);
  }
  std::map<std::string, std::string> snapshot;
  if (m.contains("snapshot")) {
    const json& s = m.at("snapshot");
    ctx.allowKeys(s, "snapshot", {"state_trim", "input_trim", "output_trim", "output_lag", "skip"});
    for (const auto& [k, v] : s.items())
      if (k.rfind("_", 0) != 0 && k != "comment" && k != "description")
        snapshot["snapshot." + k] = scalarString(v);
  }
  if (m.contains("output_lag")) snapshot[kOutputLagKey] = scalarString(m.at("output_lag"));
  try {
    snapshotOptionsFromAttributes(snapshot, nullptr);
  } catch (const OptionError& e) {
    ctx.fail("snapshot", e.what());
  }
  for (const auto& [k, v] : snapshot) d.attributes[k] = v;
  if (m.contains("attributes"))
    for (const auto& [k, v] : m.at("attributes").items()) d.attributes[k] = scalarString(v);

  if (!m.contains("points") || !m.at("points").is_array() || m.at("points").empty())
    ctx.fail("points", "missing or empty (an array of grid points)");
  const json& pts = m.at("points");
  std::vector<std::string> derived_inputs, derived_outputs;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const std::string pk = "points[" + std::to_string(i) + "]";
    const json& pj = pts[i];
    ctx.allowKeys(pj, pk, {"id", "rho", "runs", "trim", "attributes"});
    GridPoint p;
    if (pj.contains("id")) {
      p.id = ctx.str(pj, "id", pk);
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "P%03zu", i);
      p.id = buf;
    }
    if (!pj.contains("rho")) ctx.fail(pk, "missing key 'rho' (the grid value)");
    const json& rj = pj.at("rho");
    if (rj.is_number()) {
      p.rho = Eigen::VectorXd::Constant(1, rj.get<double>());
    } else if (rj.is_array() && !rj.empty()) {
      p.rho.resize(static_cast<Eigen::Index>(rj.size()));
      for (std::size_t k = 0; k < rj.size(); ++k) {
        if (!rj[k].is_number()) ctx.fail(pk + ".rho", "expected numbers, got " + rj.dump());
        p.rho(static_cast<Eigen::Index>(k)) = rj[k].get<double>();
      }
    } else {
      ctx.fail(pk + ".rho", "expected a number or an array of numbers, got " + rj.dump());
    }
    if (pj.contains("attributes")) {
      if (!pj.at("attributes").is_object())
        ctx.fail(pk + ".attributes", "expected an object of string values");
      for (const auto& [k, v] : pj.at("attributes").items()) p.attributes[k] = scalarString(v);
    }
    if (pj.contains("trim")) {
      const json& tj = pj.at("trim");
      ctx.allowKeys(tj, pk + ".trim", {"x", "u", "y"});
      Trim t;
      if (tj.contains("x")) t.x = readTrim(tj.at("x"), ctx, pk + ".trim.x");
      if (tj.contains("u")) t.u = readTrim(tj.at("u"), ctx, pk + ".trim.u");
      if (tj.contains("y")) t.y = readTrim(tj.at("y"), ctx, pk + ".trim.y");
      p.trim = t;
    }
    if (!pj.contains("runs") || !pj.at("runs").is_array() || pj.at("runs").empty())
      ctx.fail(pk + ".runs", "missing or empty (an array of runs)");
    for (std::size_t k = 0; k < pj.at("runs").size(); ++k) {
      const std::string rk = pk + ".runs[" + std::to_string(k) + "]";
      const json& rj2 = pj.at("runs")[k];
      ctx.allowKeys(rj2, rk, {"name", "role", "channel", "amplitude", "states", "inputs", "outputs"});
      Trajectory t;
      t.name = rj2.contains("name") ? ctx.str(rj2, "name", rk) : "run" + std::to_string(k);
      if (rj2.contains("role")) {
        const std::string role = ctx.str(rj2, "role", rk);
        try {
          t.role = runRoleFromString(role);
        } catch (const InputError& e) {
          ctx.fail(rk + ".role", e.what());
        }
      }
      if (rj2.contains("channel")) {
        if (!rj2.at("channel").is_number_integer()) ctx.fail(rk + ".channel", "expected an integer");
        t.channel = rj2.at("channel").get<int>();
      }
      if (rj2.contains("amplitude")) {
        if (!rj2.at("amplitude").is_number()) ctx.fail(rk + ".amplitude", "expected a number");
        t.amplitude = rj2.at("amplitude").get<double>();
      }
      if (!rj2.contains("states") && !rj2.contains("inputs") && !rj2.contains("outputs"))
        ctx.fail(rk, "needs at least one of \"states\", \"inputs\", \"outputs\"");
      std::vector<std::pair<std::string, Signal>> sigs;
      for (const char* name : {"states", "inputs", "outputs"})
        if (rj2.contains(name)) sigs.emplace_back(name, readSource(rj2.at(name), ctx, rk + "." + name));
      for (const auto& [name, s] : sigs) {
        if (s.data.cols() != sigs.front().second.data.cols())
          ctx.fail(rk + "." + name, std::to_string(s.data.cols()) + " samples in " + s.files + ", expected " +
                                        std::to_string(sigs.front().second.data.cols()) + " (as " +
                                        sigs.front().first + " from " + sigs.front().second.files +
                                        "); check the orientation");
        if (name == "states") t.x = s.data;
        if (name == "inputs") {
          t.u = s.data;
          if (derived_inputs.empty()) derived_inputs = s.names;
        }
        if (name == "outputs") {
          t.y = s.data;
          if (derived_outputs.empty()) derived_outputs = s.names;
        }
      }
      const Eigen::Index T = sigs.front().second.data.cols();
      if (t.x.rows() == 0) t.x.resize(0, T);
      if (t.u.rows() == 0) t.u.resize(0, T);
      if (t.y.rows() == 0) t.y.resize(0, T);
      p.runs.push_back(std::move(t));
    }
    d.points.push_back(std::move(p));
    reportProgress(progress, "importing", i + 1, pts.size());
  }
  if (d.channels.inputs.empty() && static_cast<Eigen::Index>(derived_inputs.size()) == d.nu())
    d.channels.inputs = derived_inputs;
  if (d.channels.outputs.empty() && static_cast<Eigen::Index>(derived_outputs.size()) == d.ny())
    d.channels.outputs = derived_outputs;
  validateDataset(d, what);
  res.sources = ctx.sources;
  return res;
}

ImportResult importMappingFile(const std::string& mapping_path, const Progress& progress) {
  checkInputFile(mapping_path);
  std::ifstream in(mapping_path);
  if (!in) throw FileError(mapping_path, "", missingFileReason(mapping_path));
  json m;
  try {
    in >> m;
  } catch (const json::exception& e) {
    throw FileError(mapping_path, "", std::string("invalid JSON: ") + e.what());
  }
  const std::string base = fs::absolute(mapping_path).parent_path().string();
  ImportResult r = importWithMapping(m, base, mapping_path, progress);
  r.sources.push_back(mapping_path);
  return r;
}

json flexwingMapping(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw FileError(dir, "", "no such folder (expected the flexwing-naca6418 data folder)");
  json m;
  m["format"] = "snaprom-import-mapping";
  m["base_dir"] = fs::absolute(dir).lexically_normal().string();
  m["dt"] = 0.006;
  m["parameter_names"] = {"V"};
  std::vector<std::string> states;
  char buf[32];
  for (int i = 0; i < 608; ++i) {
    std::snprintf(buf, sizeof buf, "doublet_%03d", i);
    states.emplace_back(buf);
  }
  for (int i = 1; i <= 10; ++i) {
    std::snprintf(buf, sizeof buf, "modal_amplitude_%02d", i);
    states.emplace_back(buf);
  }
  m["channels"] = {{"states", states},
                   {"inputs",
                    {"asymmetric_morphing", "symmetric_morphing", "roll_rate_p", "pitch_rate_q", "yaw_rate_r",
                     "angle_of_attack"}},
                   {"outputs", {"cL", "cD", "cRoll", "cPitch", "cYaw", "bendingModeAmplitude"}}};
  m["snapshot"] = {
      {"state_trim", "mean"}, {"input_trim", "zero"}, {"output_trim", "first"}, {"output_lag", 1}};
  m["attributes"] = {
      {"source", "FlexWingROM data/NACA_6418/ROM (github.com/urban-fasel/FlexWingROM, GPL-3.0)"},
      {"preset", "flexwing"}};
  json points = json::array();
  for (int v = 30; v <= 40; v += 2) {
    const std::string s = std::to_string(v), mat = "simOut_V" + s + ".mat";
    json run = {
        {"name", "train"},
        {"role", "training"},
        {"states", {{"file", mat}, {"variable", "simOut.Snapshot"}, {"orientation", "columns"}}},
        {"inputs", {{"file", "Snapshot_input_V" + s + ".csv"}, {"orientation", "rows"}, {"header", false}}},
        {"outputs",
         {{"file", mat},
          {"variables",
           {"simOut.cL", "simOut.cD", "simOut.cRoll", "simOut.cPitch", "simOut.cYaw",
            "simOut.bendingModeAmplitude"}}}}};
    points.push_back({{"id", "V" + s}, {"rho", {v}}, {"runs", {run}}});
  }
  m["points"] = points;
  return m;
}

std::vector<std::string> importPresets() {
  return {"flexwing"};
}

json presetMapping(const std::string& name, const std::string& dir) {
  if (name == "flexwing") return flexwingMapping(dir);
  throw OptionError("preset", name, "unknown preset; available: flexwing");
}

}  // namespace snaprom
