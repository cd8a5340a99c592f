#pragma once
// Exports of a model file's content (SPEC §2.3): JSON with the same content and structure as the
// HDF5 file (matrices as arrays of rows), and a C header of `static const double` arrays for
// embedded MPC code (row-major [point][row][col], so `PREFIX_F[j][r][c]` is F_j(r, c)).
#include <nlohmann/json.hpp>
#include <string>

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

// Needs an LPV model (points); throws InputError for a bank-only (aDMDc) file.
std::string modelToCHeader(const ModelFileContent& content, const CHeaderOptions& options = {});

}  // namespace snaprom
