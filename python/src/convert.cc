#include "convert.h"

#include <mutex>

namespace snaprom::python {

namespace {

// The Python exception classes (translator targets; a translator cannot capture).
PyObject* g_error = nullptr;
PyObject* g_input = nullptr;
PyObject* g_file = nullptr;
PyObject* g_option = nullptr;
PyObject* g_numerical = nullptr;

std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

TimeMajor timeMajor(const py::handle& obj, const std::string& what, Eigen::Index n, bool allow_1d) {
  TimeMajor t;
  if (obj.is_none()) throw InputError(what + ": missing (None)");
  t.array = CArray::ensure(obj);
  if (!t.array) {
    PyErr_Clear();
    throw InputError(what + ": not convertible to a float64 array");
  }
  const py::ssize_t nd = t.array.ndim();
  Eigen::Index rows = 0, cols = 0;
  if (nd == 2) {
    rows = t.array.shape(1);
    cols = t.array.shape(0);
  } else if (nd == 1 && allow_1d && (n == 1 || n < 0)) {
    rows = 1;
    cols = t.array.shape(0);
  } else {
    throw InputError(what + ": shape " + shapeOf(t.array) + ", expected time-major (T, " +
                     (n < 0 ? std::string("n") : std::to_string(n)) + ")" + (n == 1 ? " or (T,)" : ""));
  }
  if (n >= 0 && rows != n)
    throw InputError(what + ": shape " + shapeOf(t.array) + ", expected (T, " + std::to_string(n) + ")");
  new (&t.map) ConstMap(t.array.data(), rows, cols);
  return t;
}

py::array toTimeMajor(Eigen::MatrixXd&& m) {
  auto* p = new Eigen::MatrixXd(std::move(m));
  py::capsule owner(p, [](void* q) { delete static_cast<Eigen::MatrixXd*>(q); });
  const auto s = static_cast<py::ssize_t>(sizeof(double));
  return py::array_t<double>({static_cast<py::ssize_t>(p->cols()), static_cast<py::ssize_t>(p->rows())},
                             {s * static_cast<py::ssize_t>(p->rows()), s}, p->data(), owner);
}

py::array toTimeMajor(const Eigen::MatrixXd& m) {
  return toTimeMajor(Eigen::MatrixXd(m));
}

void emitWarnings(const Warnings& w, const std::string& where) {
  if (w.empty()) return;
  const py::object cat = py::module_::import("snaprom._snaprom").attr("SnapromWarning");
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const auto& x : w) warn(where + ": [" + x.code + "] " + x.message, cat, 2);
}

py::list warningsList(const Warnings& w) {
  py::list l;
  for (const auto& x : w) {
    py::dict d;
    d["code"] = x.code;
    d["message"] = x.message;
    l.append(d);
  }
  return l;
}

py::dict timingsDict(const Timings& t) {
  py::dict d;
  for (const auto& [name, secs] : t) d[py::str(name)] = secs;
  return d;
}

struct ProgressBridge::State {
  py::object callback;
  std::mutex mutex;
  bool raised = false;
  py::object type, value, trace;
  ~State() {
    py::gil_scoped_acquire gil;
    callback = py::object();
    type = value = trace = py::object();
  }
};

ProgressBridge::ProgressBridge(py::object callback) : state_(std::make_shared<State>()) {
  if (!callback.is_none() && !PyCallable_Check(callback.ptr()))
    throw InputError("progress: expected a callable (stage, done, total) or None");
  state_->callback = std::move(callback);
}

Progress ProgressBridge::progress() const {
  if (state_->callback.is_none()) {
    // Still let Ctrl-C stop long work.
    auto st = state_;
    return [st](const std::string&, std::size_t, std::size_t) {
      std::lock_guard<std::mutex> lock(st->mutex);
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) {
        py::error_already_set e;
        st->raised = true;
        st->type = e.type();
        st->value = e.value();
        st->trace = e.trace();
        throw Error("interrupted");
      }
    };
  }
  auto st = state_;
  return [st](const std::string& stage, std::size_t done, std::size_t total) {
    std::lock_guard<std::mutex> lock(st->mutex);
    if (st->raised) throw Error("stopped by the progress callback");
    py::gil_scoped_acquire gil;
    try {
      st->callback(stage, done, total);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    } catch (py::error_already_set& e) {
      st->raised = true;
      st->type = e.type();
      st->value = e.value();
      st->trace = e.trace();
      throw Error("stopped by the progress callback");
    }
  };
}

bool ProgressBridge::raised() const {
  return state_->raised;
}

void ProgressBridge::rethrow() const {
  if (!state_->raised) return;
  py::gil_scoped_acquire gil;
  PyErr_Restore(state_->type.inc_ref().ptr(), state_->value.inc_ref().ptr(), state_->trace.inc_ref().ptr());
  throw py::error_already_set();
}

void registerExceptions(py::module_& m) {
  auto make = [&](const char* name, py::tuple bases, const char* doc) {
    PyObject* e =
        PyErr_NewExceptionWithDoc((std::string("snaprom.") + name).c_str(), doc, bases.ptr(), nullptr);
    if (!e) throw py::error_already_set();
    py::object o = py::reinterpret_steal<py::object>(e);
    m.attr(name) = o;
    return o;
  };
  const py::object error = make("Error", py::make_tuple(py::handle(PyExc_RuntimeError)),
                                "Base of every error of the snaprom library (snaprom::Error).");
  const py::object input = make("InputError", py::make_tuple(error, py::handle(PyExc_ValueError)),
                                "The caller's input is wrong (file, option, dimension, value).");
  const py::object file = make("FileError", py::make_tuple(input),
                               "A file cannot be read or written, or violates the format; .file and .path "
                               "name the file and the dataset path inside it.");
  const py::object option =
      make("OptionError", py::make_tuple(input), "An option breaks a rule: '<field> = <value>: <rule>'.");
  const py::object numerical =
      make("NumericalError", py::make_tuple(error, py::handle(PyExc_ArithmeticError)),
           "A numerical method could not produce a usable result.");
  make("SnapromWarning", py::make_tuple(py::handle(PyExc_UserWarning)),
       "Numerically doubtful outcomes the library reports as warnings in its results.");
  // Kept alive for the life of the interpreter (the translator outlives the module object).
  g_error = error.inc_ref().ptr();
  g_input = input.inc_ref().ptr();
  g_file = file.inc_ref().ptr();
  g_option = option.inc_ref().ptr();
  g_numerical = numerical.inc_ref().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileError& e) {
      py::object ex = py::reinterpret_borrow<py::object>(g_file)(e.what());
      ex.attr("file") = e.file();
      ex.attr("path") = e.path();
      PyErr_SetObject(g_file, ex.ptr());
    } catch (const OptionError& e) {
      PyErr_SetString(g_option, e.what());
    } catch (const InputError& e) {
      PyErr_SetString(g_input, e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(g_numerical, e.what());
    } catch (const Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
}

}  // namespace snaprom::python
