#pragma once
// The C++ objects behind snaprom.Model: a model file's content (LPV model or aDMDc/DMDc bank) plus the
// fit's diagnostics when it was fitted in this session.
#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "core/dataset.h"
#include "io/dataset_file.h"
#include "lpv/model_file.h"
#include "rom/rom_common.h"

namespace snaprom::python {

struct Model {
  ModelFileContent content;
  std::optional<RomResult> result;  // fitted in this session
  std::string file;                 // loaded from / last saved to ("" when in memory only)
  std::string summary_text;         // extra summary of reduce()
  bool isBank() const;
};

using ModelPtr = std::shared_ptr<Model>;

// Dataset argument of fit / compare / reduce: a snaprom.Dataset or a path.
struct DatasetArg {
  std::shared_ptr<const Dataset> dataset;
  std::string path;  // when given as a path
  std::string name() const { return path.empty() ? std::string("dataset") : path; }
};

// A DatasetArg from a snaprom.Dataset or a path (os.PathLike); materialize() reads a path.
DatasetArg toDatasetArg(const pybind11::object& obj);
std::shared_ptr<const Dataset> materialize(const DatasetArg& d, const ReadOptions& ro = {});

}  // namespace snaprom::python
