// Reading JSON input files with positions in every error.
//
// Files are parsed with simdjson's DOM parser (it validates the whole
// document). When it rejects a file, the text is parsed again with
// nlohmann-json to find the line and column of the fault. Values are read
// through the typed getters below, which throw InputError naming the file,
// the JSON path ("[12].bbox[2]", "annotations[3].image_id") and what was
// expected.
#pragma once

#include <simdjson.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "avdet/core/error.h"

namespace avdet {

// A JSON path built on the stack as the reader descends: either an object
// member (field) or an array element (index) below `parent`.
struct JsonPath {
  const JsonPath* parent = nullptr;
  std::string_view field;  // used when index < 0
  int64_t index = -1;

  JsonPath Field(std::string_view name) const { return JsonPath{this, name, -1}; }
  JsonPath Index(int64_t i) const { return JsonPath{this, {}, i}; }
  std::string ToString() const;  // "$" for the root
};

class JsonInput {
 public:
  // Reads and parses `path`; throws InputError when it cannot be opened or
  // is not valid JSON (with line and column).
  explicit JsonInput(std::string path);

  const std::string& path() const { return path_; }
  simdjson::dom::element root() const { return root_; }

  [[noreturn]] void Fail(const JsonPath& where, const std::string& what) const;

  simdjson::dom::object Object(simdjson::dom::element e, const JsonPath& where) const;
  simdjson::dom::array Array(simdjson::dom::element e, const JsonPath& where) const;
  std::string_view String(simdjson::dom::element e, const JsonPath& where) const;
  int64_t Integer(simdjson::dom::element e, const JsonPath& where) const;
  double Number(simdjson::dom::element e, const JsonPath& where) const;  // finite

  // A member that must be present.
  simdjson::dom::element Member(simdjson::dom::object o, std::string_view name,
                                const JsonPath& where) const;

 private:
  std::string path_;
  simdjson::padded_string text_;
  simdjson::dom::parser parser_;
  simdjson::dom::element root_;
};

// A description of a JSON value's type for messages: "a string", "null", ...
std::string_view JsonTypeName(simdjson::dom::element e);

}  // namespace avdet
