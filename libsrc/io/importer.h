#pragma once
// Importers (docs/design.md §2.4): simulator output in MATLAB .mat (v5 / v7.3), CSV or NPY files → Dataset,
// driven by a JSON mapping (schema in datasets/README.md; example in datasets/import-examples/).
// The mapping names, per grid point and run, the file and variable(s) holding the states, inputs and
// outputs, their orientation, the grid value, trims, channel names and the snapshot conventions
// (trims, output lag; stored as attributes, see io/snapshot_conventions.h). Presets are mappings
// generated in code (flexwingMapping), so they go through the same checks.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/diagnostics.h"
#include "core/progress.h"

namespace snaprom {

struct ImportResult {
  Dataset dataset;
  std::vector<std::string> sources;  // every file read (checkOutputPath refuses to overwrite them)
  Warnings warnings;
  Timings timings;
  std::string summary() const;  // "6 points (V = 30 … 40), n_x = 618, n_u = 6, n_y = 6, 6 runs, 3000 samples"
};

// `mapping` as parsed JSON; relative file names resolve against `base_dir`. `what` names the
// mapping in messages (its file name). Throws InputError / FileError naming the mapping key
// ("points[2].runs[0].outputs.variables[1]"), the file and the variable.
ImportResult importWithMapping(const nlohmann::json& mapping, const std::string& base_dir,
                               const std::string& what = "mapping", const Progress& progress = {});
// Reads the mapping file; relative paths resolve against its folder unless it sets "base_dir".
ImportResult importMappingFile(const std::string& mapping_path, const Progress& progress = {});

// The seed authors' FlexWing files (data/flexwing-naca6418: simOut_V<speed>.mat +
// Snapshot_input_V<speed>.csv, speeds 30, 32, …, 40): n_x = 618, n_u = 6, n_y = 6 (cL, cD, cRoll, cPitch,
// cYaw, bendingModeAmplitude), dt = 0.006, raw 500 samples per speed, and their conventions as attributes
// (state trim = mean of X0, input trim = zero, output trim = first sample, output lag 1).
nlohmann::json flexwingMapping(const std::string& dir);
// Names of the built-in presets ("flexwing").
std::vector<std::string> importPresets();
// Mapping of a preset (throws OptionError for an unknown name).
nlohmann::json presetMapping(const std::string& name, const std::string& dir);

}  // namespace snaprom
