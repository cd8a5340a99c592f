#include "io/memory_usage.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/error.h"

namespace snaprom {

std::size_t peakRssBytes() {
  rusage ru{};
  if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
  return static_cast<std::size_t>(ru.ru_maxrss) * 1024;  // Linux reports kilobytes
}

std::size_t currentRssBytes() {
  std::ifstream in("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  if (!(in >> pages >> resident)) return 0;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

std::size_t parseByteSize(const std::string& text, const std::string& what) {
  const auto bad = [&]() {
    return OptionError(what, text.empty() ? "\"\"" : text,
                       "expected a positive size such as 4096, 512K, 200M or 1.5G (K = 1024 bytes)");
  };
  std::size_t pos = 0;
  double v = 0;
  try {
    v = std::stod(text, &pos);
  } catch (const std::logic_error&) {
    throw bad();
  }
  std::string unit;
  for (; pos < text.size(); ++pos)
    if (!std::isspace(static_cast<unsigned char>(text[pos])))
      unit += static_cast<char>(std::toupper(static_cast<unsigned char>(text[pos])));
  double mult = 1;
  if (unit.empty() || unit == "B")
    mult = 1;
  else if (unit == "K" || unit == "KB" || unit == "KIB")
    mult = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB")
    mult = 1024.0 * 1024.0;
  else if (unit == "G" || unit == "GB" || unit == "GIB")
    mult = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "T" || unit == "TB" || unit == "TIB")
    mult = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  else
    throw bad();
  if (!(v > 0) || !std::isfinite(v) || v * mult < 1) throw bad();
  if (v * mult >= 9.2e18)  // llround would overflow (and no machine has 8 EiB)
    throw OptionError(what, text, "larger than any addressable size (8 EiB)");
  return static_cast<std::size_t>(std::llround(v * mult));
}

std::string formatBytes(std::size_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

}  // namespace snaprom
