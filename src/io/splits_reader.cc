#include "avdet/io/splits_reader.h"

#include <algorithm>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"

namespace avdet {

std::vector<Split> ReadSplits(const std::string& path) {
  // JSON objects may repeat a name; a splits file may not (one would be lost).
  std::vector<std::vector<std::string>> open_objects;
  const auto reject_duplicates = [&](int, nlohmann::json::parse_event_t event,
                                     nlohmann::ordered_json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) open_objects.emplace_back();
    if (event == Event::object_end) open_objects.pop_back();
    if (event == Event::key && !open_objects.empty()) {
      auto& names = open_objects.back();
      const std::string name = parsed.get<std::string>();
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        throw InputError(path, "", "the name \"" + name + "\" appears twice in one object");
      }
      names.push_back(name);
    }
    return true;
  };
  const nlohmann::ordered_json doc = ReadJsonDocument(path, "a splits file", reject_duplicates);
  if (!doc.is_object() || !doc.contains("splits") || !doc["splits"].is_object()) {
    throw InputError(path, "splits", "expected an object {\"splits\": {\"name\": [patterns]}}");
  }
  std::vector<Split> splits;
  for (const auto& [name, patterns] : doc["splits"].items()) {
    const std::string where = "splits." + name;
    if (name.empty()) throw InputError(path, "splits", "a split name is empty");
    if (!patterns.is_array() || patterns.empty()) {
      throw InputError(path, where, "expected a non-empty array of scene patterns");
    }
    Split split{name, {}};
    for (size_t i = 0; i < patterns.size(); ++i) {
      if (!patterns[i].is_string()) {
        throw InputError(path, where + "[" + std::to_string(i) + "]", "expected a string pattern");
      }
      split.scene_patterns.push_back(patterns[i].get<std::string>());
    }
    splits.push_back(std::move(split));
  }
  if (splits.empty()) throw InputError(path, "splits", "no split defined");
  return splits;
}

}  // namespace avdet
