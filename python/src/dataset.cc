// snaprom.Dataset: the in-memory dataset (core/dataset.h) read from / written to dataset files
// (io/dataset_file.h) or built from NumPy arrays. Runs are time-major (T+1, n) like the file.
#include <cstdio>
#include <memory>

#include "convert.h"
#include "io/dataset_file.h"
#include "module_types.h"

namespace snaprom::python {

namespace {

Eigen::MatrixXd copyTimeMajor(const py::handle& obj, const std::string& what, Eigen::Index n) {
  if (obj.is_none()) return Eigen::MatrixXd(n < 0 ? 0 : n, 0);
  return timeMajor(obj, what, n).map;
}

Eigen::VectorXd vectorOf(const py::handle& obj, const std::string& what) {
  const CArray a = CArray::ensure(obj);
  if (!a || a.ndim() > 1) {
    PyErr_Clear();
    throw InputError(what + ": expected a 1-D array of numbers");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.ndim() == 0 ? 1 : a.shape(0));
}

py::object get(const py::dict& d, const char* key) {
  return d.contains(key) ? py::object(d[key]) : py::object(py::none());
}

Trajectory runFromPython(const py::handle& obj, const std::string& what, const std::string& default_name) {
  if (!py::isinstance<py::dict>(obj))
    throw InputError(what + ": a run is a dict with keys u, y (and x, name, role, channel, amplitude, rho)");
  const py::dict d = py::reinterpret_borrow<py::dict>(obj);
  static const char* known[] = {"x", "u", "y", "rho", "name", "role", "channel", "amplitude"};
  for (const auto& kv : d) {
    const std::string k = py::str(kv.first);
    bool ok = false;
    for (const char* q : known) ok = ok || k == q;
    if (!ok)
      throw InputError(what + ": unknown key '" + k +
                       "' (known: x, u, y, rho, name, role, channel, amplitude)");
  }
  Trajectory t;
  t.name = d.contains("name") ? py::str(d["name"]).cast<std::string>() : default_name;
  if (d.contains("role")) t.role = runRoleFromString(py::str(d["role"]));
  if (d.contains("channel")) t.channel = d["channel"].cast<int>();
  if (d.contains("amplitude")) t.amplitude = d["amplitude"].cast<double>();
  const std::string w = what + " '" + t.name + "'";
  t.x = copyTimeMajor(get(d, "x"), w + " x", -1);
  t.u = copyTimeMajor(get(d, "u"), w + " u", -1);
  t.y = copyTimeMajor(get(d, "y"), w + " y", -1);
  if (d.contains("rho")) t.rho = copyTimeMajor(d["rho"], w + " rho", -1);
  return t;
}

std::vector<Trajectory> runsFromPython(const py::handle& obj, const std::string& what) {
  std::vector<Trajectory> out;
  if (py::isinstance<py::dict>(obj) && !py::reinterpret_borrow<py::dict>(obj).contains("u")) {
    for (const auto& kv : py::reinterpret_borrow<py::dict>(obj)) {
      Trajectory t = runFromPython(kv.second, what, py::str(kv.first));
      t.name = py::str(kv.first);
      out.push_back(std::move(t));
    }
  } else if (py::isinstance<py::dict>(obj)) {
    out.push_back(runFromPython(obj, what, "run0"));
  } else {
    int i = 0;
    for (const auto& r : obj) {
      out.push_back(runFromPython(r, what, "run" + std::to_string(i)));
      ++i;
    }
  }
  return out;
}

py::dict runToPython(const Trajectory& t) {
  py::dict d;
  d["name"] = t.name;
  d["role"] = toString(t.role);
  if (t.channel >= 0) d["channel"] = t.channel;
  if (t.amplitude != 0.0) d["amplitude"] = t.amplitude;
  if (t.hasStates()) d["x"] = toTimeMajor(t.x);
  d["u"] = toTimeMajor(t.u);
  d["y"] = toTimeMajor(t.y);
  if (t.rho.size() > 0) d["rho"] = toTimeMajor(t.rho);
  return d;
}

const GridPoint& pointOf(const Dataset& d, const py::object& which) {
  if (py::isinstance<py::int_>(which)) {
    const long j = which.cast<long>();
    if (j < 0 || j >= static_cast<long>(d.points.size()))
      throw InputError("point index " + std::to_string(j) +
                       " out of range (n_g = " + std::to_string(d.points.size()) + ")");
    return d.points[static_cast<std::size_t>(j)];
  }
  const std::string id = py::str(which);
  for (const auto& p : d.points)
    if (p.id == id) return p;
  throw InputError("no grid point '" + id + "'");
}

}  // namespace

std::shared_ptr<Dataset> datasetFromArrays(const py::object& rho, const py::object& runs, double dt,
                                           const py::object& trims, const py::object& parameter_names,
                                           const py::object& states, const py::object& inputs,
                                           const py::object& outputs, const py::object& attributes,
                                           const py::object& sweeps, const py::object& ids) {
  auto d = std::make_shared<Dataset>();
  d->dt = dt;
  const CArray r = CArray::ensure(rho);
  if (!r || r.ndim() < 1 || r.ndim() > 2) {
    PyErr_Clear();
    throw InputError("from_arrays: rho must be (n_g,) or (n_g, n_rho)");
  }
  const Eigen::Index ng = r.shape(0), np = r.ndim() == 2 ? r.shape(1) : 1;
  const py::list runList = py::list(runs);
  if (static_cast<Eigen::Index>(runList.size()) != ng)
    throw InputError("from_arrays: runs has " + std::to_string(runList.size()) + " entries, rho has n_g = " +
                     std::to_string(ng) + " grid points (one list of runs per point)");
  py::list trimList;
  if (!trims.is_none()) {
    trimList = py::list(trims);
    if (static_cast<Eigen::Index>(trimList.size()) != ng)
      throw InputError("from_arrays: trims has " + std::to_string(trimList.size()) +
                       " entries, n_g = " + std::to_string(ng));
  }
  py::list idList;
  if (!ids.is_none()) idList = py::list(ids);
  if (parameter_names.is_none()) {
    for (Eigen::Index c = 0; c < np; ++c)
      d->parameter_names.push_back(np == 1 ? "rho" : "rho" + std::to_string(c));
  } else {
    d->parameter_names = parameter_names.cast<std::vector<std::string>>();
  }
  for (Eigen::Index j = 0; j < ng; ++j) {
    GridPoint p;
    char buf[32];
    std::snprintf(buf, sizeof buf, "P%03ld", static_cast<long>(j));
    p.id = j < static_cast<Eigen::Index>(idList.size()) ? py::str(idList[j]).cast<std::string>() : buf;
    p.rho.resize(np);
    for (Eigen::Index c = 0; c < np; ++c) p.rho(c) = r.data()[j * np + c];
    p.runs = runsFromPython(runList[j], "from_arrays: point " + p.id);
    if (!trims.is_none() && !trimList[j].is_none()) {
      const py::dict t = trimList[j].cast<py::dict>();
      Trim tr;
      if (t.contains("x")) tr.x = vectorOf(t["x"], "trims[" + std::to_string(j) + "]['x']");
      if (t.contains("u")) tr.u = vectorOf(t["u"], "trims[" + std::to_string(j) + "]['u']");
      if (t.contains("y")) tr.y = vectorOf(t["y"], "trims[" + std::to_string(j) + "]['y']");
      p.trim = tr;
    }
    d->points.push_back(std::move(p));
  }
  if (!states.is_none()) d->channels.states = states.cast<std::vector<std::string>>();
  if (!inputs.is_none()) d->channels.inputs = inputs.cast<std::vector<std::string>>();
  if (!outputs.is_none()) d->channels.outputs = outputs.cast<std::vector<std::string>>();
  if (!attributes.is_none())
    for (const auto& kv : attributes.cast<py::dict>())
      d->attributes[std::string(py::str(kv.first))] = std::string(py::str(kv.second));
  if (!sweeps.is_none()) d->sweeps = runsFromPython(sweeps, "from_arrays: sweep");
  d->attributes.emplace("created_by", "snaprom python Dataset.from_arrays");
  validateDataset(*d, "from_arrays");
  return d;
}

void bindDataset(py::module_& m) {
  py::class_<Dataset, std::shared_ptr<Dataset>>(m, "Dataset", R"doc(
A snaprom dataset (datasets/README.md): grid points with their runs (x, u, y time-major (T+1, n)),
trims, optional exact linear models, and parameter-varying sweeps.)doc")
      .def_static("from_arrays", &datasetFromArrays, py::arg("rho"), py::arg("runs"), py::arg("dt"),
                  py::arg("trims") = py::none(), py::arg("parameter_names") = py::none(),
                  py::arg("states") = py::none(), py::arg("inputs") = py::none(),
                  py::arg("outputs") = py::none(), py::arg("attributes") = py::none(),
                  py::arg("sweeps") = py::none(), py::arg("ids") = py::none(),
                  R"doc(
Build a dataset from arrays.

rho: (n_g,) or (n_g, n_rho) parameter values, sorted. runs: one entry per grid point, a list of runs
or a dict name -> run; a run is a dict with 'u' (T+1, n_u), 'y' (T+1, n_y), optional 'x' (T+1, n_x),
'name', 'role' (training, validation, impulse, adjoint, initial_state), 'channel', 'amplitude'.
trims: per point None or a dict with 'x', 'u', 'y' vectors. attributes: root string attributes, e.g.
{'snapshot.state_trim': 'mean'} (see io/snapshot_conventions.h). sweeps: runs with 'rho' (T+1, n_rho).
The dataset is validated as the file writer does (InputError naming the path and value).)doc")
      .def(
          "save",
          [](const Dataset& d, const std::string& path, int compression) {
            WriteOptions wo;
            wo.compression = compression;
            const ComputeScope compute;
            writeDataset(d, path, wo);
          },
          py::arg("path"), py::arg("compression") = 0,
          "Write the dataset file atomically (temp file + rename).")
      .def_readonly("dt", &Dataset::dt)
      .def_readonly("parameter_names", &Dataset::parameter_names)
      .def_property_readonly(
          "grid", [](const Dataset& d) { return Eigen::MatrixXd(d.grid().points()); },
          "(n_g, n_rho) grid point values")
      .def_property_readonly("nx", &Dataset::nx)
      .def_property_readonly("nu", &Dataset::nu)
      .def_property_readonly("ny", &Dataset::ny)
      .def_property_readonly("point_ids",
                             [](const Dataset& d) {
                               std::vector<std::string> v;
                               for (const auto& p : d.points) v.push_back(p.id);
                               return v;
                             })
      .def_property_readonly("inputs", [](const Dataset& d) { return d.channels.inputs; })
      .def_property_readonly("outputs", [](const Dataset& d) { return d.channels.outputs; })
      .def_property_readonly("states", [](const Dataset& d) { return d.channels.states; })
      .def_readonly("attributes", &Dataset::attributes)
      .def(
          "runs",
          [](const Dataset& d, const py::object& point) {
            std::vector<std::string> v;
            for (const auto& t : pointOf(d, point).runs) v.push_back(t.name);
            return v;
          },
          py::arg("point"), "Run names of a grid point (index or id).")
      .def(
          "run",
          [](const Dataset& d, const py::object& point, const std::string& name) {
            const GridPoint& p = pointOf(d, point);
            for (const auto& t : p.runs)
              if (t.name == name) return runToPython(t);
            throw InputError("point " + p.id + " has no run '" + name + "'");
          },
          py::arg("point"), py::arg("name"), "One run as a dict of time-major arrays.")
      .def(
          "trim",
          [](const Dataset& d, const py::object& point) -> py::object {
            const GridPoint& p = pointOf(d, point);
            if (!p.trim) return py::none();
            py::dict t;
            t["x"] = p.trim->x;
            t["u"] = p.trim->u;
            t["y"] = p.trim->y;
            return std::move(t);
          },
          py::arg("point"))
      .def_property_readonly("sweeps",
                             [](const Dataset& d) {
                               std::vector<std::string> v;
                               for (const auto& s : d.sweeps) v.push_back(s.name);
                               return v;
                             })
      .def(
          "sweep",
          [](const Dataset& d, const std::string& name) {
            for (const auto& s : d.sweeps)
              if (s.name == name) return runToPython(s);
            throw InputError("no sweep '" + name + "'");
          },
          py::arg("name"))
      .def("__repr__", [](const Dataset& d) {
        return "<snaprom.Dataset n_g=" + std::to_string(d.points.size()) + " n_x=" + std::to_string(d.nx()) +
               " n_u=" + std::to_string(d.nu()) + " n_y=" + std::to_string(d.ny()) +
               " sweeps=" + std::to_string(d.sweeps.size()) + " dt=" + std::to_string(d.dt) + ">";
      });
  m.def(
      "load_dataset",
      [](const std::string& path) {
        auto d = std::make_shared<Dataset>();
        const ComputeScope compute;
        *d = readDataset(path);
        return d;
      },
      py::arg("path"), "Read and validate a dataset file (FileError names file, dataset path and value).");
}

}  // namespace snaprom::python
