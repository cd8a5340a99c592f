#pragma once
// One progress bar over a job made of several stages (`demo`, `mpc --study`): each stage's own
// (what, done, total) reports fill that stage's slot of the bar, labelled "job: stage (what)".
#include <string>

#include "core/progress.h"

namespace snaprom::cli {

class StageProgress {
 public:
  StageProgress(Progress bar, std::string job, std::size_t stages)
      : bar_(std::move(bar)), job_(std::move(job)), stages_(stages) {}
  // The callback of the current stage.
  Progress stage(const std::string& name) const {
    if (!bar_) return {};
    return [bar = bar_, job = job_, s = current_, n = stages_, name](const std::string& what,
                                                                     std::size_t done, std::size_t total) {
      const double f = total ? double(done) / double(total) : 1.0;
      bar(job + ": " + name + " (" + what + ")", static_cast<std::size_t>(1000 * (s + f)), 1000 * n);
    };
  }
  void next() { ++current_; }
  void done() const {
    if (bar_) bar_(job_ + ": done", 1000 * stages_, 1000 * stages_);
  }

 private:
  Progress bar_;
  std::string job_;
  std::size_t stages_, current_ = 0;
};

}  // namespace snaprom::cli
