#include "lpv/model_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/detail/h5.h"

namespace snaprom {

namespace {

constexpr const char* kFormat = "snaprom-model";
constexpr int kVersion = 1;

std::string defaultId(std::size_t j) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "P%03d", static_cast<int>(j));
  return buf;
}

// h5py's bool: an 8-bit signed enum {FALSE = 0, TRUE = 1}; numpy shows numpy.bool_.
void setBoolAttribute(const h5::Object& o, const std::string& name, bool value) {
  if (H5Aexists(o.id(), name.c_str()) > 0) H5Adelete(o.id(), name.c_str());
  h5::Handle t(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  std::int8_t f = 0, tr = 1;
  H5Tenum_insert(t.id(), "FALSE", &f);
  H5Tenum_insert(t.id(), "TRUE", &tr);
  h5::Handle sp(H5Screate(H5S_SCALAR), H5Sclose);
  h5::Handle a(H5Acreate2(o.id(), name.c_str(), t.id(), sp.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  std::int8_t v = value ? 1 : 0;
  if (!a.valid() || H5Awrite(a.id(), t.id(), &v) < 0)
    throw FileError(o.file(), o.path(), "cannot write attribute '" + name + "'");
}

bool boolAttribute(const h5::Object& o, const std::string& name) {
  if (!o.hasAttribute(name)) throw FileError(o.file(), o.path(), "missing attribute '" + name + "'");
  h5::Handle a(H5Aopen(o.id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  h5::Handle t(H5Aget_type(a.id()), H5Tclose);
  if (H5Tget_class(t.id()) == H5T_ENUM && H5Tget_size(t.id()) == 1) {
    h5::Handle nt(H5Tget_native_type(t.id(), H5T_DIR_ASCEND), H5Tclose);
    std::int8_t v = 0;
    if (H5Aread(a.id(), nt.id(), &v) < 0)
      throw FileError(o.file(), o.path(), "cannot read attribute '" + name + "'");
    return v != 0;
  }
  const long long v = o.intAttribute(name);
  if (v != 0 && v != 1)
    throw FileError(o.file(), o.path(),
                    "attribute '" + name + "' = " + std::to_string(v) + ", expected 0 or 1");
  return v != 0;
}

std::string shapeString(Eigen::Index r, Eigen::Index c) {
  return "[" + std::to_string(r) + ", " + std::to_string(c) + "]";
}

// Reads a 2-D dataset and checks its [rows, cols] shape (-1: any).
Eigen::MatrixXd readMatrix(const h5::Group& g, const std::string& name, Eigen::Index rows,
                           Eigen::Index cols) {
  const h5::DataSet d = g.dataset(name);
  const auto shape = d.shape();
  if (shape.size() != 2)
    throw FileError(d.file(), d.path().substr(1),
                    "rank " + std::to_string(shape.size()) + ", expected a 2-D matrix");
  Eigen::MatrixXd m = d.read(h5::Layout::natural);
  if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols))
    throw FileError(d.file(), d.path().substr(1),
                    "shape " + shapeString(m.rows(), m.cols()) + ", expected " +
                        shapeString(rows >= 0 ? rows : m.rows(), cols >= 0 ? cols : m.cols()));
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j))) {
        std::ostringstream os;
        os << "non-finite value " << m(i, j) << " at [" << i << ", " << j << "]";
        throw FileError(d.file(), d.path().substr(1), os.str());
      }
  return m;
}

Eigen::VectorXd readVector(const h5::Group& g, const std::string& name, Eigen::Index n) {
  const h5::DataSet d = g.dataset(name);
  const auto shape = d.shape();
  if (shape.size() != 1)
    throw FileError(d.file(), d.path().substr(1),
                    "rank " + std::to_string(shape.size()) + ", expected a 1-D vector");
  Eigen::VectorXd v = d.readVector();
  if (n >= 0 && v.size() != n)
    throw FileError(d.file(), d.path().substr(1),
                    std::to_string(v.size()) + " entries, expected " + std::to_string(n));
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v(i)))
      throw FileError(d.file(), d.path().substr(1),
                      "non-finite value " + std::to_string(v(i)) + " at [" + std::to_string(i) + "]");
  return v;
}

std::vector<double> toStd(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

void writeRoot(const h5::Group& root, const ModelFileContent& c, Eigen::Index nx) {
  const LpvModel& m = c.lpv;
  root.setAttribute("format", kFormat);
  root.setAttribute("version", kVersion);
  root.setAttribute("kind", c.isBank() ? "bank" : "lpv");
  root.setAttribute("method", m.method);
  root.setAttribute("order", c.effectiveOrder());
  root.setAttribute("dt", m.dt);
  setBoolAttribute(root, "algebraic", c.hasLpv() ? m.algebraic() : false);
  root.setAttribute("interpolation", toString(m.interpolation));
  root.setAttribute("out_of_grid", toString(m.out_of_grid));
  root.setAttribute("created_by", c.created_by.empty() ? std::string("snaprom") : c.created_by);
  root.setAttribute("options", m.options_json.empty() ? std::string("{}") : m.options_json);
  root.setAttribute("n_u", static_cast<int>(m.nu()));
  root.setAttribute("n_y", static_cast<int>(m.ny()));
  root.setAttribute("n_x", static_cast<int>(nx));
  const ModelChannels& ch = c.channels;
  auto names = [&](const char* key, const std::vector<std::string>& v, Eigen::Index n) {
    if (v.empty()) return;
    if (static_cast<Eigen::Index>(v.size()) != n)
      throw InputError(std::string("model file: ") + key + " has " + std::to_string(v.size()) +
                       " entries for " + std::to_string(n) + " channels");
    root.setAttribute(key, v);
  };
  names("input_names", ch.inputs, m.nu());
  names("input_units", ch.input_units, m.nu());
  names("output_names", ch.outputs, m.ny());
  names("output_units", ch.output_units, m.ny());
  if (ch.output_range.size() > 0) {
    if (ch.output_range.size() != m.ny())
      throw InputError("model file: output_range has " + std::to_string(ch.output_range.size()) +
                       " entries for " + std::to_string(m.ny()) + " outputs");
    root.setAttribute("output_range", toStd(ch.output_range));
  }
  h5::Group g = root.createGroup("grid");
  g.writeMatrix("rho", m.grid.points(), h5::Layout::natural);
  g.setAttribute("parameter_names", m.grid.parameterNames());
  if (!ch.parameter_units.empty()) {
    if (static_cast<Eigen::Index>(ch.parameter_units.size()) != m.grid.dimension())
      throw InputError("model file: parameter_units has " + std::to_string(ch.parameter_units.size()) +
                       " entries for " + std::to_string(m.grid.dimension()) + " parameters");
    g.setAttribute("parameter_units", ch.parameter_units);
  }
}

void writeBank(const h5::Group& root, const std::vector<ModelBankEntry>& bank) {
  if (bank.empty()) return;
  h5::Group b = root.createGroup("bank");
  for (std::size_t j = 0; j < bank.size(); ++j) {
    const auto& e = bank[j];
    h5::Group g = b.createGroup(e.id.empty() ? defaultId(j) : e.id);
    g.setAttribute("index", static_cast<int>(j));
    g.setAttribute("rho", toStd(e.rho));
    for (const auto& [k, v] : e.attributes) g.setAttribute(k, v);
    for (const auto& [k, a] : e.arrays) {
      if (a.cols() == 1)
        g.writeVector(k, a.col(0));
      else
        g.writeMatrix(k, a, h5::Layout::natural);
    }
  }
}

}  // namespace

std::string ModelChannels::at(const std::vector<std::string>& v, std::size_t i) {
  return i < v.size() ? v[i] : std::string();
}
std::string ModelChannels::input(std::size_t i) const {
  const std::string n = at(inputs, i);
  return n.empty() ? "u" + std::to_string(i) : n;
}
std::string ModelChannels::output(std::size_t i) const {
  const std::string n = at(outputs, i);
  return n.empty() ? "y" + std::to_string(i) : n;
}

bool ModelFileContent::isBank() const {
  if (!declared_kind.empty()) return declared_kind == "bank";
  return !bank.empty() || lpv.method == "dmdc" || lpv.method == "admdc";
}

void writeModelFile(const LpvModel& model, const std::string& path, const ModelWriteOptions& options) {
  ModelFileContent c;
  c.lpv = model;
  writeModelFile(c, path, options);
}

void writeModelFile(const ModelFileContent& c, const std::string& path, const ModelWriteOptions& options) {
  const LpvModel& m = c.lpv;
  if (c.hasLpv()) m.validate();
  if (!c.hasLpv() && c.bank.empty())
    throw InputError("model file " + path + ": neither local models nor a bank");
  if (c.hasLpv() && c.order > 0 && c.order != m.nz())
    throw InputError("model file " + path + ": order " + std::to_string(c.order) +
                     " but n_z = " + std::to_string(m.nz()));
  if (!c.bank.empty() && static_cast<Eigen::Index>(c.bank.size()) != m.grid.size())
    throw InputError("model file " + path + ": " + std::to_string(c.bank.size()) + " bank entries for " +
                     std::to_string(m.grid.size()) + " grid points");
  std::set<std::string> ids;
  for (std::size_t j = 0; j < m.points.size(); ++j)
    if (!ids.insert(m.pointId(static_cast<Eigen::Index>(j))).second)
      throw InputError("model file " + path + ": duplicate point id '" +
                       m.pointId(static_cast<Eigen::Index>(j)) + "'");

  Eigen::Index nx = 0;
  if (c.hasLpv()) {
    if (m.hasBasis())
      nx = m.V.rows();
    else if (m.points.front().xbar.size() > 0)
      nx = m.points.front().xbar.size();
    else if (m.points.front().W.size() > 0)
      nx = m.points.front().W.rows();
  }
  AtomicFile out(path, options.inputs);
  {
    h5::File f = h5::File::create(out.tempPath());
    h5::Group root = f.root();
    writeRoot(root, c, nx);
    if (c.hasLpv()) {
      if (options.write_basis && m.hasBasis())
        root.createGroup("basis").writeMatrix("V", m.V, h5::Layout::natural);
      h5::Group pts = root.createGroup("points");
      const bool alg = m.algebraic();
      for (std::size_t j = 0; j < m.points.size(); ++j) {
        const LocalModel& p = m.points[j];
        h5::Group g = pts.createGroup(m.pointId(static_cast<Eigen::Index>(j)));
        g.setAttribute("index", static_cast<int>(j));
        g.setAttribute("rho", toStd(m.grid.point(static_cast<Eigen::Index>(j))));
        for (const auto& [k, v] : p.diagnostics) g.setAttribute(k, v);
        g.writeMatrix("F", p.F, h5::Layout::natural);
        g.writeMatrix("G", p.G, h5::Layout::natural);
        g.writeMatrix("L", alg ? p.L : Eigen::MatrixXd::Zero(p.nz(), p.nu()), h5::Layout::natural);
        g.writeMatrix("H", p.H, h5::Layout::natural);
        g.writeMatrix("D", p.D, h5::Layout::natural);
        g.writeMatrix("P", alg ? p.P : Eigen::MatrixXd::Zero(p.ny(), p.nu()), h5::Layout::natural);
        g.writeVector("zbar", p.zbar);
        g.writeVector("ubar", p.ubar);
        g.writeVector("ybar", p.ybar);
        if (options.write_state_trims && p.xbar.size() > 0) g.writeVector("xbar", p.xbar);
        if (options.write_test_spaces && p.W.size() > 0) g.writeMatrix("W", p.W, h5::Layout::natural);
        if (p.hsv.size() > 0) g.writeVector("hsv", p.hsv);
      }
    }
    writeBank(root, c.bank);
    f.close();
  }
  out.commit();
}

ModelFileContent readModelFileContent(const std::string& path) {
  const h5::File f = h5::File::open(path);
  const h5::Group root = f.root();
  auto fail = [&](const std::string& obj, const std::string& what) { throw FileError(path, obj, what); };
  if (!root.hasAttribute("format")) fail("/", "missing attribute 'format' (not a snaprom model file)");
  const std::string format = root.stringAttribute("format");
  if (format != kFormat)
    fail("/", "attribute format = '" + format + "', expected '" + kFormat + "'" +
                  (format == "snaprom-dataset" ? " (this is a dataset file, not a model)" : ""));
  const long long version = root.intAttribute("version");
  if (version != kVersion)
    fail("/", "attribute version = " + std::to_string(version) + ", this snaprom reads version " +
                  std::to_string(kVersion));
  ModelFileContent c;
  LpvModel& m = c.lpv;
  if (root.hasAttribute("kind")) {
    c.declared_kind = root.stringAttribute("kind");
    if (c.declared_kind != "lpv" && c.declared_kind != "bank")
      fail("/", "attribute kind = '" + c.declared_kind + "', expected 'lpv' or 'bank'");
  }
  m.method = root.stringAttribute("method");
  c.order = static_cast<int>(root.intAttribute("order"));
  m.dt = root.doubleAttribute("dt");
  if (!(m.dt >= 0) || !std::isfinite(m.dt))
    fail("/", "attribute dt = " + std::to_string(m.dt) + " must be ≥ 0");
  const bool alg = boolAttribute(root, "algebraic");
  try {
    m.interpolation = interpolationFromString(root.stringAttribute("interpolation"));
    if (root.hasAttribute("out_of_grid"))
      m.out_of_grid = outOfGridFromString(root.stringAttribute("out_of_grid"));
  } catch (const OptionError& e) {
    fail("/", e.what());
  }
  if (root.hasAttribute("created_by")) c.created_by = root.stringAttribute("created_by");
  if (root.hasAttribute("options")) m.options_json = root.stringAttribute("options");
  auto readNames = [&](const char* key, std::vector<std::string>& v) {
    if (root.hasAttribute(key)) v = root.stringsAttribute(key);
  };
  readNames("input_names", c.channels.inputs);
  readNames("input_units", c.channels.input_units);
  readNames("output_names", c.channels.outputs);
  readNames("output_units", c.channels.output_units);
  if (root.hasAttribute("output_range")) {
    const auto v = root.doublesAttribute("output_range");
    c.channels.output_range =
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    for (double x : v)
      if (!(x >= 0) || !std::isfinite(x))
        fail("/", "attribute output_range has the entry " + std::to_string(x) + " (must be finite, >= 0)");
  }

  const h5::Group gg = root.group("grid");
  const Eigen::MatrixXd rho = readMatrix(gg, "rho", -1, -1);
  std::vector<std::string> names;
  if (gg.hasAttribute("parameter_names")) names = gg.stringsAttribute("parameter_names");
  if (gg.hasAttribute("parameter_units")) c.channels.parameter_units = gg.stringsAttribute("parameter_units");
  try {
    m.grid = Grid(rho, names, path + ": grid/rho");
  } catch (const FileError&) {
    throw;
  } catch (const InputError& e) {
    fail("grid/rho", e.what());
  }
  const Eigen::Index ng = m.grid.size();

  if (root.exists("points")) {
    const h5::Group pts = root.group("points");
    const auto ids = pts.children();
    if (static_cast<Eigen::Index>(ids.size()) != ng)
      fail("points",
           std::to_string(ids.size()) + " point groups for " + std::to_string(ng) + " grid rows (grid/rho)");
    m.points.resize(ng);
    m.point_ids.resize(ng);
    std::vector<bool> seen(ng, false);
    Eigen::Index nz = -1, nu = -1, ny = -1, nx = -1;
    if (root.exists("basis/V")) {
      m.V = readMatrix(root.group("basis"), "V", -1, c.order);
      nx = m.V.rows();
    }
    for (const std::string& id : ids) {
      const h5::Group g = pts.group(id);
      const std::string gp = "points/" + id;
      const long long j = g.intAttribute("index");
      if (j < 0 || j >= ng)
        fail(gp, "attribute index = " + std::to_string(j) + " outside [0, " + std::to_string(ng) + ")");
      if (seen[j]) fail(gp, "attribute index = " + std::to_string(j) + " used by two point groups");
      seen[j] = true;
      if (g.hasAttribute("rho")) {
        const auto r = g.doublesAttribute("rho");
        const Eigen::VectorXd gr = m.grid.point(j);
        bool ok = static_cast<Eigen::Index>(r.size()) == gr.size();
        for (std::size_t i = 0; ok && i < r.size(); ++i)
          ok = std::abs(r[i] - gr(i)) <= 1e-12 * std::max(1.0, std::abs(gr(i)));
        if (!ok) fail(gp, "attribute rho does not match grid/rho row " + std::to_string(j));
      }
      LocalModel& p = m.points[j];
      m.point_ids[j] = id;
      if (nz < 0) {
        nz = c.order;
        const h5::DataSet G = g.dataset("G"), H = g.dataset("H");
        nu = G.shape().size() == 2 ? static_cast<Eigen::Index>(G.shape()[1]) : -1;
        ny = H.shape().size() == 2 ? static_cast<Eigen::Index>(H.shape()[0]) : -1;
      }
      p.F = readMatrix(g, "F", nz, nz);
      p.G = readMatrix(g, "G", nz, nu);
      p.H = readMatrix(g, "H", ny, nz);
      p.D = readMatrix(g, "D", ny, nu);
      if (alg) {
        p.L = readMatrix(g, "L", nz, nu);
        p.P = readMatrix(g, "P", ny, nu);
      }
      p.zbar = readVector(g, "zbar", nz);
      p.ubar = readVector(g, "ubar", nu);
      p.ybar = readVector(g, "ybar", ny);
      if (g.exists("xbar")) {
        p.xbar = readVector(g, "xbar", nx);
        nx = p.xbar.size();
      }
      if (g.exists("W")) {
        p.W = readMatrix(g, "W", nx, nz);
        nx = p.W.rows();
      }
      if (g.exists("hsv")) p.hsv = readVector(g, "hsv", -1);
      for (const auto& a : g.attributeNames()) {
        if (a == "index" || a == "rho" || g.isStringAttribute(a)) continue;
        const auto v = g.doublesAttribute(a);
        if (v.size() == 1) p.diagnostics[a] = v.front();
      }
    }
    try {
      m.validate();
    } catch (const FileError&) {
      throw;
    } catch (const InputError& e) {
      fail("points", e.what());
    }
  }
  if (root.exists("bank")) {
    const h5::Group b = root.group("bank");
    const auto ids = b.children();
    if (static_cast<Eigen::Index>(ids.size()) != ng)
      fail("bank",
           std::to_string(ids.size()) + " bank groups for " + std::to_string(ng) + " grid rows (grid/rho)");
    c.bank.resize(ng);
    for (const std::string& id : ids) {
      const h5::Group g = b.group(id);
      const long long j = g.intAttribute("index");
      if (j < 0 || j >= ng) fail("bank/" + id, "attribute index = " + std::to_string(j) + " out of range");
      ModelBankEntry& e = c.bank[j];
      if (!e.id.empty()) fail("bank/" + id, "attribute index = " + std::to_string(j) + " used twice");
      e.id = id;
      e.rho = m.grid.point(j);
      for (const auto& a : g.attributeNames()) {
        if (a == "index" || a == "rho" || g.isStringAttribute(a)) continue;
        const auto v = g.doublesAttribute(a);
        if (v.size() == 1) e.attributes[a] = v.front();
      }
      for (const auto& k : g.children()) {
        if (!g.isDataSet(k)) continue;
        const h5::DataSet d = g.dataset(k);
        e.arrays[k] =
            d.shape().size() == 1 ? Eigen::MatrixXd(readVector(g, k, -1)) : readMatrix(g, k, -1, -1);
      }
    }
  }
  if (!c.hasLpv() && c.bank.empty()) fail("/", "the file has neither /points nor /bank");
  if (c.declared_kind == "lpv" && !c.bank.empty())
    fail("bank", "attribute kind = 'lpv' but the file holds /bank groups (a DMDc/aDMDc bank)");
  return c;
}

LpvModel readModelFile(const std::string& path) {
  ModelFileContent c = readModelFileContent(path);
  if (!c.hasLpv() || c.isBank())
    throw FileError(
        path, c.hasLpv() ? "bank" : "points",
        "this '" + c.lpv.method +
            "' file holds a bank of independent local models (aDMDc: no common state), not an LPV "
            "model; read it with readModelFileContent");
  return std::move(c.lpv);
}

}  // namespace snaprom

namespace snaprom {
std::string fileFormat(const std::string& path) {
  const h5::File f = h5::File::open(path);
  const h5::Group root = f.root();
  return root.hasAttribute("format") ? root.stringAttribute("format") : std::string();
}
}  // namespace snaprom
