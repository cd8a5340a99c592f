#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "core/error.h"
#include "core/temp_files.h"

namespace snaprom {

namespace fs = std::filesystem;

namespace {
const char* kindOf(mode_t m) {
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISDIR(m)) return "a folder";
  return "not a regular file";
}
}  // namespace

void checkOutputPath(const std::string& out, const std::vector<std::string>& inputs) {
  if (out.empty()) throw OptionError("output", "\"\"", "an output file name is required");
  std::error_code ec;
  const fs::path abs = fs::absolute(out, ec);
  struct stat ls;
  if (::lstat(abs.c_str(), &ls) == 0) {
    struct stat st;
    if (::stat(abs.c_str(), &st) != 0) {
      if (errno == ELOOP) throw FileError(out, "", "symlink loop (too many levels of symbolic links)");
      if (errno != ENOENT)
        throw FileError(out, "", std::string("cannot check the output path: ") + std::strerror(errno));
      // dangling symlink: the rename replaces the link itself, a new path
    } else if (S_ISDIR(st.st_mode)) {
      throw FileError(out, "", "is a folder, expected an output file name");
    } else if (!S_ISREG(st.st_mode)) {
      throw FileError(out, "",
                      std::string("is ") + kindOf(st.st_mode) +
                          (S_ISLNK(ls.st_mode) ? " (through a symlink)" : "") +
                          "; outputs are written only onto regular files or new paths");
    } else {
      // Every hop of a symlink chain (a link to /proc/self/fd/1 resolves to whatever stdout is).
      fs::path hop = abs;
      for (int i = 0; i < 40; ++i) {
        for (const char* sys : {"/proc/", "/sys/", "/dev/"})
          if (hop.string().rfind(sys, 0) == 0)
            throw FileError(out, "",
                            std::string("is (or points to) a ") + sys +
                                " entry; outputs are written only onto regular files or new paths");
        if (!fs::is_symlink(hop, ec)) break;
        const fs::path next = fs::read_symlink(hop, ec);
        if (ec) break;
        hop = next.is_absolute() ? next : hop.parent_path() / next;
      }
    }
  }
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

void checkOutputFolder(const std::string& dir) {
  if (dir.empty()) throw OptionError("output", "\"\"", "an output folder name is required");
  std::error_code ec;
  const fs::path abs = fs::absolute(dir, ec);
  struct stat st;
  if (::stat(abs.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      throw FileError(dir, "",
                      std::string("exists and is ") + (S_ISREG(st.st_mode) ? "a file" : kindOf(st.st_mode)) +
                          ", expected a folder (or a new path)");
    return;
  }
  if (errno == ELOOP) throw FileError(dir, "", "symlink loop (too many levels of symbolic links)");
  // A new path: missing parents are created with it, but its nearest existing ancestor must be a folder.
  fs::path p = abs.lexically_normal();
  while (p.has_parent_path() && p != p.parent_path()) {
    p = p.parent_path();
    if (::stat(p.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        throw FileError(dir, "", "cannot create the folder: '" + p.string() + "' is not a folder");
      return;
    }
  }
}

AtomicFile::AtomicFile(std::string target, const std::vector<std::string>& inputs)
    : target_(std::move(target)) {
  checkOutputPath(target_, inputs);
  // Advisory lock against a second writer of the same target. The lock file is removed by its holder;
  // a writer that locked a file another holder has just unlinked notices the inode change and retries.
  lock_ = target_ + ".lock";
  for (int attempt = 0; attempt < 5 && lock_fd_ < 0; ++attempt) {
    const int fd = ::open(lock_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) break;  // read-only folder and similar: the temp file creation reports it
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      throw FileError(target_, "",
                      "another process is writing this file (lock '" + lock_ +
                          "' is held); wait for it or choose another output name");
    }
    struct stat a, b;
    if (::fstat(fd, &a) == 0 && ::stat(lock_.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
        a.st_dev == b.st_dev) {
      lock_fd_ = fd;
      lock_slot_ = registerTempFile(lock_);
    } else {
      ::close(fd);
    }
  }
  removeStaleTempFiles(target_);
  temp_ = target_ + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::error_code ec;
  fs::remove(temp_, ec);
  temp_slot_ = registerTempFile(temp_);
}

void AtomicFile::release() {
  unregisterTempFile(temp_slot_);
  temp_slot_ = -1;
  if (lock_fd_ >= 0) {
    ::unlink(lock_.c_str());
    unregisterTempFile(lock_slot_);
    lock_slot_ = -1;
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
  release();
}

void AtomicFile::commit() {
  if (OutputTransaction* t = OutputTransaction::current()) {  // staged: renamed by the transaction
    t->staged_.push_back({temp_, target_, lock_, lock_fd_, temp_slot_, lock_slot_});
    lock_fd_ = temp_slot_ = lock_slot_ = -1;
    committed_ = true;
    return;
  }
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(temp_, ec);
    release();
    throw FileError(target_, "", "cannot rename the temporary file into place: " + why);
  }
  committed_ = true;
  release();
}

OutputTransaction*& OutputTransaction::current() {
  thread_local OutputTransaction* t = nullptr;
  return t;
}

OutputTransaction::OutputTransaction() : previous_(current()) {
  current() = this;
}

void OutputTransaction::releaseAll() {
  for (auto& s : staged_) {
    unregisterTempFile(s.temp_slot);
    if (s.lock_fd >= 0) {
      ::unlink(s.lock.c_str());
      unregisterTempFile(s.lock_slot);
      ::close(s.lock_fd);
    }
  }
  staged_.clear();
}

OutputTransaction::~OutputTransaction() {
  if (current() == this) current() = previous_;
  if (!committed_)
    for (const auto& s : staged_) ::unlink(s.temp.c_str());
  releaseAll();
}

void OutputTransaction::commit() {
  if (current() == this) current() = previous_;
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    std::error_code ec;
    fs::rename(staged_[i].temp, staged_[i].target, ec);
    if (ec) {
      const std::string why = ec.message(), target = staged_[i].target;
      for (std::size_t j = i; j < staged_.size(); ++j) ::unlink(staged_[j].temp.c_str());
      committed_ = true;
      releaseAll();
      throw FileError(target, "", "cannot rename the temporary file into place: " + why);
    }
  }
  committed_ = true;
  releaseAll();
}

}  // namespace snaprom
