#include "core/trajectory.h"

#include "core/error.h"

namespace snaprom {

const char* toString(RunRole role) {
  switch (role) {
    case RunRole::training:
      return "training";
    case RunRole::validation:
      return "validation";
    case RunRole::impulse:
      return "impulse";
    case RunRole::adjoint:
      return "adjoint";
    case RunRole::initial_state:
      return "initial_state";
  }
  return "training";
}

RunRole runRoleFromString(const std::string& s) {
  if (s == "training") return RunRole::training;
  if (s == "validation") return RunRole::validation;
  if (s == "impulse") return RunRole::impulse;
  if (s == "adjoint") return RunRole::adjoint;
  if (s == "initial_state") return RunRole::initial_state;
  throw InputError("run role '" + s +
                   "' unknown; expected training, validation, impulse, adjoint or initial_state");
}

}  // namespace snaprom
