// `snaprom export M.h5 --format {json,c-header,mat} [-o FILE]`: the model file's content as JSON
// (same structure as the HDF5 file), as a C header of static const double arrays, or as a MATLAB /
// Octave .mat file for matlab/snaprom_lpv_simulate.m (lpv/model_export.h). Without -o the JSON and
// the C header go to stdout; the binary .mat needs -o. DMDc/aDMDc banks are refused by the C header
// and the .mat export (their local models must not be interpolated).
#include <fstream>
#include <iostream>

#include "command.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "lpv/model_export.h"
#include "lpv/model_file.h"

namespace snaprom::cli {
namespace {

struct Args {
  std::string model, format, output, prefix = "snaprom";
  bool no_basis = false, with_basis = false, with_state_trims = false;
};

Runner setup(CLI::App& sub, Context& /*ctx*/) {
  auto a = std::make_shared<Args>();
  sub.add_option("model", a->model, "model file (.h5)")->required();
  sub.add_option("--format", a->format, "json, c-header or mat (MATLAB/Octave, MAT v5)")
      ->required()
      ->check(CLI::IsMember({"json", "c-header", "mat"}));
  sub.add_option("-o,--output", a->output, "output file (default: stdout)");
  sub.add_option("--prefix", a->prefix, "c-header: identifier prefix of macros and arrays");
  sub.add_flag("--no-basis", a->no_basis, "json, mat: leave out basis/V and the test spaces W");
  sub.add_flag("--with-basis", a->with_basis, "c-header: include V [n_x][n_z]");
  sub.add_flag("--with-state-trims", a->with_state_trims, "c-header: include xbar [n_g][n_x]");
  return [a]() {
    if (!a->output.empty()) checkOutputPath(a->output, {a->model});
    if (a->format == "mat" && a->output.empty())
      throw OptionError("output", "\"\"", "--format mat writes a binary file: give -o M.mat");
    const ModelFileContent c = readModelFileContent(a->model);
    if (a->format == "mat") {
      MatExportOptions o;
      o.include_basis = o.include_test_spaces = !a->no_basis;
      o.source = a->model;
      o.inputs = {a->model};
      writeModelMatFile(c, a->output, o);
      return 0;
    }
    std::string text;
    if (a->format == "json") {
      JsonExportOptions o;
      o.include_basis = o.include_test_spaces = !a->no_basis;
      text = modelToJson(c, o).dump(1) + "\n";
    } else {
      CHeaderOptions o;
      o.prefix = a->prefix;
      o.include_basis = a->with_basis;
      o.include_state_trims = a->with_state_trims;
      o.source = a->model;
      text = modelToCHeader(c, o);
    }
    if (a->output.empty()) {
      std::cout << text;
      return 0;
    }
    AtomicFile out(a->output, {a->model});
    {
      std::ofstream f(out.tempPath(), std::ios::binary);
      f << text;
      f.close();
      if (!f) throw FileError(a->output, "", "cannot write");
    }
    out.commit();
    return 0;
  };
}

Registrar reg("export", "export a model file as JSON, as a C header for embedded MPC, or as a .mat file",
              setup);

}  // namespace
}  // namespace snaprom::cli
