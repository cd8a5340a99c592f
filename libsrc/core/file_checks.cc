#include "core/file_checks.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace snaprom {

std::string missingFileReason(const std::string& path) {
  struct stat st;
  if (path.empty()) return "empty file name";
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return "is a folder, expected a file";
    if (S_ISFIFO(st.st_mode)) return "is a FIFO, expected a regular file";
    if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "is a device, expected a regular file";
    if (!S_ISREG(st.st_mode)) return "is not a regular file";
    if (::access(path.c_str(), R_OK) != 0) return "permission denied";
    return "cannot open";
  }
  switch (errno) {
    case ENOENT: {
      struct stat ls;
      if (::lstat(path.c_str(), &ls) == 0 && S_ISLNK(ls.st_mode))
        return "dangling symlink (its target does not exist)";
      return "no such file";
    }
    case ELOOP:
      return "symlink loop (too many levels of symbolic links)";
    case EACCES:
      return "permission denied";
    case ENOTDIR:
      return "a component of the path is not a folder";
    case ENAMETOOLONG:
      return "file name too long";
    default:
      return std::strerror(errno);
  }
}

void checkInputFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || S_ISDIR(st.st_mode))
    throw FileError(path, "", missingFileReason(path));
  if (!S_ISREG(st.st_mode))
    throw FileError(path, "",
                    std::string("is ") +
                        (S_ISFIFO(st.st_mode)  ? "a FIFO"
                         : S_ISCHR(st.st_mode) ? "a character device"
                         : S_ISBLK(st.st_mode) ? "a block device"
                                               : "not a regular file") +
                        ", expected a regular file");
  if (::access(path.c_str(), R_OK) != 0) throw FileError(path, "", "permission denied");
}

}  // namespace snaprom
