// Published results (results/paper/published-results.json holds the paper's).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace avdet {

// A published-results.json (results/paper/ holds the paper's): an object
// whose "table_teacher" and "table_student" (each optional) hold "rows", an
// array of objects with a string "approach" and numeric figures (per split
// for the teacher table). Throws InputError naming the file and JSON path.
nlohmann::ordered_json ReadPublishedResults(const std::string& path);
nlohmann::ordered_json ParsePublishedResults(const nlohmann::ordered_json& doc, const std::string& path);

}  // namespace avdet
