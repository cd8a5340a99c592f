#include "core/memory_budget.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"

namespace snaprom {

namespace {
std::string human(double b) {
  const char* unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (b >= 1024.0 && u < 6) {
    b /= 1024.0;
    ++u;
  }
  char buf[64];
  if (b >= 1e6 || !std::isfinite(b))
    std::snprintf(buf, sizeof buf, "%.3g %s", b, unit[u]);
  else
    std::snprintf(buf, sizeof buf, "%.1f %s", b, unit[u]);
  return buf;
}
}  // namespace

double memoryBudgetBytes() {
  if (const char* e = std::getenv("SNAPROM_MEMORY_BUDGET")) {
    char* end = nullptr;
    const double v = std::strtod(e, &end);
    if (end != e && v > 0) return v;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 64.0 * 1024 * 1024 * 1024;
  return static_cast<double>(pages) * static_cast<double>(page);
}

void checkMemoryEstimate(double bytes, const std::string& what, const std::string& detail) {
  const double budget = memoryBudgetBytes();
  if (std::isfinite(bytes) && bytes <= budget) return;
  throw InputError(what + ": needs about " + human(bytes) + (detail.empty() ? "" : " (" + detail + ")") +
                   ", more than the " + human(budget) + " of memory on this machine");
}

void checkOrdersWithinStates(const std::vector<int>& orders, long nx, const std::string& file,
                             const std::string& field) {
  for (int o : orders)
    if (nx > 0 && o > nx)
      throw OptionError(field, std::to_string(o),
                        "above the state dimension n_x = " + std::to_string(nx) + " of " + file +
                            " (a reduced model has at most n_x states)");
}

void checkOrderRangeCount(long long a, long long b, long long step, const std::string& field,
                          const std::string& spec, long long max_count) {
  if (step < 1 || b < a) return;  // the caller's own rule reports these
  const long long count = (b - a) / step + 1;
  if (count > max_count)
    throw OptionError(field, spec,
                      "expands to " + std::to_string(count) + " orders, at most " +
                          std::to_string(max_count) + " (orders are bounded by the state dimension n_x)");
}

}  // namespace snaprom
