// The compiled part of the `snaprom` Python package (python/snaprom/__init__.py wraps it).
#include "convert.h"

PYBIND11_MODULE(_snaprom, m) {
  m.doc() = "snaprom: data-driven LPV reduced-order models (C++ library bindings)";
  m.attr("__version__") = SNAPROM_VERSION;
  snaprom::python::registerExceptions(m);
  snaprom::python::bindDataset(m);
  snaprom::python::bindModel(m);
  snaprom::python::bindStudies(m);
  snaprom::python::bindReduce(m);
}
