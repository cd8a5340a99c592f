#pragma once
// Exports of a model file's content (docs/design.md §2.3): JSON with the same content and structure as the
// HDF5 file (matrices as arrays of rows), a C header of `static const double` arrays for
// embedded MPC code (row-major [point][row][col], so `PREFIX_F[j][r][c]` is F_j(r, c)), and a
// MATLAB/Octave .mat file of per-point arrays stacked along the third dimension (F(:,:,j) = F_j),
// read by matlab/snaprom_lpv_simulate.m. The C header and the .mat file are for interpolating
// the local models, so they refuse banks (ModelFileContent::isBank()); the JSON is a plain dump of
// the file (banks included, with its `kind`).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lpv/model_file.h"

namespace snaprom {

struct JsonExportOptions {
  bool include_basis = true;        // basis/V
  bool include_test_spaces = true;  // points/<id>/W
  bool include_state_trims = true;  // points/<id>/xbar
};

nlohmann::ordered_json modelToJson(const ModelFileContent& content, const JsonExportOptions& options = {});

struct CHeaderOptions {
  // Identifier prefix of every macro (upper case) and array (as given); must be a C identifier.
  std::string prefix = "snaprom";
  // n_x-sized data are usually not wanted on a controller; opt in.
  bool include_basis = false;        // PREFIX_V[n_x][n_z]
  bool include_state_trims = false;  // PREFIX_xbar[n_g][n_x]
  std::string source;                // shown in the header comment (e.g. the model file name)
  void validate() const;             // throws OptionError for a prefix that is not a C identifier
};

// Needs an LPV model; throws InputError for a DMDc/aDMDc bank (isBank()).
std::string modelToCHeader(const ModelFileContent& content, const CHeaderOptions& options = {});

// Throws InputError naming `consumer` and `source` (the model file) when `content` is a DMDc/aDMDc
// bank or holds no local models: its matrices must not be interpolated between grid points.
void requireInterpolableModel(const ModelFileContent& content, const std::string& consumer,
                              const std::string& source = "");

struct MatExportOptions {
  bool include_basis = true;        // V [n_x, n_z]
  bool include_test_spaces = true;  // W [n_x, n_z, n_g] (z_0 = W(ρ_0)ᵀ(x_0 − x̄) in MATLAB)
  bool include_state_trims = true;  // xbar [n_x, n_g]
  std::string source;               // the model file, named in errors and stored as `source`
  std::vector<std::string> inputs;  // files the output must not overwrite
};

// Writes the LPV model as top-level MAT v5 variables (layout in libsrc/lpv/README.md), so that
// `S = load('M.mat')` is the struct matlab/snaprom_lpv_simulate.m takes. Written to a temporary
// file and renamed onto `path`. Throws InputError for a bank, FileError on I/O failure.
void writeModelMatFile(const ModelFileContent& content, const std::string& path,
                       const MatExportOptions& options = {});

}  // namespace snaprom
