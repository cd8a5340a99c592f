#pragma once
// Conventions shared by every XxxResult: warnings (numerically doubtful outcomes, docs/design.md §13) and
// timings, so that the CLI and reports can show them uniformly.
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace snaprom {

struct Warning {
  std::string code;     // short machine-readable tag, e.g. "rank_deficient", "not_decayed"
  std::string message;  // one line for a person, naming the point / run / value
};

using Warnings = std::vector<Warning>;

// Named wall-clock timings in seconds, in the order they were recorded.
using Timings = std::vector<std::pair<std::string, double>>;

// Measures wall time of a scope: `ScopedTimer t(result.timings, "svd");`.
class ScopedTimer {
 public:
  ScopedTimer(Timings& sink, std::string name)
      : sink_(sink), name_(std::move(name)), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    const auto dt = std::chrono::steady_clock::now() - start_;
    sink_.emplace_back(name_, std::chrono::duration<double>(dt).count());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Timings& sink_;
  std::string name_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace snaprom
