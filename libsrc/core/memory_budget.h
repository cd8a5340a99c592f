#pragma once
// Size checks before large allocations (issue 20 item 2): a declared shape, a requested order range or
// a simulation length whose memory estimate exceeds the machine's physical memory is bad input, not a
// std::bad_alloc (or a swap storm) later. The estimate is printed so the user sees what was asked for.
#include <cstddef>
#include <string>
#include <vector>

namespace snaprom {

// Physical memory of the machine (sysconf), in bytes; SNAPROM_MEMORY_BUDGET (bytes, e.g. for tests)
// overrides it.
double memoryBudgetBytes();

// Throws InputError "<what>: needs about <estimate> (<detail>), more than the <budget> of memory on this
// machine" when `bytes` (may be a huge or non-finite double) exceeds memoryBudgetBytes().
void checkMemoryEstimate(double bytes, const std::string& what, const std::string& detail = "");

// Model orders requested by a range A:B (or a list) against what the data can support: every order must
// be <= n_x (the state dimension of `file`: a reduced state of higher order does not exist). Throws
// OptionError naming `field`, the order and n_x.
void checkOrdersWithinStates(const std::vector<int>& orders, long nx, const std::string& file,
                             const std::string& field = "orders");
// Number of orders A:B:STEP expands to, refused above `max_count` (100000) before expanding.
void checkOrderRangeCount(long long a, long long b, long long step, const std::string& field,
                          const std::string& spec, long long max_count = 100000);

// Bytes of an rows × cols array of doubles, as a double (no overflow).
inline double doubleArrayBytes(double rows, double cols) {
  return rows * cols * 8.0;
}

}  // namespace snaprom
