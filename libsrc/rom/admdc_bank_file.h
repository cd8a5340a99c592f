#pragma once
// The aDMDc / DMDc bank (rom/admdc.h) in a model file (lpv/model_file.h): /bank/<id>/ Uhat [n_x, n_z],
// Atilde = F, Btilde = G, Ltilde = L and the output head H, D, P. The local models themselves are also
// under /points (method dmdc/admdc), which is how the bank's trims and diagnostics are stored; they
// must not be interpolated (no common state, seed 003 Sec. 2.2). Shared by the CLI and the Python
// module so that both read and write banks the same way.
#include <string>

#include "lpv/model_file.h"
#include "rom/admdc.h"

namespace snaprom {

// True for the methods whose model files hold a bank ("admdc", "dmdc").
bool isBankMethod(const std::string& method);

// The file content of a fitted bank (`fit.model` as /points, the members under /bank); `with_basis`
// false leaves out Uhat (no lifted states).
ModelFileContent bankContent(const AdmdcFit& fit, bool with_basis);

// The bank of a dmdc/admdc model file (local models from /points, bases from /bank/<id>/Uhat).
// Throws FileError naming `file` when /points or /bank groups are missing.
AdmdcBank bankFromContent(const ModelFileContent& content, const std::string& file);

}  // namespace snaprom
