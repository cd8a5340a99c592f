#pragma once
// Glue of the Python module: time-major NumPy arrays <-> column-major Eigen (no copy where the layout
// allows: a C-ordered (T, n) array is an n × T column-major matrix), the project's exception hierarchy
// as Python exception classes, progress callbacks that hold the GIL, and warnings.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Dense>
#include <memory>
#include <string>

#include "core/diagnostics.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/threading.h"

namespace snaprom::python {

namespace py = pybind11;

using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using ConstMap = Eigen::Map<const Eigen::MatrixXd>;

// A (T, n) array (or (T,) when `n` is 1 and `allow_1d`) as an n × T column-major view of its buffer
// (no copy for C-ordered float64 input; forcecast copies anything else once). `n` < 0: any width.
// Throws InputError naming `what`, the shape and the expected one.
struct TimeMajor {
  CArray array;
  ConstMap map{nullptr, 0, 0};
};
TimeMajor timeMajor(const py::handle& obj, const std::string& what, Eigen::Index n, bool allow_1d = true);

// n × T column-major matrix -> (T, n) C-ordered array owning the matrix (moved, not copied).
py::array toTimeMajor(Eigen::MatrixXd&& m);
py::array toTimeMajor(const Eigen::MatrixXd& m);

// Emits each warning as snaprom.SnapromWarning (UserWarning), prefixed by `where`.
void emitWarnings(const Warnings& w, const std::string& where);
py::list warningsList(const Warnings& w);
py::dict timingsDict(const Timings& t);

// A library Progress that calls `callback(stage, done, total)` with the GIL held. When the callback
// raises, the Python exception is kept, the library is stopped with an Error, and rethrow() raises the
// original Python exception again after the call returned.
class ProgressBridge {
 public:
  explicit ProgressBridge(py::object callback);
  Progress progress() const;
  // Call after the library call (with the GIL held): raises the callback's exception if it raised.
  void rethrow() const;
  bool raised() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
};

// Library work called from Python: without the GIL, and under the library's threading policy
// (core/threading.h: BLAS on one thread while OpenMP runs; the host's own OpenBLAS threading, e.g.
// NumPy's, is restored when the call returns).
struct ComputeScope {
  py::gil_scoped_release release;
  SerialBlas serial;
};

// Runs f() in a ComputeScope and restores the bridge's exception afterwards.
template <typename F>
auto withoutGil(const ProgressBridge& bridge, F&& f) -> decltype(f()) {
  try {
    const ComputeScope compute;
    return f();
  } catch (const snaprom::Error&) {
    bridge.rethrow();  // the callback's own exception takes precedence
    throw;
  }
}

void registerExceptions(py::module_& m);

// Module parts.
void bindDataset(py::module_& m);
void bindModel(py::module_& m);
void bindStudies(py::module_& m);
void bindReduce(py::module_& m);

}  // namespace snaprom::python
