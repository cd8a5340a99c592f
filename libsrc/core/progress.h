#pragma once
// Progress reporting without printing: long-running library calls accept a Progress callback and
// call it with (stage, done, total). tools/ turns it into a progress bar on a terminal.
#include <cstddef>
#include <functional>
#include <string>

namespace snaprom {

using Progress = std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

inline void reportProgress(const Progress& p, const std::string& stage, std::size_t done, std::size_t total) {
  if (p) p(stage, done, total);
}

}  // namespace snaprom
