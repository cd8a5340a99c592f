#pragma once
// In-memory form of a dataset file (docs/design.md §2.2): grid points with their runs, trims and (optional)
// exact linear operators, plus parameter-varying sweeps. io/dataset_file.h reads and writes it;
// solvers/ and importers build it.
#include <Eigen/Dense>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/linear_model.h"
#include "core/snapshot_set.h"
#include "core/trajectory.h"

namespace snaprom {

struct GridPoint {
  std::string id;                // group name under /points, e.g. "P000"
  Eigen::VectorXd rho;           // n_rho
  std::optional<Trim> trim;      // trim/x, trim/u, trim/y when stored
  std::vector<Trajectory> runs;  // /points/<id>/runs/<name>
  std::optional<LinearModel> model;
  std::map<std::string, std::string> attributes;  // extra string attributes (free-form)

  // Runs with the given role, in file order.
  std::vector<const Trajectory*> runsWithRole(RunRole role) const;
};

struct Channels {
  std::vector<std::string> states, inputs, outputs;  // names (may be empty)
  std::vector<std::string> state_units, input_units, output_units;
  std::vector<std::string> parameter_units;  // n_rho (e.g. "m/s"), may be empty
};

struct Dataset {
  double dt = 0.0;                           // sample time; 0 means continuous-time models only
  std::vector<std::string> parameter_names;  // n_rho
  Channels channels;
  std::vector<GridPoint> points;                  // sorted by rho
  std::vector<Trajectory> sweeps;                 // parameter-varying runs (Trajectory::rho filled)
  std::map<std::string, std::string> attributes;  // extra root attributes (e.g. created_by, config)

  Eigen::Index nx() const;  // from the first point having states (0 if none)
  Eigen::Index nu() const;
  Eigen::Index ny() const;
  // The grid of all points (throws InputError when unsorted / duplicated).
  Grid grid() const;
};

}  // namespace snaprom
