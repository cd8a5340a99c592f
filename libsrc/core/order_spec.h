#pragma once
// The one grammar for lists of model orders (and other positive integers such as grid sizes) that
// every command takes: MATLAB colon notation and comma-separated lists of those,
//   "14"   "1:30"   "2:4:10" (A:STEP:B = 2, 6, 10)   "1,5:10,20"   "10:-2:4" is refused (STEP >= 1).
// Anything else ("4abc", "2.5:4.9", "1,,2", "5:1") is an OptionError, and so is a list longer than
// OrderSpecOptions::max_count or an entry above max_value, checked before the list is expanded so a
// typo such as 1:1000000000 fails at once instead of allocating.
#include <string>
#include <vector>

namespace snaprom {

struct OrderSpecOptions {
  std::string field = "orders";  // option name used in error messages
  int min_value = 1;
  int max_value = 100000;  // no reduced order of this toolkit comes near; the caller may lower it
  int max_count = 10000;   // entries after expansion
};

// Sorted, duplicate-free list of the integers `spec` names. Throws OptionError naming
// `options.field`, the spec and the rule it breaks.
std::vector<int> parseOrderSpec(const std::string& spec, const OrderSpecOptions& options = {});

// The grammar in one line, for --help texts.
const char* orderSpecHelp();

}  // namespace snaprom
