#include "core/error.h"

namespace snaprom {

namespace {
std::string fileMessage(const std::string& file, const std::string& path, const std::string& what) {
  std::string m = file;
  if (!path.empty()) m += (m.empty() ? "" : ": ") + path;
  if (!m.empty()) m += ": ";
  return m + what;
}
}  // namespace

FileError::FileError(const std::string& file, const std::string& path, const std::string& what)
    : InputError(fileMessage(file, path, what)), file_(file), path_(path) {}

OptionError::OptionError(const std::string& field, const std::string& value, const std::string& rule)
    : InputError(field + " = " + value + ": " + rule) {}

}  // namespace snaprom
