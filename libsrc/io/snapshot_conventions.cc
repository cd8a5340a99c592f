#include "io/snapshot_conventions.h"

#include "core/error.h"

namespace snaprom {

namespace {
int parseInt(const std::string& key, const std::string& v) {
  try {
    std::size_t pos = 0;
    const int i = std::stoi(v, &pos);
    if (pos == v.size()) return i;
  } catch (const std::exception&) {
  }
  throw OptionError(key, "\"" + v + "\"", "expected an integer");
}

void apply(const std::map<std::string, std::string>& a, SnapshotOptions& o) {
  auto trim = [&](const char* key, TrimSource& dst) {
    const auto it = a.find(key);
    if (it == a.end()) return;
    try {
      dst = trimSourceFromString(it->second);
    } catch (const OptionError&) {
      throw OptionError(key, "\"" + it->second + "\"", "expected file, first, mean or zero");
    }
  };
  trim(kStateTrimKey, o.state_trim);
  trim(kInputTrimKey, o.input_trim);
  trim(kOutputTrimKey, o.output_trim);
  if (auto it = a.find(kOutputLagKey); it != a.end()) o.output_lag = parseInt(kOutputLagKey, it->second);
  if (auto it = a.find(kSkipKey); it != a.end()) o.skip = parseInt(kSkipKey, it->second);
}
}  // namespace

SnapshotOptions snapshotOptionsFromAttributes(const std::map<std::string, std::string>& root,
                                              const std::map<std::string, std::string>* point) {
  SnapshotOptions o;
  apply(root, o);
  if (point) apply(*point, o);
  o.validate();
  return o;
}

SnapshotOptions snapshotOptionsFromAttributes(const Dataset& d) {
  return snapshotOptionsFromAttributes(d.attributes, nullptr);
}

SnapshotOptions snapshotOptionsFromAttributes(const Dataset& d, const GridPoint& point) {
  return snapshotOptionsFromAttributes(d.attributes, &point.attributes);
}

void setSnapshotAttributes(std::map<std::string, std::string>& a, const SnapshotOptions& o) {
  o.validate();
  a[kStateTrimKey] = toString(o.state_trim);
  a[kInputTrimKey] = toString(o.input_trim);
  a[kOutputTrimKey] = toString(o.output_trim);
  a[kOutputLagKey] = std::to_string(o.output_lag);
  a[kSkipKey] = std::to_string(o.skip);
}

}  // namespace snaprom
