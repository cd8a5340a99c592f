#pragma once
// Channel names, units and the training outputs' range of a dataset file, as stored in the model
// files `fit` writes (lpv/model_file.h) and used as the error scale by `simulate`
// (studies/error_metrics.h). Reads only the outputs y of the runs with `role`.
#include "io/dataset_reader.h"
#include "lpv/model_file.h"
#include "studies/error_metrics.h"

namespace snaprom::cli {

inline ModelChannels modelChannels(const DatasetReader& r, RunRole role = RunRole::training) {
  ModelChannels c;
  const Channels& ch = r.info().channels;
  c.inputs = ch.inputs;
  c.outputs = ch.outputs;
  c.input_units = ch.input_units;
  c.output_units = ch.output_units;
  c.parameter_units = ch.parameter_units;
  for (const auto& p : r.info().points) {
    std::vector<Eigen::MatrixXd> ys;
    for (const auto& run : p.runs)
      if (run.role == role && run.has_y) ys.push_back(r.readSamples(run, 'y', 0, run.samples));
    raiseToPeakToPeak(c.output_range, ys);
  }
  return c;
}

}  // namespace snaprom::cli
