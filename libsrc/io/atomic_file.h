#pragma once
// Atomic output files (docs/design.md §13): write to `<target>.tmp.<pid>` in the target's folder, then rename
// onto the target. An exception before commit() removes the temporary file, so an interrupted run
// never leaves a half-written dataset or model behind and never touches an existing target; a fatal
// signal (SIGINT / SIGTERM / SIGHUP) removes it too (core/temp_files.h). A second process writing the
// same target at the same time fails with a clear error (advisory flock on `<target>.lock`, removed
// when the writer is done). Temporaries of dead processes (`<target>.tmp.<dead pid>`) are removed.
//
//   AtomicFile out(path, {input1, input2});   // checks the path (checkOutputPath)
//   { h5::File f = h5::File::create(out.tempPath()); ...write...; f.close(); }
//   out.commit();
#include <string>
#include <vector>

namespace snaprom {

// Throws FileError when `out` is empty, is a folder, lies in a folder that does not exist, is (or is a
// symlink to) something other than a regular file (device, FIFO, socket, /proc entry, symlink loop), or
// names the same file as one of `inputs` (compared after resolving symlinks, `..` and hard links).
// Outputs go only onto regular files or new paths.
void checkOutputPath(const std::string& out, const std::vector<std::string>& inputs = {});

// For commands that write a folder (reports, MPC results): throws FileError when `dir` is empty, exists
// and is not a folder, or its nearest existing ancestor is not a folder (missing parents are created).
void checkOutputFolder(const std::string& dir);

class OutputTransaction;

class AtomicFile {
 public:
  explicit AtomicFile(std::string target, const std::vector<std::string>& inputs = {});
  ~AtomicFile();  // removes the temporary file unless committed, releases the lock
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& target() const { return target_; }
  const std::string& tempPath() const { return temp_; }
  // Renames the temporary file onto the target (atomic on POSIX within one file system).
  void commit();

 private:
  friend class OutputTransaction;
  void release();
  std::string target_, temp_, lock_;
  int lock_fd_ = -1, temp_slot_ = -1, lock_slot_ = -1;
  bool committed_ = false;
};

// All-or-nothing output of several files (a sweep of model files, issue 20 item 4): while a transaction
// is alive on this thread, AtomicFile::commit() only stages the finished temporary file; commit() of the
// transaction renames them all into place. Destroyed without commit() (an exception, a failed later
// file), it removes every staged temporary, so an interrupted sweep leaves no partial set of files.
class OutputTransaction {
 public:
  OutputTransaction();
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  void commit();
  std::size_t staged() const { return staged_.size(); }

 private:
  friend class AtomicFile;
  struct Staged {
    std::string temp, target, lock;
    int lock_fd, temp_slot, lock_slot;
  };
  static OutputTransaction*& current();
  void releaseAll();
  std::vector<Staged> staged_;
  OutputTransaction* previous_ = nullptr;
  bool committed_ = false;
};

}  // namespace snaprom
