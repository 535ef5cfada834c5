// Splits files: JSON naming subsets of a dataset by scene patterns.
//
//   {"splits": {"full": ["*"], "dynamic": ["*handheld*"]}}
//
// Each split is an array of shell globs over scene names (split.h); the
// order of the file is the order of every report. Names must be unique
// and non-empty, and each split needs at least one pattern.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "avdet/core/split.h"

namespace avdet {

std::vector<Split> ReadSplits(const std::string& path);

// The same rules over JSON text; errors name `name` as the file.
std::vector<Split> ParseSplits(std::string_view text, const std::string& name);

// A splits file of `splits`, on one line: {"splits": {"full": ["*"]}} and a
// newline; ReadSplits reads it back as `splits`.
std::string SplitsJson(const std::vector<Split>& splits);

}  // namespace avdet
