// The paper's data compiled into the library, so that the tables and the
// main job need no data file:
//   PublishedResultsJson  results/paper/published-results.json, the figures
//                         the paper publishes;
//   FreiburgSplitsJson    results/splits/freiburg.json, the paper's splits
//                         of the test set (full, dynamic), read with
//                         ParseSplits (io/splits_reader.h).
#pragma once

#include <string_view>

namespace avdet {

std::string_view PublishedResultsJson();
std::string_view FreiburgSplitsJson();

}  // namespace avdet
