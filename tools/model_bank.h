#pragma once
// The bank file glue moved to the library (rom/admdc_bank_file.h) so that the Python module uses the
// same code; the CLI keeps its names.
#include "rom/admdc_bank_file.h"

namespace snaprom::cli {
using snaprom::bankContent;
using snaprom::bankFromContent;
using snaprom::isBankMethod;
}  // namespace snaprom::cli
