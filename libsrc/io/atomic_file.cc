#include "io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "core/error.h"

namespace snaprom {

namespace fs = std::filesystem;

void checkOutputPath(const std::string& out, const std::vector<std::string>& inputs) {
  if (out.empty()) throw OptionError("output", "\"\"", "an output file name is required");
  std::error_code ec;
  const fs::path abs = fs::absolute(out, ec);
  if (fs::is_directory(abs, ec)) throw FileError(out, "", "is a folder, expected an output file name");
  const fs::path parent = abs.parent_path();
  if (!fs::is_directory(parent, ec))
    throw FileError(out, "", "output folder '" + parent.string() + "' does not exist");
  const fs::path canon_out = fs::weakly_canonical(abs, ec);
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    std::error_code e2;
    const bool same = fs::weakly_canonical(fs::absolute(in, e2), e2) == canon_out ||
                      (fs::exists(in, e2) && fs::exists(abs, e2) && fs::equivalent(in, abs, e2));
    if (same)
      throw FileError(out, "", "output path is the input file '" + in + "'; choose another output name");
  }
}

AtomicFile::AtomicFile(std::string target, const std::vector<std::string>& inputs)
    : target_(std::move(target)) {
  checkOutputPath(target_, inputs);
  temp_ = target_ + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::error_code ec;
  fs::remove(temp_, ec);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(temp_, ec);
    throw FileError(target_, "", "cannot rename the temporary file into place: " + why);
  }
  committed_ = true;
}

}  // namespace snaprom
