// The figures the paper publishes (results/paper/published-results.json),
// compiled into the library.
#pragma once

#include <string_view>

namespace avdet {

std::string_view PublishedResultsJson();

}  // namespace avdet
