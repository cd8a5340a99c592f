#pragma once
// Atomic output files (SPEC §13): write to `<target>.tmp.<pid>` in the target's folder, then rename
// onto the target. An exception before commit() removes the temporary file, so an interrupted run
// never leaves a half-written dataset or model behind and never touches an existing target.
//
//   AtomicFile out(path, {input1, input2});   // checks the path (checkOutputPath)
//   { h5::File f = h5::File::create(out.tempPath()); ...write...; f.close(); }
//   out.commit();
#include <string>
#include <vector>

namespace snaprom {

// Throws FileError when `out` is empty, is a folder, lies in a folder that does not exist, or names
// the same file as one of `inputs` (compared after resolving symlinks, `..` and hard links).
void checkOutputPath(const std::string& out, const std::vector<std::string>& inputs = {});

class AtomicFile {
 public:
  explicit AtomicFile(std::string target, const std::vector<std::string>& inputs = {});
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& target() const { return target_; }
  const std::string& tempPath() const { return temp_; }
  // Renames the temporary file onto the target (atomic on POSIX within one file system).
  void commit();

 private:
  std::string target_, temp_;
  bool committed_ = false;
};

}  // namespace snaprom
