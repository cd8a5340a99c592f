#pragma once
// Process memory figures and byte sizes for out-of-core work (docs/design.md §12, issue 8): the resident set
// size now and its peak (Linux getrusage / procfs), and "200M"-style sizes for --memory-limit.
#include <cstddef>
#include <string>

namespace snaprom {

// Peak resident set size of this process since it started (getrusage ru_maxrss), in bytes.
std::size_t peakRssBytes();
// Resident set size now (/proc/self/statm), in bytes; 0 when procfs is unavailable.
std::size_t currentRssBytes();

// "4096", "512K", "200M", "1.5G", "2GiB", "300MB" (binary multiples: K = 1024) → bytes. Throws
// OptionError naming `what` for anything else, zero or negative sizes.
std::size_t parseByteSize(const std::string& text, const std::string& what = "memory-limit");
// 209715200 → "200.0 MiB".
std::string formatBytes(std::size_t bytes);

}  // namespace snaprom
