#include "core/order_spec.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <limits>

#include "core/error.h"

namespace snaprom {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == sep) {
      out.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  return out;
}

}  // namespace

const char* orderSpecHelp() {
  return "N, A:B, A:STEP:B (MATLAB colon notation) or a comma-separated list of these, e.g. 1,5:5:30";
}

std::vector<int> parseOrderSpec(const std::string& spec, const OrderSpecOptions& options) {
  const auto fail = [&](const std::string& rule) {
    throw OptionError(options.field, "\"" + spec + "\"", rule + " (expected " + orderSpecHelp() + ")");
  };
  // One integer: optional sign, digits only, within int range.
  const auto integer = [&](const std::string& text) -> std::int64_t {
    const std::string t = trim(text);
    std::size_t i = (!t.empty() && (t[0] == '-' || t[0] == '+')) ? 1 : 0;
    if (i == t.size()) fail(t.empty() ? "an empty entry" : "'" + t + "' is not an integer");
    for (std::size_t k = i; k < t.size(); ++k)
      if (!std::isdigit(static_cast<unsigned char>(t[k]))) fail("'" + t + "' is not an integer");
    if (t.size() - i > 12) fail("'" + t + "' is out of range");
    return std::stoll(t);
  };
  if (trim(spec).empty()) fail("no order given");

  struct Range {
    std::int64_t a, step, b;
  };
  std::vector<Range> ranges;
  std::int64_t count = 0;
  for (const std::string& item : split(spec, ',')) {
    const std::vector<std::string> parts = split(item, ':');
    Range r{};
    if (parts.size() == 1) {
      r = {integer(parts[0]), 1, integer(parts[0])};
    } else if (parts.size() == 2) {
      r = {integer(parts[0]), 1, integer(parts[1])};
    } else if (parts.size() == 3) {
      r = {integer(parts[0]), integer(parts[1]), integer(parts[2])};
    } else {
      fail("'" + trim(item) + "' has more than two colons");
    }
    if (r.step < 1) fail("the step of '" + trim(item) + "' must be >= 1");
    if (r.b < r.a) fail("'" + trim(item) + "' is an empty range (B < A)");
    if (r.a < options.min_value)
      fail("entries must be >= " + std::to_string(options.min_value) + ", got " + std::to_string(r.a));
    if (r.b > options.max_value)
      fail("entries must be <= " + std::to_string(options.max_value) + ", got " + std::to_string(r.b));
    count += (r.b - r.a) / r.step + 1;
    if (count > options.max_count) fail("more than " + std::to_string(options.max_count) + " entries");
    ranges.push_back(r);
  }
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(count));
  for (const Range& r : ranges)
    for (std::int64_t v = r.a; v <= r.b; v += r.step) out.push_back(static_cast<int>(v));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace snaprom
