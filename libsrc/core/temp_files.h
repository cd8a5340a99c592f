#pragma once
// Temporary output files that must not outlive the process (issue 20 item 4): AtomicFile and the report
// writer register their `<target>.tmp.<pid>` (and lock) paths here; installTempFileCleanup() sets
// SIGINT / SIGTERM / SIGHUP handlers that unlink every registered path and then re-raise the signal with
// its default action. The handler only reads a fixed table of C strings and calls unlink(2) and raise(3),
// which are async-signal-safe. Also: stale `<name>.tmp.<pid>` files of dead processes.
#include <string>
#include <vector>

namespace snaprom {

// Registers `path` for removal on a fatal signal; returns a slot id (-1 when the table is full or the
// path is too long: the file is then only removed by the normal destructor path).
int registerTempFile(const std::string& path);
// The path was renamed into place or removed: forget it.
void unregisterTempFile(int slot);
// Installs the handlers (idempotent). The CLI calls this once at start-up.
void installTempFileCleanup();

// Removes `<dir>/<name>.tmp.<pid>` left by processes that no longer exist (kill(pid, 0) == ESRCH) and
// returns the removed paths. `target` is the output path whose temporaries are looked for.
std::vector<std::string> removeStaleTempFiles(const std::string& target);

// RAII registration of one temporary path.
class TempFileGuard {
 public:
  explicit TempFileGuard(const std::string& path) : slot_(registerTempFile(path)) {}
  ~TempFileGuard() { unregisterTempFile(slot_); }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;

 private:
  int slot_;
};

}  // namespace snaprom
