#pragma once
// Options shared by `compare` and `demo` (tools/cmd_compare.cc).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "dmdc_cli_options.h"
#include "studies/compare.h"

namespace snaprom::cli {

struct CompareArgs {
  std::string dataset, out;
  std::string methods = "admdc,iorom,bmd";
  std::string orders = "1:30";
  std::string studies = "S1,S2,S3,S4";
  int detail_order = 14;
  std::string output;
  std::string gramian = "automatic";
  std::string grid_sizes = "4,8,16";
  // (a)DMDc truncation r̃ of Ω (rom/dmdc.h DmdcOptions).
  std::string truncation_rule = "order_plus_offset";
  int truncation = 0, truncation_offset = 10;
};

void addCompareOptions(CLI::App& sub, CompareArgs& a);
CompareOptions compareOptionsFrom(const CompareArgs& a);
nlohmann::json compareJson(const CompareResult& r);

}  // namespace snaprom::cli
