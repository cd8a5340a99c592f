#pragma once
// Model files (docs/design.md §2.3): the HDF5 form of an LpvModel, and of the aDMDc bank (which has no
// common reduced state and is therefore not an LpvModel).
//
//   /            attrs format = "snaprom-model", version = 1, kind ("lpv" | "bank"), method,
//                order (n_z), dt, algebraic (h5py-style bool), interpolation, out_of_grid,
//                created_by, options (JSON string), n_u, n_y, n_x (0 when unknown)
//                input_names, input_units [n_u], output_names, output_units [n_y] (strings),
//                output_range [n_y] (the training outputs' peak-to-peak range per channel, largest
//                over the grid points: the scale of relative errors, studies/error_metrics.h), all optional
//   /grid/rho    [n_g, n_rho], attr parameter_names [n_rho], parameter_units [n_rho] (optional)
//   /basis/V     [n_x, n_z]                                     optional
//   /points/<id> attrs index (grid index), rho [n_rho], one float attribute per diagnostics entry
//                F [n_z,n_z] G [n_z,n_u] L [n_z,n_u] H [n_y,n_z] D [n_y,n_u] P [n_y,n_u]
//                (L and P are written as zeros when algebraic = false, so readers need no branch;
//                 they are dropped again on read), zbar [n_z] ubar [n_u] ybar [n_y],
//                xbar [n_x], W [n_x,n_z], hsv [*]                optional
//   /bank/<id>   aDMDc bank: attrs index, rho, numeric attributes; one dataset per named array
//                (Uhat [n_x,r], Atilde [r,r], Btilde [r,n_u], Ltilde [r,n_u], output head, trims ...)
//
// `kind` says whether the local models may be interpolated: "lpv" (one reduced state for the whole
// grid) or "bank" (DMDc/aDMDc: every member has its own basis Û_j, so interpolating their matrices
// is meaningless). Files written before the attribute are classified by /bank and the method.
//
// Matrices are stored in their natural [rows, cols] shape as h5py shows them (the io/detail/h5.h layer
// transposes between row-major HDF5 and column-major Eigen). Writes are atomic (temporary file +
// rename); reads validate format, version, shapes and finiteness with FileErrors naming the file,
// the dataset path, the dimension and the value.
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "lpv/lpv_model.h"

namespace snaprom {

// One local model of a bank that is not an LPV model (aDMDc, docs/design.md §5): free-form named arrays.
struct ModelBankEntry {
  std::string id;                                 // group name under /bank ("" → P000, …)
  Eigen::VectorXd rho;                            // n_rho
  std::map<std::string, Eigen::MatrixXd> arrays;  // n × 1 arrays are stored as 1-D datasets
  std::map<std::string, double> attributes;
};

// Everything a model file holds. `lpv.points` is empty for a pure bank file (aDMDc); then the
// root attributes come from `lpv.method`, `lpv.dt`, `lpv.grid`, `lpv.interpolation`, `order`.
// What the channels of a model are, carried from the dataset (optional; empty vectors when unknown).
struct ModelChannels {
  std::vector<std::string> inputs, outputs, input_units, output_units, parameter_units;
  Eigen::VectorXd output_range;  // n_y: the training outputs' range (error scale), empty when unknown
  // Name / unit of input, output or parameter i: the stored one, else "u<i>" / "y<i>" / "" .
  std::string input(std::size_t i) const;
  std::string output(std::size_t i) const;
  static std::string at(const std::vector<std::string>& v, std::size_t i);
};

struct ModelFileContent {
  LpvModel lpv;
  ModelChannels channels;
  std::vector<ModelBankEntry> bank;
  int order = 0;           // n_z; 0 → lpv.nz()
  std::string created_by;  // "" → "snaprom <version>"
  // Root attribute `kind` as read ("lpv" or "bank"); "" for files written before it and for
  // content built in memory, which isBank() then classifies.
  std::string declared_kind;
  bool hasLpv() const { return !lpv.points.empty(); }
  // A bank of independent local models that must not be interpolated: kind = "bank", or without
  // the attribute /bank groups or method dmdc/admdc (docs/design.md §5).
  bool isBank() const;
  int effectiveOrder() const { return order > 0 ? order : static_cast<int>(lpv.nz()); }
};

struct ModelWriteOptions {
  bool write_basis = true;          // /basis/V (false: --no-basis)
  bool write_test_spaces = true;    // /points/<id>/W
  bool write_state_trims = true;    // /points/<id>/xbar
  std::vector<std::string> inputs;  // files that must not be overwritten (e.g. the dataset)
};

// Throws InputError for an invalid model (LpvModel::validate) and FileError on I/O failure.
void writeModelFile(const ModelFileContent& content, const std::string& path,
                    const ModelWriteOptions& options = {});
void writeModelFile(const LpvModel& model, const std::string& path, const ModelWriteOptions& options = {});

// Reads and validates. Throws FileError naming file / object / dimension / value.
ModelFileContent readModelFileContent(const std::string& path);
// The LPV model only; FileError when the file holds an aDMDc/DMDc bank (isBank()).
LpvModel readModelFile(const std::string& path);

}  // namespace snaprom

namespace snaprom {
// The root attribute `format` of an HDF5 file ("snaprom-model", "snaprom-dataset", "" when absent).
// Throws FileError when the file cannot be opened as HDF5.
std::string fileFormat(const std::string& path);
}  // namespace snaprom
