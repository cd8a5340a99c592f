#include "io/dataset_file.h"

#include <cmath>
#include <set>
#include <sstream>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset_reader.h"
#include "io/detail/h5.h"

namespace snaprom {

void WriteOptions::validate() const {
  if (compression < 0 || compression > 9)
    throw OptionError("compression", std::to_string(compression), "must be in 0..9");
  if (chunk_rows < 0)
    throw OptionError("chunk_rows", std::to_string(chunk_rows), "must be >= 0 (0 = automatic)");
}

namespace {

std::string pointId(const GridPoint& p, std::size_t i) {
  if (!p.id.empty()) return p.id;
  char buf[32];
  std::snprintf(buf, sizeof buf, "P%03zu", i);
  return buf;
}

std::string runName(const Trajectory& t, std::size_t i, const char* prefix) {
  return t.name.empty() ? prefix + std::to_string(i) : t.name;
}

void checkName(const std::string& name, const std::string& where) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
    throw InputError(where + ": name '" + name + "' is not a valid HDF5 group name (no '/', not empty)");
}

struct MemRef {
  explicit MemRef(const char* nm) : name(nm) {}
  const char* name;
  Eigen::Index n = -1;
  std::string source;
  void check(Eigen::Index v, const std::string& path, const char* unit) {
    if (n < 0) {
      n = v;
      source = path;
    } else if (v != n) {
      throw InputError(path + ": " + std::to_string(v) + " " + unit + ", expected " + std::to_string(n) +
                       " (" + name + " from " + source + ")");
    }
  }
};

void finite(const Eigen::MatrixXd& M, const std::string& path, bool time_major) {
  try {
    internal::throwIfNonFinite(M, "", path, 0, time_major);
  } catch (const FileError& e) {
    throw InputError(e.what());
  }
}

void checkRun(const Trajectory& t, const std::string& path, MemRef& nx, MemRef& nu, MemRef& ny, MemRef& nrho,
              bool sweep) {
  Eigen::Index samples = -1;
  std::string first;
  auto sig = [&](const Eigen::MatrixXd& M, const char* s, MemRef& ref, const char* unit) {
    if (M.rows() == 0) return;
    const std::string p = path + "/" + s;
    ref.check(M.rows(), p, unit);
    if (samples < 0) {
      samples = M.cols();
      first = s;
    } else if (M.cols() != samples) {
      throw InputError(p + ": " + std::to_string(M.cols()) + " samples, expected " + std::to_string(samples) +
                       " (as " + path + "/" + first + ")");
    }
    finite(M, p, true);
  };
  sig(t.x, "x", nx, "states");
  sig(t.u, "u", nu, "inputs");
  sig(t.y, "y", ny, "outputs");
  if (sweep) {
    if (t.rho.rows() == 0) throw InputError(path + "/rho: missing (a sweep needs rho [T+1, n_rho])");
    sig(t.rho, "rho", nrho, "parameters");
  }
  if (samples <= 0) throw InputError(path + ": empty run (0 samples)");
}

void checkModelShape(const Eigen::MatrixXd& M, Eigen::Index r, Eigen::Index c, const std::string& p) {
  if (M.rows() != r || M.cols() != c)
    throw InputError(p + ": shape [" + std::to_string(M.rows()) + ", " + std::to_string(M.cols()) +
                     "], expected [" + std::to_string(r) + ", " + std::to_string(c) + "]");
  finite(M, p, false);
}

}  // namespace

void validateDataset(const Dataset& d, const std::string& what) {
  const std::string w = what.empty() ? "" : what + ": ";
  try {
    if (!std::isfinite(d.dt) || d.dt < 0)
      throw InputError("dt = " + std::to_string(d.dt) + ": must be finite and >= 0");
    if (d.points.empty() && d.sweeps.empty()) throw InputError("points: no grid points and no sweeps");
    MemRef nx{"n_x"}, nu{"n_u"}, ny{"n_y"}, nrho{"n_rho"};
    if (!d.channels.states.empty())
      nx.check(static_cast<Eigen::Index>(d.channels.states.size()), "channels/states", "");
    if (!d.channels.inputs.empty())
      nu.check(static_cast<Eigen::Index>(d.channels.inputs.size()), "channels/inputs", "");
    if (!d.channels.outputs.empty())
      ny.check(static_cast<Eigen::Index>(d.channels.outputs.size()), "channels/outputs", "");
    if (!d.parameter_names.empty())
      nrho.check(static_cast<Eigen::Index>(d.parameter_names.size()), "/ (parameter_names)", "");
    for (const char* k : {"format", "version", "dt", "parameter_names"})
      if (d.attributes.count(k))
        throw InputError(std::string("/: attribute '") + k +
                         "' is reserved; it cannot be an extra attribute");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < d.points.size(); ++i) {
      const GridPoint& p = d.points[i];
      const std::string id = pointId(p, i), pp = "points/" + id;
      checkName(id, pp);
      if (!ids.insert(id).second) throw InputError(pp + ": duplicate point id");
      if (p.attributes.count("rho"))
        throw InputError(pp + ": attribute 'rho' is reserved; it cannot be an extra attribute");
      nrho.check(p.rho.size(), pp + "@rho", "entries");
      if (!p.rho.allFinite()) throw InputError(pp + ": rho is not finite");
      std::set<std::string> names;
      for (std::size_t k = 0; k < p.runs.size(); ++k) {
        const std::string rn = runName(p.runs[k], k, "run"), rp = pp + "/runs/" + rn;
        checkName(rn, rp);
        if (!names.insert(rn).second) throw InputError(rp + ": duplicate run name");
        checkRun(p.runs[k], rp, nx, nu, ny, nrho, false);
      }
      if (p.trim) {
        if (p.trim->x.size()) nx.check(p.trim->x.size(), pp + "/trim/x", "entries");
        if (p.trim->u.size()) nu.check(p.trim->u.size(), pp + "/trim/u", "entries");
        if (p.trim->y.size()) ny.check(p.trim->y.size(), pp + "/trim/y", "entries");
        finite(p.trim->x, pp + "/trim/x", false);
        finite(p.trim->u, pp + "/trim/u", false);
        finite(p.trim->y, pp + "/trim/y", false);
      }
      if (p.model) {
        const LinearModel& m = *p.model;
        const std::string mp = pp + "/model/";
        nx.check(m.A.rows(), mp + "A", "rows");
        nu.check(m.B.cols(), mp + "B", "columns");
        ny.check(m.C.rows(), mp + "C", "rows");
        checkModelShape(m.A, nx.n, nx.n, mp + "A");
        checkModelShape(m.B, nx.n, nu.n, mp + "B");
        checkModelShape(m.C, ny.n, nx.n, mp + "C");
        checkModelShape(m.D, ny.n, nu.n, mp + "D");
        if (m.R.size()) checkModelShape(m.R, nx.n, nu.n, mp + "R");
        if (m.P.size()) checkModelShape(m.P, ny.n, nu.n, mp + "P");
      }
    }
    for (std::size_t i = 1; i < d.points.size(); ++i) {
      const auto& a = d.points[i - 1].rho;
      const auto& b = d.points[i].rho;
      int cmp = 0;
      for (Eigen::Index c = 0; c < a.size() && cmp == 0; ++c) cmp = a(c) < b(c) ? -1 : (a(c) > b(c) ? 1 : 0);
      std::ostringstream os;
      os << "points/" << pointId(d.points[i], i) << ": rho = [" << b.transpose() << "]";
      if (cmp == 0)
        throw InputError(os.str() + ": duplicate grid value (as points/" + pointId(d.points[i - 1], i - 1) +
                         ")");
      if (cmp > 0)
        throw InputError(os.str() + ": grid not sorted (comes after points/" +
                         pointId(d.points[i - 1], i - 1) + ")");
    }
    std::set<std::string> sweeps;
    for (std::size_t k = 0; k < d.sweeps.size(); ++k) {
      const std::string sn = runName(d.sweeps[k], k, "sweep"), sp = "sweeps/" + sn;
      checkName(sn, sp);
      if (!sweeps.insert(sn).second) throw InputError(sp + ": duplicate sweep name");
      checkRun(d.sweeps[k], sp, nx, nu, ny, nrho, true);
    }
  } catch (const InputError& e) {
    throw InputError(w + e.what());
  }
}

namespace {

struct Writer {
  h5::WriteMatrixOptions mopt;
  const Progress* progress;
  std::size_t done = 0, total = 0;

  void tick() { reportProgress(*progress, "writing dataset", ++done, total); }

  void run(const h5::Group& g, const Trajectory& t, bool sweep) {
    g.setAttribute("role", std::string(toString(t.role)));
    if (!sweep) {
      g.setAttribute("channel", t.channel);
      g.setAttribute("amplitude", t.amplitude);
    }
    auto arr = [&](const Eigen::MatrixXd& M, const char* name) {
      if (M.rows() == 0) return;
      g.writeMatrix(name, M, h5::Layout::time_major, mopt);
      tick();
    };
    arr(t.x, "x");
    arr(t.u, "u");
    arr(t.y, "y");
    if (sweep) arr(t.rho, "rho");
  }
};

std::size_t countArrays(const Dataset& d) {
  std::size_t n = 0;
  auto c = [&](const Trajectory& t) {
    n += (t.x.rows() > 0) + (t.u.rows() > 0) + (t.y.rows() > 0) + (t.rho.rows() > 0);
  };
  for (const auto& p : d.points)
    for (const auto& r : p.runs) c(r);
  for (const auto& r : d.sweeps) c(r);
  return n;
}

}  // namespace

void writeDataset(const Dataset& d, const std::string& path, const WriteOptions& options) {
  options.validate();
  AtomicFile out(path, options.inputs);
  if (options.check_data) validateDataset(d, path);
  {
    h5::File f = h5::File::create(out.tempPath());
    const h5::Group root = f.root();
    root.setAttribute("format", "snaprom-dataset");
    root.setAttribute("version", 1);
    root.setAttribute("dt", d.dt);
    if (!d.parameter_names.empty()) root.setAttribute("parameter_names", d.parameter_names);
    for (const auto& [k, v] : d.attributes) root.setAttribute(k, v);
    const Channels& ch = d.channels;
    if (!ch.states.empty() || !ch.inputs.empty() || !ch.outputs.empty() || !ch.state_units.empty() ||
        !ch.input_units.empty() || !ch.output_units.empty() || !ch.parameter_units.empty()) {
      const h5::Group g = root.createGroup("channels");
      auto names = [&](const char* n, const std::vector<std::string>& v) {
        if (!v.empty()) g.writeStrings(n, v);
      };
      names("states", ch.states);
      names("inputs", ch.inputs);
      names("outputs", ch.outputs);
      names("state_units", ch.state_units);
      names("input_units", ch.input_units);
      names("output_units", ch.output_units);
      names("parameter_units", ch.parameter_units);
    }
    Writer w;
    w.mopt.chunk_rows = static_cast<hsize_t>(options.chunk_rows);
    w.mopt.compression = options.compression;
    w.progress = &options.progress;
    w.total = countArrays(d);
    if (!d.points.empty()) {
      const h5::Group points = root.createGroup("points");
      for (std::size_t i = 0; i < d.points.size(); ++i) {
        const GridPoint& p = d.points[i];
        const h5::Group g = points.createGroup(pointId(p, i));
        g.setAttribute("rho", std::vector<double>(p.rho.data(), p.rho.data() + p.rho.size()));
        for (const auto& [k, v] : p.attributes) g.setAttribute(k, v);
        if (p.trim && (p.trim->x.size() || p.trim->u.size() || p.trim->y.size())) {
          const h5::Group t = g.createGroup("trim");
          if (p.trim->x.size()) t.writeVector("x", p.trim->x);
          if (p.trim->u.size()) t.writeVector("u", p.trim->u);
          if (p.trim->y.size()) t.writeVector("y", p.trim->y);
        }
        if (!p.runs.empty()) {
          const h5::Group runs = g.createGroup("runs");
          for (std::size_t k = 0; k < p.runs.size(); ++k)
            w.run(runs.createGroup(runName(p.runs[k], k, "run")), p.runs[k], false);
        }
        if (p.model) {
          const h5::Group m = g.createGroup("model");
          const LinearModel& lm = *p.model;
          m.writeMatrix("A", lm.A, h5::Layout::natural);
          m.writeMatrix("B", lm.B, h5::Layout::natural);
          if (lm.R.size()) m.writeMatrix("R", lm.R, h5::Layout::natural);
          m.writeMatrix("C", lm.C, h5::Layout::natural);
          m.writeMatrix("D", lm.D, h5::Layout::natural);
          if (lm.P.size()) m.writeMatrix("P", lm.P, h5::Layout::natural);
        }
      }
    }
    if (!d.sweeps.empty()) {
      const h5::Group sw = root.createGroup("sweeps");
      for (std::size_t k = 0; k < d.sweeps.size(); ++k)
        w.run(sw.createGroup(runName(d.sweeps[k], k, "sweep")), d.sweeps[k], true);
    }
    f.close();
  }
  out.commit();
}

Dataset readDataset(const std::string& path, const ReadOptions& options) {
  const DatasetReader r(path);
  const DatasetInfo& info = r.info();
  Dataset d;
  d.dt = info.dt;
  d.parameter_names = info.parameter_names;
  d.channels = info.channels;
  d.attributes = info.attributes;
  std::vector<const PointInfo*> selected;
  if (options.points.empty()) {
    for (const auto& p : info.points) selected.push_back(&p);
  } else {
    for (const auto& p : info.points)
      for (const auto& id : options.points)
        if (p.id == id) selected.push_back(&p);
    for (const auto& id : options.points) r.point(id);  // throws for unknown ids
  }
  for (const PointInfo* pi : selected) {
    GridPoint g;
    g.id = pi->id;
    g.rho = pi->rho;
    g.trim = pi->trim;
    g.attributes = pi->attributes;
    for (const auto& run : pi->runs) g.runs.push_back(r.readRun(run, options.states));
    if (options.models && pi->has_model) g.model = r.readModel(*pi);
    d.points.push_back(std::move(g));
  }
  if (options.sweeps)
    for (const auto& s : info.sweeps) d.sweeps.push_back(r.readRun(s, options.states));
  return d;
}

}  // namespace snaprom
