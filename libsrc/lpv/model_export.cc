#include "lpv/model_export.h"

#include <cctype>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/mat_file.h"

namespace snaprom {

namespace {

using ojson = nlohmann::ordered_json;

ojson rows(const Eigen::MatrixXd& m) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    ojson r = ojson::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    a.push_back(std::move(r));
  }
  return a;
}

ojson vec(const Eigen::VectorXd& v) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A C string literal (quotes, backslashes and control characters escaped).
std::string cString(const std::string& s) {
  std::string o = "\"";
  for (unsigned char ch : s) {
    if (ch == '"' || ch == '\\') {
      o += '\\';
      o += static_cast<char>(ch);
    } else if (ch < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", ch);
      o += buf;
    } else {
      o += static_cast<char>(ch);
    }
  }
  return o + "\"";
}

// "alpha (rad)", "CL", "u3": a channel for comments.
std::string channelLabel(const std::vector<std::string>& names, const std::vector<std::string>& units,
                         std::size_t i, const char* fallback) {
  std::string s = ModelChannels::at(names, i);
  if (s.empty()) s = fallback + std::to_string(i);
  const std::string u = ModelChannels::at(units, i);
  s = u.empty() ? s : s + " (" + u + ")";
  for (std::size_t k; (k = s.find("*/")) != std::string::npos;) s.replace(k, 2, "* /");  // in a C comment
  return s;
}

}  // namespace

ojson modelToJson(const ModelFileContent& c, const JsonExportOptions& o) {
  const LpvModel& m = c.lpv;
  ojson j;
  j["format"] = "snaprom-model";
  j["version"] = 1;
  j["kind"] = c.isBank() ? "bank" : "lpv";
  j["method"] = m.method;
  j["order"] = c.effectiveOrder();
  j["dt"] = m.dt;
  j["algebraic"] = c.hasLpv() && m.algebraic();
  j["interpolation"] = toString(m.interpolation);
  j["out_of_grid"] = toString(m.out_of_grid);
  j["created_by"] = c.created_by.empty() ? "snaprom" : c.created_by;
  ojson opts = ojson::object();
  if (!m.options_json.empty()) {
    try {
      opts = ojson::parse(m.options_json);
    } catch (const nlohmann::json::exception&) {
      opts = m.options_json;  // keep the string when it is not JSON
    }
  }
  j["options"] = opts;
  const ModelChannels& ch = c.channels;
  if (!ch.inputs.empty()) j["input_names"] = ch.inputs;
  if (!ch.input_units.empty()) j["input_units"] = ch.input_units;
  if (!ch.outputs.empty()) j["output_names"] = ch.outputs;
  if (!ch.output_units.empty()) j["output_units"] = ch.output_units;
  if (ch.output_range.size() > 0) j["output_range"] = vec(ch.output_range);
  j["grid"]["parameter_names"] = m.grid.parameterNames();
  if (!ch.parameter_units.empty()) j["grid"]["parameter_units"] = ch.parameter_units;
  j["grid"]["rho"] = rows(m.grid.points());
  if (o.include_basis && m.hasBasis()) j["basis"]["V"] = rows(m.V);
  if (c.hasLpv()) {
    const bool alg = m.algebraic();
    ojson pts = ojson::object();
    for (std::size_t k = 0; k < m.points.size(); ++k) {
      const LocalModel& p = m.points[k];
      ojson g;
      g["index"] = k;
      g["rho"] = vec(m.grid.point(static_cast<Eigen::Index>(k)));
      g["F"] = rows(p.F);
      g["G"] = rows(p.G);
      g["L"] = rows(alg ? p.L : Eigen::MatrixXd::Zero(p.nz(), p.nu()));
      g["H"] = rows(p.H);
      g["D"] = rows(p.D);
      g["P"] = rows(alg ? p.P : Eigen::MatrixXd::Zero(p.ny(), p.nu()));
      g["zbar"] = vec(p.zbar);
      g["ubar"] = vec(p.ubar);
      g["ybar"] = vec(p.ybar);
      if (o.include_state_trims && p.xbar.size() > 0) g["xbar"] = vec(p.xbar);
      if (o.include_test_spaces && p.W.size() > 0) g["W"] = rows(p.W);
      if (p.hsv.size() > 0) g["hsv"] = vec(p.hsv);
      if (!p.diagnostics.empty()) g["diagnostics"] = p.diagnostics;
      pts[m.pointId(static_cast<Eigen::Index>(k))] = std::move(g);
    }
    j["points"] = std::move(pts);
  }
  if (!c.bank.empty()) {
    ojson b = ojson::object();
    for (std::size_t k = 0; k < c.bank.size(); ++k) {
      const auto& e = c.bank[k];
      ojson g;
      g["index"] = k;
      g["rho"] = vec(e.rho);
      for (const auto& [name, a] : e.arrays) g[name] = a.cols() == 1 ? vec(a.col(0)) : rows(a);
      if (!e.attributes.empty()) g["attributes"] = e.attributes;
      char id[32];
      std::snprintf(id, sizeof id, "P%03d", static_cast<int>(k));
      b[e.id.empty() ? std::string(id) : e.id] = std::move(g);
    }
    j["bank"] = std::move(b);
  }
  return j;
}

void CHeaderOptions::validate() const {
  bool ok = !prefix.empty() && (std::isalpha(static_cast<unsigned char>(prefix[0])) || prefix[0] == '_');
  for (char ch : prefix) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
  if (!ok) throw OptionError("prefix", prefix, "must be a C identifier ([A-Za-z_][A-Za-z0-9_]*)");
}

std::string modelToCHeader(const ModelFileContent& c, const CHeaderOptions& o) {
  o.validate();
  requireInterpolableModel(c, "C header export", o.source);
  const LpvModel& m = c.lpv;
  m.validate();
  std::string P = o.prefix;
  for (auto& ch : P) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const std::string& p = o.prefix;
  const Eigen::Index ng = m.grid.size(), nz = m.nz(), nu = m.nu(), ny = m.ny(), nr = m.grid.dimension();
  const bool alg = m.algebraic();
  std::ostringstream os;
  os << "/* LPV reduced-order model exported by snaprom" << (o.source.empty() ? "" : " from " + o.source)
     << ".\n"
     << " * method " << m.method << ", n_z = " << nz << ", n_u = " << nu << ", n_y = " << ny
     << ", n_g = " << ng << ", dt = " << num(m.dt) << ", interpolation " << toString(m.interpolation) << ".\n"
     << " * Local model j (seed 003 eq. (20)), deviations ~u = u - ubar[j], ~y = y - ybar[j]:\n"
     << " *   z+ = F[j] z + G[j] ~u + L[j] ~u+ ,  ~y = H[j] z + D[j] ~u + P[j] ~u+\n"
     << " * and, between grid points, z+ also gets zbar(rho_k) - zbar(rho_k+1).\n"
     << " * Arrays are row-major: " << p << "_F[j][r][c] = F_j(r, c).\n";
  const ModelChannels& ch = c.channels;
  os << " * Inputs:";
  for (Eigen::Index i = 0; i < nu; ++i)
    os << (i ? ", " : " ") << "u[" << i << "] "
       << channelLabel(ch.inputs, ch.input_units, static_cast<std::size_t>(i), "u");
  os << ".\n * Outputs:";
  for (Eigen::Index i = 0; i < ny; ++i)
    os << (i ? ", " : " ") << "y[" << i << "] "
       << channelLabel(ch.outputs, ch.output_units, static_cast<std::size_t>(i), "y");
  os << ".\n * Parameter:";
  for (Eigen::Index i = 0; i < nr; ++i)
    os << (i ? ", " : " ") << "rho[" << i << "] "
       << channelLabel(m.grid.parameterNames(), ch.parameter_units, static_cast<std::size_t>(i), "rho");
  os << ". */\n";
  os << "#ifndef " << P << "_MODEL_H\n#define " << P << "_MODEL_H\n\n";
  os << "#define " << P << "_NZ " << nz << "\n#define " << P << "_NU " << nu << "\n#define " << P << "_NY "
     << ny << "\n#define " << P << "_NG " << ng << "\n#define " << P << "_NRHO " << nr << "\n#define " << P
     << "_ALGEBRAIC " << (alg ? 1 : 0) << "\n";
  if (o.include_basis && m.hasBasis()) os << "#define " << P << "_NX " << m.V.rows() << "\n";
  os << "\nstatic const double " << p << "_dt = " << num(m.dt) << ";\n";
  // Channel names and units (empty strings where the dataset had none).
  auto strings = [&](const char* name, const std::vector<std::string>& v, Eigen::Index n, const char* macro) {
    os << "static const char* const " << p << "_" << name << "[" << P << "_" << macro << "] = {";
    for (Eigen::Index i = 0; i < n; ++i)
      os << (i ? ", " : "") << cString(ModelChannels::at(v, static_cast<std::size_t>(i)));
    os << "};\n";
  };
  strings("input_names", ch.inputs, nu, "NU");
  strings("input_units", ch.input_units, nu, "NU");
  strings("output_names", ch.outputs, ny, "NY");
  strings("output_units", ch.output_units, ny, "NY");
  strings("parameter_names", m.grid.parameterNames(), nr, "NRHO");
  strings("parameter_units", ch.parameter_units, nr, "NRHO");
  auto matrix = [&](const Eigen::MatrixXd& a) {
    std::string s = "{";
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      s += i ? ",\n    {" : "{";
      for (Eigen::Index j = 0; j < a.cols(); ++j) s += (j ? ", " : "") + num(a(i, j));
      s += "}";
    }
    return s + "}";
  };
  auto vector = [&](const Eigen::VectorXd& v) {
    std::string s = "{";
    for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
    return s + "}";
  };
  os << "static const double " << p << "_grid_rho[" << ng << "][" << nr << "] = " << matrix(m.grid.points())
     << ";\n";
  auto perPoint = [&](const char* name, Eigen::Index r, Eigen::Index cc, auto get) {
    os << "static const double " << p << "_" << name << "[" << ng << "][" << r << "][" << cc << "] = {\n";
    for (Eigen::Index j = 0; j < ng; ++j)
      os << "  " << matrix(get(m.points[j])) << (j + 1 < ng ? ",\n" : "\n");
    os << "};\n";
  };
  auto perPointVec = [&](const char* name, Eigen::Index n, auto get) {
    os << "static const double " << p << "_" << name << "[" << ng << "][" << n << "] = {\n";
    for (Eigen::Index j = 0; j < ng; ++j)
      os << "  " << vector(get(m.points[j])) << (j + 1 < ng ? ",\n" : "\n");
    os << "};\n";
  };
  const Eigen::MatrixXd Lz = Eigen::MatrixXd::Zero(nz, nu), Pz = Eigen::MatrixXd::Zero(ny, nu);
  perPoint("F", nz, nz, [](const LocalModel& q) -> const Eigen::MatrixXd& { return q.F; });
  perPoint("G", nz, nu, [](const LocalModel& q) -> const Eigen::MatrixXd& { return q.G; });
  perPoint("L", nz, nu, [&](const LocalModel& q) -> const Eigen::MatrixXd& { return alg ? q.L : Lz; });
  perPoint("H", ny, nz, [](const LocalModel& q) -> const Eigen::MatrixXd& { return q.H; });
  perPoint("D", ny, nu, [](const LocalModel& q) -> const Eigen::MatrixXd& { return q.D; });
  perPoint("P", ny, nu, [&](const LocalModel& q) -> const Eigen::MatrixXd& { return alg ? q.P : Pz; });
  perPointVec("zbar", nz, [](const LocalModel& q) -> const Eigen::VectorXd& { return q.zbar; });
  perPointVec("ubar", nu, [](const LocalModel& q) -> const Eigen::VectorXd& { return q.ubar; });
  perPointVec("ybar", ny, [](const LocalModel& q) -> const Eigen::VectorXd& { return q.ybar; });
  if (o.include_state_trims && m.points.front().xbar.size() > 0)
    perPointVec("xbar", m.points.front().xbar.size(),
                [](const LocalModel& q) -> const Eigen::VectorXd& { return q.xbar; });
  if (o.include_basis && m.hasBasis())
    os << "static const double " << p << "_V[" << m.V.rows() << "][" << nz << "] = " << matrix(m.V) << ";\n";
  os << "\n#endif /* " << P << "_MODEL_H */\n";
  return os.str();
}

void requireInterpolableModel(const ModelFileContent& c, const std::string& consumer,
                              const std::string& source) {
  const std::string file = source.empty() ? "" : source + ": ";
  if (c.isBank())
    throw InputError(consumer + ": " + file + "this '" + c.lpv.method +
                     "' model file holds a bank of independent local models (kind = bank: DMDc/aDMDc, "
                     "each member with its own basis, no common reduced state), not an LPV model; its "
                     "matrices must not be interpolated between grid points. Simulate it with `snaprom "
                     "simulate`, which runs every member and interpolates their outputs");
  if (!c.hasLpv())
    throw InputError(consumer + ": " + file + "the model file holds no local models (/points)");
}

void writeModelMatFile(const ModelFileContent& c, const std::string& path, const MatExportOptions& o) {
  requireInterpolableModel(c, "MAT export", o.source);
  const LpvModel& m = c.lpv;
  m.validate();
  const std::size_t ng = static_cast<std::size_t>(m.grid.size()), nz = static_cast<std::size_t>(m.nz()),
                    nu = static_cast<std::size_t>(m.nu()), ny = static_cast<std::size_t>(m.ny());
  const bool alg = m.algebraic();
  // Per-point matrices stacked as [rows, cols, n_g] (column-major: point j is one contiguous slab).
  auto stack = [&](std::size_t r, std::size_t cc, auto get) {
    std::vector<double> a(r * cc * ng);
    for (std::size_t j = 0; j < ng; ++j) {
      const Eigen::MatrixXd& x = get(m.points[j]);
      std::copy(x.data(), x.data() + r * cc, a.begin() + static_cast<std::ptrdiff_t>(j * r * cc));
    }
    return a;
  };
  auto columns = [&](std::size_t n, auto get) {
    Eigen::MatrixXd a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(ng));
    for (std::size_t j = 0; j < ng; ++j) a.col(static_cast<Eigen::Index>(j)) = get(m.points[j]);
    return a;
  };
  const Eigen::MatrixXd Lz = Eigen::MatrixXd::Zero(m.nz(), m.nu()),
                        Pz = Eigen::MatrixXd::Zero(m.ny(), m.nu());
  std::vector<std::string> ids;
  for (std::size_t j = 0; j < ng; ++j) ids.push_back(m.pointId(static_cast<Eigen::Index>(j)));
  const LocalModel& p0 = m.points.front();
  const Eigen::Index nx = m.hasBasis() ? m.V.rows() : p0.xbar.size() > 0 ? p0.xbar.size() : p0.W.rows();
  bool all_w = o.include_test_spaces;
  for (const auto& p : m.points) all_w = all_w && p.W.size() > 0 && p.W.rows() == p0.W.rows();
  bool all_xbar = o.include_state_trims;
  for (const auto& p : m.points) all_xbar = all_xbar && p.xbar.size() > 0 && p.xbar.size() == nx;

  AtomicFile out(path, o.inputs);
  {
    MatWriter w(out.tempPath());
    w.addString("file_format", "snaprom-model");
    w.add("format_version", Eigen::MatrixXd::Constant(1, 1, 1.0));
    w.addString("kind", "lpv");
    w.addString("method", m.method);
    w.add("n_z", Eigen::MatrixXd::Constant(1, 1, static_cast<double>(nz)));
    w.add("n_u", Eigen::MatrixXd::Constant(1, 1, static_cast<double>(nu)));
    w.add("n_y", Eigen::MatrixXd::Constant(1, 1, static_cast<double>(ny)));
    w.add("n_x", Eigen::MatrixXd::Constant(1, 1, static_cast<double>(nx)));
    w.add("dt", Eigen::MatrixXd::Constant(1, 1, m.dt));
    w.addLogical("algebraic", alg);
    w.addString("interpolation", toString(m.interpolation));
    w.addString("out_of_grid", toString(m.out_of_grid));
    w.addString("options", m.options_json.empty() ? std::string("{}") : m.options_json);
    w.addString("created_by", c.created_by.empty() ? std::string("snaprom") : c.created_by);
    w.addString("source", o.source);
    w.addStrings("parameter_names", m.grid.parameterNames());
    const ModelChannels& ch = c.channels;
    if (!ch.parameter_units.empty()) w.addStrings("parameter_units", ch.parameter_units);
    if (!ch.inputs.empty()) w.addStrings("input_names", ch.inputs);
    if (!ch.input_units.empty()) w.addStrings("input_units", ch.input_units);
    if (!ch.outputs.empty()) w.addStrings("output_names", ch.outputs);
    if (!ch.output_units.empty()) w.addStrings("output_units", ch.output_units);
    if (ch.output_range.size() > 0) w.add("output_range", Eigen::MatrixXd(ch.output_range));
    w.addStrings("point_ids", ids);
    w.add("grid_rho", m.grid.points());
    using M = const Eigen::MatrixXd&;
    using LM = const LocalModel&;
    w.addArray("F", {nz, nz, ng}, stack(nz, nz, [](LM p) -> M { return p.F; }).data());
    w.addArray("G", {nz, nu, ng}, stack(nz, nu, [](LM p) -> M { return p.G; }).data());
    w.addArray("L", {nz, nu, ng}, stack(nz, nu, [&](LM p) -> M { return alg ? p.L : Lz; }).data());
    w.addArray("H", {ny, nz, ng}, stack(ny, nz, [](LM p) -> M { return p.H; }).data());
    w.addArray("D", {ny, nu, ng}, stack(ny, nu, [](LM p) -> M { return p.D; }).data());
    w.addArray("P", {ny, nu, ng}, stack(ny, nu, [&](LM p) -> M { return alg ? p.P : Pz; }).data());
    w.add("zbar", columns(nz, [](LM p) -> const Eigen::VectorXd& { return p.zbar; }));
    w.add("ubar", columns(nu, [](LM p) -> const Eigen::VectorXd& { return p.ubar; }));
    w.add("ybar", columns(ny, [](LM p) -> const Eigen::VectorXd& { return p.ybar; }));
    if (all_xbar)
      w.add("xbar",
            columns(static_cast<std::size_t>(nx), [](LM p) -> const Eigen::VectorXd& { return p.xbar; }));
    if (o.include_basis && m.hasBasis()) w.add("V", m.V);
    if (all_w) {
      const std::size_t nw = static_cast<std::size_t>(m.points.front().W.rows());
      w.addArray("W", {nw, nz, ng}, stack(nw, nz, [](LM p) -> M { return p.W; }).data());
    }
    w.close();
  }
  out.commit();
}

}  // namespace snaprom
