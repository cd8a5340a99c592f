#pragma once
// Input-file checks shared by the readers (issue 20 item 7): the reason a path cannot be read, named
// precisely ("symlink loop", "permission denied", "is a folder", "is a FIFO") instead of "no such file".
#include <string>

namespace snaprom {

// Why `path` cannot be opened for reading: "no such file", "symlink loop (too many levels of symbolic
// links)", "permission denied", "a component of the path is not a folder", ...
std::string missingFileReason(const std::string& path);

// Throws FileError(path, "", reason) unless `path` is (a symlink to) a readable regular file. FIFOs and
// devices are refused: reading them could block forever or never end.
void checkInputFile(const std::string& path);

}  // namespace snaprom
