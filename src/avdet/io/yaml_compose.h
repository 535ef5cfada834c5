// The first half of reading a data.yaml as PyYAML does (io/data_yaml.h):
// the text checked as PyYAML's reader checks it, and libyaml's events
// composed into nodes as PyYAML's composer composes them. Internal to io/.
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace avdet::yaml_compose {

inline std::string LineOf(size_t line) { return "line " + std::to_string(line + 1); }

inline std::string Where(size_t line, size_t column) {
  return "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1);
}

// The UTF-8 sequence at text[i]: its length (0 where it is not UTF-8) and
// code point.
int Utf8Sequence(std::string_view text, size_t i, uint32_t* code);

// A character position: line and column (0-based, in characters, as
// libyaml's marks count them).
struct Position {
  size_t line = 0, column = 0;
  auto operator<=>(const Position&) const = default;
};

// What PyYAML's reader refuses (bytes that are not UTF-8, its non-printable
// characters), and where the tabs and byte-order marks lie, which libyaml
// and PyYAML's scanner treat apart (checked once the scalars are known).
void CheckText(const std::string& path, std::string_view text, std::vector<Position>* tabs,
               std::vector<Position>* boms, std::vector<size_t>* line_starts);

inline constexpr const char* kTabRefused =
    "a tab character outside quotes; PyYAML (Ultralytics) refuses tabs in indentation and between tokens, so a "
    "data.yaml is read without them (indent with spaces; write \\t inside double quotes)";

// A node as PyYAML's composer builds it.
struct Node {
  enum Kind { kScalar, kSequence, kMapping } kind = kScalar;
  std::string value;     // a scalar's text
  bool resolve = false;  // a plain scalar, or one tagged `!`: its type by the implicit table
  std::string tag;       // "" (none, or `!`)
  std::vector<size_t> children;  // a sequence's items; a mapping's key, value, key, value, ...
  Position start, end;
  bool quoted = false;
  bool block = false;    // a literal (|) or folded (>) scalar
  bool tagged = false;   // written with a tag (`!` included)
  bool in_flow = false;  // inside [] or {}
  bool flow = false;     // a collection written [] or {}
  bool closed = false;   // a collection whose end has been read
};

inline constexpr std::string_view kStrTag = "tag:yaml.org,2002:str";
inline constexpr std::string_view kSeqTag = "tag:yaml.org,2002:seq";
inline constexpr std::string_view kMapTag = "tag:yaml.org,2002:map";
inline constexpr size_t kMaxDepth = 200;
inline constexpr size_t kMaxNodes = 1'000'000;

// The document of `text` (checked by CheckText, which found `tabs`): its
// nodes and the root's index (none for an empty stream). Throws InputError
// naming `path`, the line and column: libyaml's errors (a tab at the error
// named as one), a second document, an unknown alias, a repeated anchor,
// nesting past kMaxDepth, more than kMaxNodes nodes.
struct Document {
  std::vector<Node> nodes;
  std::optional<size_t> root;
};
Document Compose(const std::string& path, std::string_view text, const std::vector<Position>& tabs);

}  // namespace avdet::yaml_compose
