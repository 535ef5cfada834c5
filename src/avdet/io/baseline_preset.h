// Baseline presets: the parameter values `avdet tune` chose, written for
// `avdet baseline --preset FILE` (and a tables manifest row's "preset").
//
//   {"avdet_preset": 1, "baseline": "framediff",
//    "parameters": {"threshold": 20, "close": 17},
//    "tuned": {...}}                      (optional: how the values were chosen)
//
// Parameters are the names `--set` takes (docs/baselines.md), each a finite
// number; the consumer checks names, types and ranges against the baseline.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace avdet {

struct BaselinePreset {
  std::string path;      // the file read; empty for one not read
  std::string baseline;  // the baseline's name (framediff, flow, ...)
  std::vector<std::pair<std::string, double>> parameters;  // in file order
  // Written only, as the "tuned" object (how the values were chosen):
  // text members, then numbers (nullopt: null).
  std::vector<std::pair<std::string, std::string>> tuned_text;
  std::vector<std::pair<std::string, std::optional<double>>> tuned_numbers;
};

// Throws InputError naming the file and JSON path: not an object, a
// version other than 1, no "baseline" string, "parameters" not an object
// of finite numbers. The "tuned" object is not read.
BaselinePreset ReadBaselinePreset(const std::string& path);

// The preset's JSON text (one line per member, ending in a newline).
std::string BaselinePresetJson(const BaselinePreset& preset);

}  // namespace avdet
