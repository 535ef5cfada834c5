// What the COCO readers (coco_reader.cc, coco_ground_truth.cc) share: the
// walk over an object's members and an array's elements, the [x, y, w, h]
// box, and the cuts that split a long array of objects into chunks parsed
// on their own.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/io/json_input.h"
#include "avdet/io/mapped_file.h"

namespace avdet {
namespace coco_json {

namespace od = simdjson::ondemand;

inline bool JsonSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Calls visit(key, value, path) for every member of `object`.
template <typename Visit>
void ForEachMember(JsonInput& input, od::object object, const JsonPath& where, Visit&& visit) {
  for (auto member : object) {
    od::field field;
    if (const auto error = std::move(member).get(field)) input.Fail(error, where, "an object member");
    // The raw key, compared as written: readers only look for plain ASCII
    // names, and keys written with escapes are skipped like unknown ones.
    const char* raw = field.key().raw();
    size_t length = 0;
    while (raw[length] != '"') length += raw[length] == '\\' ? 2 : 1;
    const std::string_view key(raw, length);
    visit(key, field.value(), where.Field(key));
  }
}

// Calls visit(value, path) for every element of `array`.
template <typename Visit>
void ForEachElement(JsonInput& input, od::array array, const JsonPath& where, Visit&& visit) {
  int64_t index = 0;
  for (auto element : array) {
    od::value value;
    const JsonPath at = where.Index(index++);
    if (const auto error = std::move(element).get(value)) input.Fail(error, at, "a value");
    visit(value, at);
  }
}

// A COCO [x, y, w, h] array of four finite numbers with w, h >= 0, within
// +-kMaxCoordinate.
Box ReadCocoBox(JsonInput& input, od::value value, const JsonPath& where);

// The first place in [from, limit) where "}" "," whitespace... "{" separates
// two objects: the comma's offset; nullopt if none.
std::optional<size_t> FindCut(std::string_view text, size_t from, size_t limit);

// Cuts [begin, limit) of the mapped text about chunk_bytes apart at FindCut's
// places, each cut's comma made "]" and the byte after it "[" in the
// program's copy of the page (the bytes as the file has them appended to
// *overwritten): the cut offsets, ascending. A chunk then runs from the byte
// after one cut (or `begin`) through the next cut. Stops at a byte that
// cannot be changed. chunk_bytes is at least 16.
std::vector<size_t> CutArray(MappedFile* file, size_t begin, size_t limit, size_t chunk_bytes,
                             std::vector<std::pair<size_t, char>>* overwritten);

}  // namespace coco_json
}  // namespace avdet
