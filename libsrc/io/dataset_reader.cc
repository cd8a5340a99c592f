#include "io/dataset_reader.h"

#include <cmath>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/memory_budget.h"
#include "io/detail/h5.h"

namespace snaprom {

namespace internal {

void throwIfNonFinite(const Eigen::Ref<const Eigen::MatrixXd>& M, const std::string& file,
                      const std::string& path, Eigen::Index first_sample, bool time_major) {
  if (M.allFinite()) return;
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      const double v = M(i, j);
      if (std::isfinite(v)) continue;
      const std::string kind = std::isnan(v) ? "NaN" : (v > 0 ? "+Inf" : "-Inf");
      if (time_major)
        throw FileError(file, path,
                        kind + " at sample " + std::to_string(first_sample + j) + ", column " +
                            std::to_string(i) + " (row " + std::to_string(first_sample + j) +
                            " of the [T+1, n] array)");
      throw FileError(file, path, kind + " at row " + std::to_string(i) + ", column " + std::to_string(j));
    }
}

}  // namespace internal

namespace {

const std::set<std::string> kRootReserved = {"format", "version", "dt", "parameter_names"};
const std::set<std::string> kPointReserved = {"rho"};

// One dimension (n_x, n_u, n_y or n_rho) that must agree across the file; the first array that
// fixes it is remembered for the message.
struct SizeRef {
  explicit SizeRef(const char* nm) : name(nm) {}
  const char* name;  // "n_u"
  Eigen::Index n = -1;
  std::string source;

  void check(Eigen::Index value, const std::string& file, const std::string& path, const char* unit) {
    if (n < 0) {
      n = value;
      source = path;
      return;
    }
    if (value != n)
      throw FileError(file, path,
                      std::to_string(value) + " " + unit + ", expected " + std::to_string(n) + " (" + name +
                          " from " + source + ")");
  }
};

std::string vecString(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
  os << "]";
  return os.str();
}

std::map<std::string, std::string> extraStringAttributes(const h5::Object& o,
                                                         const std::set<std::string>& reserved) {
  std::map<std::string, std::string> out;
  for (const auto& n : o.attributeNames()) {
    if (reserved.count(n) || !o.isStringAttribute(n)) continue;
    const auto v = o.stringsAttribute(n);
    if (v.size() == 1) out[n] = v.front();
  }
  return out;
}

struct Refs {
  SizeRef nx{"n_x"}, nu{"n_u"}, ny{"n_y"}, nrho{"n_rho"};
  SizeRef& of(char s) { return s == 'x' ? nx : (s == 'u' ? nu : (s == 'y' ? ny : nrho)); }
};

const char* unitOf(char s) {
  return s == 'x'
             ? "columns (states)"
             : (s == 'u' ? "columns (inputs)" : (s == 'y' ? "columns (outputs)" : "columns (parameters)"));
}

// Reads the structure of one run (or sweep) group.
RunInfo inspectRun(const h5::Group& g, const std::string& name, Refs& refs, bool sweep) {
  RunInfo r;
  r.name = name;
  r.path = g.childPath("");
  const std::string& file = g.file();
  if (g.hasAttribute("role")) {
    const std::string role =
        g.isStringAttribute("role") ? g.stringAttribute("role") : std::string("<not a string>");
    try {
      r.role = runRoleFromString(role);
    } catch (const InputError&) {
      throw FileError(
          file, r.path,
          "role = '" + role + "': expected training, validation, impulse, adjoint or initial_state");
    }
  }
  if (g.hasAttribute("channel")) r.channel = static_cast<int>(g.intAttribute("channel"));
  if (g.hasAttribute("amplitude")) r.amplitude = g.doubleAttribute("amplitude");
  std::string first_array;
  Eigen::Index samples = -1;
  for (const char* sig : {"x", "u", "y", "rho"}) {
    const std::string s(sig);
    if (s == "rho" && !sweep) continue;
    if (!g.exists(s)) continue;
    const std::string p = g.childPath(s);
    if (!g.isDataSet(s)) throw FileError(file, p, "is not a dataset");
    const h5::DataSet d = g.dataset(s);
    if (!d.isNumeric()) throw FileError(file, p, "is not a numeric array");
    const auto shape = d.shape();
    const char key = s == "rho" ? 'r' : s[0];
    const std::string n_name = refs.of(key).name;
    if (shape.size() != 2)
      throw FileError(file, p,
                      "rank " + std::to_string(shape.size()) + ", expected 2 ([T+1, " + n_name +
                          "], one row per sample)");
    const auto rows = static_cast<Eigen::Index>(shape[0]), cols = static_cast<Eigen::Index>(shape[1]);
    refs.of(key).check(cols, file, p, unitOf(key));
    if (samples < 0) {
      samples = rows;
      first_array = s;
    } else if (rows != samples) {
      throw FileError(file, p,
                      std::to_string(rows) + " samples (rows), expected " + std::to_string(samples) +
                          " (as " + r.path + "/" + first_array + ")");
    }
    (s == "x" ? r.has_x : s == "u" ? r.has_u : s == "y" ? r.has_y : r.has_rho) = true;
  }
  if (samples < 0) throw FileError(file, r.path, "empty run: no x, u or y dataset");
  if (samples == 0) throw FileError(file, r.path, "empty run: 0 samples (rows) in " + first_array);
  if (sweep && !r.has_rho)
    throw FileError(file, r.path + "/rho", "missing dataset (a sweep needs rho [T+1, n_rho])");
  r.samples = samples;
  return r;
}

void checkShape(const h5::Group& g, const std::string& name, Eigen::Index rows, Eigen::Index cols,
                const std::string& rule) {
  const auto shape = g.dataset(name).shape();
  const std::string p = g.childPath(name);
  if (shape.size() != 2)
    throw FileError(g.file(), p, "rank " + std::to_string(shape.size()) + ", expected 2 (" + rule + ")");
  if (static_cast<Eigen::Index>(shape[0]) != rows || static_cast<Eigen::Index>(shape[1]) != cols)
    throw FileError(g.file(), p,
                    "shape [" + std::to_string(shape[0]) + ", " + std::to_string(shape[1]) + "], expected [" +
                        std::to_string(rows) + ", " + std::to_string(cols) + "] (" + rule + ")");
}

}  // namespace

DatasetReader::~DatasetReader() = default;
DatasetReader::DatasetReader(DatasetReader&&) noexcept = default;
DatasetReader& DatasetReader::operator=(DatasetReader&&) noexcept = default;

DatasetReader::DatasetReader(const std::string& path) : path_(path) {
  h5_ = std::make_unique<h5::File>(h5::File::open(path));
  const h5::Group root = h5_->root();
  if (!root.hasAttribute("format"))
    throw FileError(path, "/",
                    "missing attribute 'format' (expected \"snaprom-dataset\"; not a snaprom dataset?)");
  const std::string fmt =
      root.isStringAttribute("format") ? root.stringAttribute("format") : "<not a string>";
  if (fmt != "snaprom-dataset")
    throw FileError(path, "/", "format = \"" + fmt + "\", expected \"snaprom-dataset\"");
  if (!root.hasAttribute("version")) throw FileError(path, "/", "missing attribute 'version'");
  info_.version = static_cast<int>(root.intAttribute("version"));
  if (info_.version != 1)
    throw FileError(path, "/", "version = " + std::to_string(info_.version) + ", this build reads version 1");
  if (!root.hasAttribute("dt"))
    throw FileError(path, "/", "missing attribute 'dt' (sample time, 0 = continuous)");
  info_.dt = root.doubleAttribute("dt");
  if (!std::isfinite(info_.dt) || info_.dt < 0)
    throw FileError(path, "/", "dt = " + std::to_string(info_.dt) + ": must be finite and >= 0");
  if (root.hasAttribute("parameter_names")) info_.parameter_names = root.stringsAttribute("parameter_names");
  info_.attributes = extraStringAttributes(root, kRootReserved);

  Refs refs;
  if (auto ch = root.groupIfExists("channels")) {
    auto names = [&](const char* n) {
      std::vector<std::string> v;
      if (!ch->exists(n)) return v;
      const h5::DataSet d = ch->dataset(n);
      if (!d.isString()) throw FileError(path, ch->childPath(n), "is not a string array");
      return d.readStrings();
    };
    info_.channels.states = names("states");
    info_.channels.inputs = names("inputs");
    info_.channels.outputs = names("outputs");
    info_.channels.state_units = names("state_units");
    info_.channels.input_units = names("input_units");
    info_.channels.output_units = names("output_units");
    info_.channels.parameter_units = names("parameter_units");
    if (!info_.channels.states.empty())
      refs.nx.check(static_cast<Eigen::Index>(info_.channels.states.size()), path, "channels/states", "");
    if (!info_.channels.inputs.empty())
      refs.nu.check(static_cast<Eigen::Index>(info_.channels.inputs.size()), path, "channels/inputs", "");
    if (!info_.channels.outputs.empty())
      refs.ny.check(static_cast<Eigen::Index>(info_.channels.outputs.size()), path, "channels/outputs", "");
  }
  if (!info_.parameter_names.empty())
    refs.nrho.check(static_cast<Eigen::Index>(info_.parameter_names.size()), path,
                    "/ (attribute parameter_names)", "");

  if (!root.exists("points") && !root.exists("sweeps"))
    throw FileError(path, "points", "missing group (a dataset needs /points or /sweeps)");
  if (auto points = root.groupIfExists("points")) {
    for (const auto& id : points->children()) {
      const std::string pp = points->childPath(id);
      if (!points->isGroup(id)) throw FileError(path, pp, "is not a group");
      const h5::Group g = points->group(id);
      PointInfo pi;
      pi.id = id;
      if (!g.hasAttribute("rho")) throw FileError(path, pp, "missing attribute 'rho' (grid value [n_rho])");
      const auto rho = g.doublesAttribute("rho");
      pi.rho = Eigen::Map<const Eigen::VectorXd>(rho.data(), static_cast<Eigen::Index>(rho.size()));
      refs.nrho.check(pi.rho.size(), path, pp + "@rho", "entries");
      if (!pi.rho.allFinite()) throw FileError(path, pp, "rho = " + vecString(pi.rho) + " is not finite");
      pi.attributes = extraStringAttributes(g, kPointReserved);
      if (auto runs = g.groupIfExists("runs")) {
        for (const auto& rn : runs->children()) {
          if (!runs->isGroup(rn)) throw FileError(path, runs->childPath(rn), "is not a group");
          pi.runs.push_back(inspectRun(runs->group(rn), rn, refs, false));
        }
      }
      if (auto tg = g.groupIfExists("trim")) {
        Trim t;
        for (const char* s : {"x", "u", "y"}) {
          if (!tg->exists(s)) continue;
          const std::string tp = tg->childPath(s);
          Eigen::VectorXd v = tg->dataset(s).readVector();
          refs.of(s[0]).check(v.size(), path, tp, "entries");
          internal::throwIfNonFinite(v, path, tp, 0, false);
          (s[0] == 'x' ? t.x : s[0] == 'u' ? t.u : t.y) = std::move(v);
        }
        pi.trim = std::move(t);
      }
      if (auto mg = g.groupIfExists("model")) {
        pi.has_model = true;
        for (const char* m : {"A", "B", "C", "D"})
          if (!mg->exists(m)) throw FileError(path, mg->childPath(m), "missing dataset");
        const auto sa = mg->dataset("A").shape();
        if (sa.size() != 2)
          throw FileError(path, mg->childPath("A"), "rank " + std::to_string(sa.size()) + ", expected 2");
        refs.nx.check(static_cast<Eigen::Index>(sa[0]), path, mg->childPath("A"), "rows");
        const auto sb = mg->dataset("B").shape();
        if (sb.size() == 2)
          refs.nu.check(static_cast<Eigen::Index>(sb[1]), path, mg->childPath("B"), "columns");
        const auto sc = mg->dataset("C").shape();
        if (sc.size() == 2) refs.ny.check(static_cast<Eigen::Index>(sc[0]), path, mg->childPath("C"), "rows");
        const Eigen::Index nx = refs.nx.n, nu = std::max<Eigen::Index>(refs.nu.n, 0),
                           ny = std::max<Eigen::Index>(refs.ny.n, 0);
        checkShape(*mg, "A", nx, nx, "A is [n_x, n_x]");
        checkShape(*mg, "B", nx, nu, "B is [n_x, n_u]");
        checkShape(*mg, "C", ny, nx, "C is [n_y, n_x]");
        checkShape(*mg, "D", ny, nu, "D is [n_y, n_u]");
        if (mg->exists("R")) checkShape(*mg, "R", nx, nu, "R is [n_x, n_u]");
        if (mg->exists("P")) checkShape(*mg, "P", ny, nu, "P is [n_y, n_u]");
      }
      info_.points.push_back(std::move(pi));
    }
    // Grid: sorted (lexicographically) without duplicates, in stored order.
    for (std::size_t i = 1; i < info_.points.size(); ++i) {
      const auto& a = info_.points[i - 1];
      const auto& b = info_.points[i];
      bool less = false, equal = true;
      for (Eigen::Index c = 0; c < a.rho.size() && equal; ++c) {
        if (a.rho(c) != b.rho(c)) {
          equal = false;
          less = a.rho(c) < b.rho(c);
        }
      }
      if (equal)
        throw FileError(path, "points/" + b.id,
                        "duplicate grid value rho = " + vecString(b.rho) + " (same as points/" + a.id + ")");
      if (!less)
        throw FileError(path, "points/" + b.id,
                        "grid not sorted: rho = " + vecString(b.rho) + " comes after points/" + a.id +
                            " rho = " + vecString(a.rho));
    }
  }
  if (auto sw = root.groupIfExists("sweeps")) {
    for (const auto& n : sw->children()) {
      if (!sw->isGroup(n)) throw FileError(path, sw->childPath(n), "is not a group");
      info_.sweeps.push_back(inspectRun(sw->group(n), n, refs, true));
    }
  }
  if (info_.points.empty() && info_.sweeps.empty())
    throw FileError(path, "points", "no grid points and no sweeps");
  info_.nx = std::max<Eigen::Index>(refs.nx.n, 0);
  info_.nu = std::max<Eigen::Index>(refs.nu.n, 0);
  info_.ny = std::max<Eigen::Index>(refs.ny.n, 0);
  info_.nrho = std::max<Eigen::Index>(refs.nrho.n, 0);
}

const PointInfo& DatasetReader::point(const std::string& id) const {
  for (const auto& p : info_.points)
    if (p.id == id) return p;
  throw FileError(path_, "points/" + id, "no such grid point");
}

const RunInfo& DatasetReader::run(const std::string& point_id, const std::string& run_name) const {
  for (const auto& r : point(point_id).runs)
    if (r.name == run_name) return r;
  throw FileError(path_, "points/" + point_id + "/runs/" + run_name, "no such run");
}

void DatasetReader::readSamples(const RunInfo& run, char signal, Eigen::Index first, Eigen::Index count,
                                Eigen::Ref<Eigen::MatrixXd> out) const {
  const std::string name = signal == 'r' ? "rho" : std::string(1, signal);
  const h5::DataSet d = h5_->root().dataset(run.path + "/" + name);
  d.readRows(static_cast<hsize_t>(first), static_cast<hsize_t>(count), out);
  internal::throwIfNonFinite(out, path_, run.path + "/" + name, first);
}

Eigen::MatrixXd DatasetReader::readSamples(const RunInfo& run, char signal, Eigen::Index first,
                                           Eigen::Index count) const {
  const Eigen::Index n = signal == 'x'   ? info_.nx
                         : signal == 'u' ? info_.nu
                         : signal == 'y' ? info_.ny
                                         : info_.nrho;
  checkMemoryEstimate(doubleArrayBytes(double(n), double(count)), path_ + ": " + run.path + "/" + signal,
                      std::to_string(count) + " samples x " + std::to_string(n) + " of doubles");
  Eigen::MatrixXd out(n, count);
  readSamples(run, signal, first, count, out);
  return out;
}

Eigen::MatrixXd DatasetReader::readStateRows(const RunInfo& run, Eigen::Index first,
                                             Eigen::Index count) const {
  if (!run.has_x) throw FileError(path_, run.path + "/x", "missing (the run has no states)");
  const h5::DataSet d = h5_->root().dataset(run.path + "/x");
  Eigen::MatrixXd out(count, run.samples);
  d.readColumns(static_cast<hsize_t>(first), static_cast<hsize_t>(count), out);
  if (!out.allFinite())
    for (Eigen::Index k = 0; k < out.cols(); ++k)
      for (Eigen::Index i = 0; i < out.rows(); ++i)
        if (!std::isfinite(out(i, k)))
          throw FileError(path_, run.path + "/x",
                          std::string(std::isnan(out(i, k)) ? "NaN" : "Inf") + " at sample " +
                              std::to_string(k) + ", column " + std::to_string(first + i) + " (row " +
                              std::to_string(k) + " of the [T+1, n] array)");
  return out;
}

Trajectory DatasetReader::readRun(const RunInfo& run, bool states) const {
  Trajectory t;
  t.name = run.name;
  t.role = run.role;
  t.channel = run.channel;
  t.amplitude = run.amplitude;
  const h5::Group g = h5_->root().group(run.path);
  auto readSig = [&](const char* s, Eigen::MatrixXd& dst) {
    dst = g.dataset(s).read(h5::Layout::time_major);
    internal::throwIfNonFinite(dst, path_, run.path + "/" + s, 0);
  };
  if (run.has_x && states) readSig("x", t.x);
  if (run.has_u) readSig("u", t.u);
  if (run.has_y) readSig("y", t.y);
  if (run.has_rho) readSig("rho", t.rho);
  // Absent signals keep the sample count with zero channels so that sizes stay consistent.
  if (!run.has_u) t.u.resize(0, run.samples);
  if (!run.has_y) t.y.resize(0, run.samples);
  if (!run.has_x || !states) t.x.resize(0, run.samples);
  return t;
}

LinearModel DatasetReader::readModel(const PointInfo& point) const {
  if (!point.has_model) throw FileError(path_, "points/" + point.id + "/model", "missing group");
  const h5::Group g = h5_->root().group("points/" + point.id + "/model");
  LinearModel m;
  auto readM = [&](const char* s, Eigen::MatrixXd& dst) {
    dst = g.dataset(s).read(h5::Layout::natural);
    internal::throwIfNonFinite(dst, path_, g.childPath(s), 0, false);
  };
  readM("A", m.A);
  readM("B", m.B);
  readM("C", m.C);
  readM("D", m.D);
  if (g.exists("R")) readM("R", m.R);
  if (g.exists("P")) readM("P", m.P);
  return m;
}

void DatasetReader::checkFinite(std::size_t chunk_bytes, const Progress& progress) const {
  std::vector<const RunInfo*> all;
  for (const auto& p : info_.points)
    for (const auto& r : p.runs) all.push_back(&r);
  for (const auto& r : info_.sweeps) all.push_back(&r);
  std::size_t done = 0;
  for (const RunInfo* r : all) {
    for (char s : {'x', 'u', 'y', 'r'}) {
      const bool has = s == 'x' ? r->has_x : s == 'u' ? r->has_u : s == 'y' ? r->has_y : r->has_rho;
      const Eigen::Index n = s == 'x' ? info_.nx : s == 'u' ? info_.nu : s == 'y' ? info_.ny : info_.nrho;
      if (!has || n == 0) continue;
      const Eigen::Index step = std::max<Eigen::Index>(
          1, static_cast<Eigen::Index>(chunk_bytes / (sizeof(double) * static_cast<std::size_t>(n))));
      Eigen::MatrixXd buf(n, std::min(step, r->samples));
      for (Eigen::Index k = 0; k < r->samples; k += step) {
        const Eigen::Index c = std::min(step, r->samples - k);
        readSamples(*r, s, k, c, buf.leftCols(c));
      }
    }
    reportProgress(progress, "NaN/Inf check", ++done, all.size());
  }
  for (const auto& p : info_.points)
    if (p.has_model) readModel(p);
}

}  // namespace snaprom
