#pragma once
// The (a)DMDc truncation options shared by `fit` and `compare` (rom/dmdc.h DmdcOptions).
#include <CLI/CLI.hpp>
#include <string>

#include "command.h"

namespace snaprom::cli {

inline void addTruncationOptions(CLI::App& sub, std::string& rule, int& rank, int& offset) {
  sub.add_option("--truncation-rule", rule,
                 "admdc/dmdc truncation r~ of Omega = [X0; U]: order_plus_offset (seed 003 Sec. 4.2, "
                 "default), fixed, gavish_donoho, at_least_fixed (authors' code, 40)")
      ->check(CLI::IsMember({"order_plus_offset", "fixed", "gavish_donoho", "at_least_fixed"}));
  sub.add_option("--truncation", rank, "admdc/dmdc: r~ for fixed, lower bound for at_least_fixed")
      ->check(kNonNegative);
  sub.add_option("--truncation-offset", offset, "admdc/dmdc: r~ = n_z + offset for order_plus_offset (10)")
      ->check(kNonNegative);
}

}  // namespace snaprom::cli
