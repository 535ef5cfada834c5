#include "avdet/io/splits_reader.h"

#include <algorithm>
#include <functional>
#include <utility>

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"
#include "avdet/io/json_text.h"

namespace avdet {

namespace {

// JSON objects may repeat a name; a splits file may not (one would be lost).
class DuplicateNames {
 public:
  explicit DuplicateNames(std::string path) : path_(std::move(path)) {}
  bool operator()(int, nlohmann::json::parse_event_t event, nlohmann::ordered_json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) open_objects_.emplace_back();
    if (event == Event::object_end) open_objects_.pop_back();
    if (event == Event::key && !open_objects_.empty()) {
      auto& names = open_objects_.back();
      const std::string name = parsed.get<std::string>();
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        throw InputError(path_, "", "the name \"" + name + "\" appears twice in one object");
      }
      names.push_back(name);
    }
    return true;
  }

 private:
  std::string path_;
  std::vector<std::vector<std::string>> open_objects_;
};

std::vector<Split> SplitsOf(const nlohmann::ordered_json& doc, const std::string& path) {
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

std::string JsonQuoted(const std::string& text) { return JsonText(nlohmann::json(text)); }

}  // namespace

std::vector<Split> ReadSplits(const std::string& path) {
  DuplicateNames reject_duplicates(path);
  return SplitsOf(ReadJsonDocument(path, "a splits file", std::ref(reject_duplicates)), path);
}

std::vector<Split> ParseSplits(std::string_view text, const std::string& name) {
  DuplicateNames reject_duplicates(name);
  nlohmann::ordered_json doc;
  try {
    doc = nlohmann::ordered_json::parse(text.begin(), text.end(), std::ref(reject_duplicates));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(name, "", std::string("not valid JSON: ") + e.what());
  }
  return SplitsOf(doc, name);
}

std::string SplitsJson(const std::vector<Split>& splits) {
  std::string out = "{\"splits\": {";
  for (size_t i = 0; i < splits.size(); ++i) {
    out += (i ? ", " : "") + JsonQuoted(splits[i].name) + ": [";
    for (size_t k = 0; k < splits[i].scene_patterns.size(); ++k) {
      out += (k ? ", " : "") + JsonQuoted(splits[i].scene_patterns[k]);
    }
    out += "]";
  }
  return out + "}}\n";
}

}  // namespace avdet
