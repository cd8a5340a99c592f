#pragma once
// How a dataset says which snapshot pairs its runs mean (docs/design.md §2.1): the raw samples are stored as
// recorded, and the conventions of the data's authors are string attributes, at the root (all
// points) and optionally per point (overrides):
//   snapshot.state_trim, snapshot.input_trim, snapshot.output_trim ∈ {file, first, mean, zero}
//   snapshot.output_lag ∈ {"0", "1"},  snapshot.skip = "<samples>"
// The FlexWing import stores state_trim = mean, input_trim = zero, output_trim = first,
// output_lag = 1, so SnapshotSet::build gives the seed authors' 499 pairs per speed:
// x(k) → x(k+1) with y(k+1) − y(0), u(k), u(k+1).
#include <map>
#include <string>

#include "core/dataset.h"
#include "core/snapshot_set.h"

namespace snaprom {

// Keys of the attributes.
inline constexpr const char* kStateTrimKey = "snapshot.state_trim";
inline constexpr const char* kInputTrimKey = "snapshot.input_trim";
inline constexpr const char* kOutputTrimKey = "snapshot.output_trim";
inline constexpr const char* kOutputLagKey = "snapshot.output_lag";
inline constexpr const char* kSkipKey = "snapshot.skip";

// Options from the root attributes (SnapshotOptions defaults for absent keys); throws OptionError
// naming the attribute for bad values.
SnapshotOptions snapshotOptionsFromAttributes(const Dataset& d);
// Root attributes overridden by the point's attributes.
SnapshotOptions snapshotOptionsFromAttributes(const Dataset& d, const GridPoint& point);
// Same on raw attribute maps (`point` may be null); used by the streaming reader.
SnapshotOptions snapshotOptionsFromAttributes(const std::map<std::string, std::string>& root,
                                              const std::map<std::string, std::string>* point);
// Writes the options into an attribute map (all five keys).
void setSnapshotAttributes(std::map<std::string, std::string>& attributes, const SnapshotOptions& options);

}  // namespace snaprom
