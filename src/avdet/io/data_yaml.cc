#include "avdet/io/data_yaml.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <regex>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "avdet/core/error.h"
#include "avdet/io/json_text.h"
#include "avdet/io/text_file.h"
#include "avdet/io/yaml_compose.h"
#include "avdet/io/yaml11_resolver.h"
#include "avdet/io/yolo_reader.h"

namespace avdet {
namespace {

using namespace yaml_compose;  // NOLINT: the composed document's types

std::string YamlQuoted(std::string_view text, size_t limit = 60) {
  std::string out = "\"" + PrintableText(text.substr(0, limit));
  return out + (text.size() > limit ? "...\"" : "\"");
}

// A scalar's Python value, as PyYAML constructs it.
struct Value {
  Yaml11Kind kind = Yaml11Kind::kStr;
  std::string text;                  // str(value)
  std::optional<long long> integer;  // an int's (or bool's) value, where it fits
  double real = 0;                   // a float's
};

Value ValueOf(const Node& node) {
  if (!node.resolve) return {Yaml11Kind::kStr, node.value, std::nullopt, 0};
  const Yaml11Value v = ResolveYaml11Plain(node.value);
  Value out{v.kind, v.text, v.integer, 0};
  if (v.kind == Yaml11Kind::kBool) out.integer = v.text == "True" ? 1 : 0;
  if (v.kind == Yaml11Kind::kFloat) out.real = std::strtod(v.text.c_str(), nullptr);
  return out;
}

// Every node constructible by PyYAML's SafeConstructor as avdet reads it:
// only the !!str, !!seq and !!map tags, no plain scalar PyYAML cannot
// construct, no collection as a key (unhashable in Python).
void CheckNodes(const std::string& path, const std::vector<Node>& nodes) {
  for (const Node& node : nodes) {
    const std::string_view expected =
        node.kind == Node::kScalar ? kStrTag : node.kind == Node::kSequence ? kSeqTag : kMapTag;
    if (!node.tag.empty() && node.tag != expected) {
      throw InputError(path, Where(node.start.line, node.start.column),
                       "the tag " + YamlQuoted(node.tag) + "; a data.yaml is read with no tag but !!str, !!seq and !!map");
    }
    if (node.kind == Node::kScalar && node.tag.empty() && node.resolve) {
      const Yaml11Value v = ResolveYaml11Plain(node.value);
      if (v.kind == Yaml11Kind::kRefused) throw InputError(path, Where(node.start.line, node.start.column), v.text);
    }
    if (node.kind == Node::kMapping) {
      for (size_t k = 0; k < node.children.size(); k += 2) {
        const Node& key = nodes[node.children[k]];
        if (key.kind != Node::kScalar) {
          throw InputError(path, Where(key.start.line, key.start.column),
                           "a list or a map as a key (PyYAML cannot read it)");
        }
      }
    }
  }
}

// The byte offsets of positions asked for in the document's order: a
// cursor that walks forward (line_starts: each line's first byte), so that
// the positions of a file's nodes cost one pass over it, long lines too.
class Offsets {
 public:
  Offsets(std::string_view text, const std::vector<size_t>& line_starts) : text_(text), line_starts_(line_starts) {}
  size_t Of(Position at) {
    if (at.line >= line_starts_.size()) return text_.size();
    if (at.line != at_.line || at.column < at_.column) {  // a new line (or, never expected, back): from its start
      at_ = {at.line, 0};
      offset_ = line_starts_[at.line];
    }
    while (at_.column < at.column && offset_ < text_.size()) {
      uint32_t code = 0;
      const int length = Utf8Sequence(text_, offset_, &code);
      offset_ += length > 0 ? static_cast<size_t>(length) : 1;
      ++at_.column;
    }
    return offset_;
  }

 private:
  std::string_view text_;
  const std::vector<size_t>& line_starts_;
  Position at_;
  size_t offset_ = 0;
};

// Where libyaml's scanner reads what PyYAML's refuses, or reads otherwise:
// a plain scalar holding ? inside [] or {} (PyYAML ends it there), a block
// scalar header (| or >) followed by a comment with no space before it.
void CheckScannerDifferences(const std::string& path, std::string_view text, const std::vector<size_t>& line_starts,
                             const std::vector<Node>& nodes) {
  Offsets offsets(text, line_starts);
  for (const Node& node : nodes) {
    const std::string where = Where(node.start.line, node.start.column);
    if (node.tagged) {
      // PyYAML's tag runs to the next space, libyaml's ends at a flow
      // indicator or a quote as well: `[!,x]` is a tag !,x to one and ! to
      // the other.
      static constexpr std::string_view kTagCharacters =
          "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz-;/?:@&=+$_.!~*'()%<>#";
      size_t at = offsets.Of(node.start);
      while (at < text.size() && (text[at] == '!' || text[at] == '&')) {
        const size_t end = std::min(text.find_first_of(" \t\r\n", at), text.size());
        const std::string_view tag = text.substr(at, end - at);
        const bool verbatim = tag.starts_with("!<") && tag.ends_with(">");  // read to the > by both
        const std::string_view inner = verbatim ? tag.substr(2, tag.size() - 3) : tag;
        const bool odd = std::any_of(inner.begin(), inner.end(), [&](char c) {
          return kTagCharacters.find(c) == std::string_view::npos && !(verbatim && (c == ',' || c == '[' || c == ']'));
        });
        if (text[at] == '!' && odd) {
          throw InputError(path, where,
                           "a tag with a character that libyaml and PyYAML read differently (a quote, a comma, a "
                           "bracket); PyYAML refuses it");
        }
        at = std::min(text.find_first_not_of(" \t\r\n", end), text.size());
      }
    }
    if (node.kind != Node::kScalar) continue;
    if (node.in_flow && !node.quoted && !node.block && node.value.find('?') != std::string::npos) {
      throw InputError(path, where, "a ? inside a plain name or value in [] or {}; PyYAML ends it there (quote it)");
    }
    if (node.block) {
      size_t at = offsets.Of(node.start);
      while (at < text.size() && (text[at] == '!' || text[at] == '&')) {  // the tag and anchor
        at = std::min(text.find_first_of(" \t\r\n", at), text.size());
        at = std::min(text.find_first_not_of(" \t\r\n", at), text.size());
      }
      if (at < text.size() && (text[at] == '|' || text[at] == '>')) {
        at = std::min(text.find_first_not_of("+-0123456789", at + 1), text.size());
        if (at < text.size() && text[at] == '#') {
          throw InputError(path, where, "a block scalar header (| or >) followed by # without a space; PyYAML refuses it");
        }
      }
    }
  }
}

// A text that two hashable scalar values share exactly when Python's ==
// holds between them (dict keys): numbers by value (1, 1.0 and true
// alike), strings by their text, None, dates and times by their text;
// a NaN by its node (`node`: Python keeps two NaN keys apart).
std::string KeyOf(const Value& v, size_t node) {
  switch (v.kind) {
    case Yaml11Kind::kInt:
    case Yaml11Kind::kBool:
      return v.integer ? "n" + std::to_string(*v.integer) : "n" + v.text;  // too large: its decimal text
    case Yaml11Kind::kFloat:
      if (std::isfinite(v.real) && v.real == std::trunc(v.real) && std::fabs(v.real) < 9e18) {
        return "n" + std::to_string(static_cast<long long>(v.real));
      }
      if (std::isnan(v.real)) return "nan" + std::to_string(node);  // nan != nan, but an alias is the same object
      return "f" + v.text;
    case Yaml11Kind::kStr:
      return "s" + v.text;
    case Yaml11Kind::kNull:
      return "z";
    default:
      return "d" + v.text;
  }
}

// The entries of a mapping as a Python dict holds them: each distinct key
// once, at its first place, with the value of its last entry. Linear in
// the entries (a hash of KeyOf).
std::vector<std::pair<size_t, size_t>> DictEntries(const std::vector<Node>& nodes, const Node& map) {
  std::vector<std::pair<size_t, size_t>> out;
  std::unordered_map<std::string, size_t> seen;  // KeyOf -> its place in out
  for (size_t k = 0; k + 1 < map.children.size(); k += 2) {
    const auto [it, inserted] = seen.try_emplace(KeyOf(ValueOf(nodes[map.children[k]]), map.children[k]), out.size());
    if (inserted) {
      out.emplace_back(map.children[k], map.children[k + 1]);
    } else {
      out[it->second].second = map.children[k + 1];
    }
  }
  return out;
}

// Python's int() of a key's value; nullopt where it raises (or for what
// avdet does not convert: digits that are not ASCII).
std::optional<long long> PythonInt(const Value& v) {
  switch (v.kind) {
    case Yaml11Kind::kInt:
    case Yaml11Kind::kBool:
      return v.integer;
    case Yaml11Kind::kFloat:
      if (!std::isfinite(v.real) || std::fabs(v.real) > 9e15) return std::nullopt;
      return static_cast<long long>(std::trunc(v.real));
    case Yaml11Kind::kStr: {
      // int(str): surrounding whitespace, a sign, decimal digits with single
      // underscores between them.
      std::string_view s = v.text;
      const std::string_view space = " \t\n\r\v\f\x1c\x1d\x1e\x1f";
      const size_t first = s.find_first_not_of(space);
      if (first == std::string_view::npos) return std::nullopt;
      s = s.substr(first, s.find_last_not_of(space) - first + 1);
      bool negative = false;
      if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
        negative = s[0] == '-';
        s.remove_prefix(1);
      }
      if (s.empty() || s.front() == '_' || s.back() == '_' || s.find("__") != std::string_view::npos) return std::nullopt;
      std::string digits;
      for (char c : s) {
        if (c == '_') continue;
        if (c < '0' || c > '9') return std::nullopt;
        digits.push_back(c);
      }
      const size_t nonzero = digits.find_first_not_of('0');
      if (nonzero == std::string::npos) return 0;
      if (digits.size() - nonzero > 15) return std::nullopt;  // past any class index: refused alike
      long long x = 0;
      std::from_chars(digits.data() + nonzero, digits.data() + digits.size(), x);
      return negative ? -x : x;
    }
    default:
      return std::nullopt;
  }
}

}  // namespace

std::vector<std::string> ReadDataYamlNames(const std::string& path) {
  std::string text;
  ReadBoundedTextFile(path, "an Ultralytics data.yaml", kMaxYoloTextFileBytes, &text);
  std::string_view view = text;
  // PyYAML skips a byte-order mark at the very start only.
  if (view.starts_with("\xEF\xBB\xBF")) view.remove_prefix(3);
  std::vector<Position> tabs, boms;
  std::vector<size_t> line_starts;
  CheckText(path, view, &tabs, &boms, &line_starts);
  if (!boms.empty()) {
    throw InputError(path, Where(boms[0].line, boms[0].column),
                     "a byte-order mark (U+FEFF) starting a line, which libyaml skips and PyYAML reads; remove it");
  }
  const Document document = Compose(path, view, tabs);
  const std::vector<Node>& nodes = document.nodes;
  // A tab is read alike only inside a quoted scalar. The scalars come in
  // the document's order, so each tab is looked up among their starts.
  std::vector<std::pair<Position, Position>> quoted;
  for (const Node& n : nodes) {
    if (n.kind == Node::kScalar && n.quoted) quoted.emplace_back(n.start, n.end);
  }
  for (const Position& tab : tabs) {
    const auto after = std::upper_bound(quoted.begin(), quoted.end(), tab,
                                        [](const Position& t, const auto& range) { return t < range.first; });
    const bool inside = after != quoted.begin() && std::prev(after)->first < tab && tab < std::prev(after)->second;
    if (!inside) throw InputError(path, Where(tab.line, tab.column), kTabRefused);
  }
  CheckScannerDifferences(path, view, line_starts, nodes);
  CheckNodes(path, nodes);
  if (!document.root || nodes[*document.root].kind != Node::kMapping) {
    const Position at = document.root ? nodes[*document.root].start : Position{};
    throw InputError(path, document.root ? LineOf(at.line) : "", "expected a YAML mapping holding names:");
  }
  const Node& root = nodes[*document.root];
  std::optional<size_t> names_id, nc_id;
  // A key twice: PyYAML (Ultralytics) takes the last; refused, so that a
  // data.yaml says what it means once.
  {
    std::unordered_map<std::string, size_t> first;  // KeyOf -> the key's node
    for (size_t k = 0; k < root.children.size(); k += 2) {
      const auto [it, inserted] = first.try_emplace(KeyOf(ValueOf(nodes[root.children[k]]), root.children[k]), root.children[k]);
      if (!inserted) {
        throw InputError(path, LineOf(nodes[root.children[k]].start.line),
                         "the key " + YamlQuoted(nodes[root.children[k]].value) + " appears twice (first on line " +
                             std::to_string(nodes[it->second].start.line + 1) +
                             "); PyYAML would take the last, so give it once");
      }
    }
  }
  for (const auto& [key, value] : DictEntries(nodes, root)) {
    const Value k = ValueOf(nodes[key]);
    if (k.kind != Yaml11Kind::kStr) continue;
    if (k.text == "names") names_id = value;
    if (k.text == "nc") nc_id = value;
  }
  if (!names_id) throw InputError(path, "", "no names: entry; expected names: as a list or a map {index: name}");
  const Node& names = nodes[*names_id];
  const std::string names_where = "line " + std::to_string(names.start.line + 1);
  // A name: str() of a scalar's value.
  const auto name_of = [&](size_t id, const std::string& what) {
    const Node& node = nodes[id];
    const std::string where = LineOf(node.start.line);
    if (node.kind != Node::kScalar) throw InputError(path, where, what + " must be a name (a YAML scalar)");
    Value v = ValueOf(node);
    if (v.kind == Yaml11Kind::kNull) {
      throw InputError(path, where, what + " is empty (PyYAML would read the name None); expected a name");
    }
    if (v.kind == Yaml11Kind::kTimestamp) {
      throw InputError(path, where,
                       what + ": PyYAML reads " + YamlQuoted(node.value) +
                           " as a date and time, which it writes otherwise; quote the name");
    }
    if (v.text.find('\0') != std::string::npos) throw InputError(path, where, what + ": a name cannot hold a NUL character");
    return std::move(v.text);
  };
  std::vector<std::string> out;
  size_t count = 0;  // len(names) as YAML gave it
  if (names.kind == Node::kSequence) {
    count = names.children.size();
    for (size_t k = 0; k < names.children.size(); ++k) {
      if (k >= static_cast<size_t>(kMaxYoloClasses)) {
        throw InputError(path, names_where, "more than " + std::to_string(kMaxYoloClasses) + " names");
      }
      out.push_back(name_of(names.children[k], "names[" + std::to_string(k) + "]"));
    }
  } else if (names.kind == Node::kMapping) {
    count = DictEntries(nodes, names).size();
    std::vector<std::pair<size_t, size_t>> entries;  // every entry, a repeated key too (refused below)
    for (size_t k = 0; k + 1 < names.children.size(); k += 2) entries.emplace_back(names.children[k], names.children[k + 1]);
    std::map<long long, std::string> by_index;  // {int(k): str(v)}
    std::map<long long, size_t> line_of;        // each index's first line, for a repeated one
    for (const auto& [key, value] : entries) {
      const Node& k = nodes[key];
      const std::optional<long long> index = PythonInt(ValueOf(k));
      if (!index || *index < 0 || *index >= kMaxYoloClasses) {
        throw InputError(path, LineOf(k.start.line),
                         "names: a map's keys must be class indices 0.." + std::to_string(kMaxYoloClasses - 1) +
                             ", found " + YamlQuoted(k.value));
      }
      if (const auto it = line_of.find(*index); it != line_of.end()) {
        // PyYAML would keep the last; refused, as a repeated key.
        throw InputError(path, LineOf(k.start.line),
                         "names: index " + std::to_string(*index) + " appears twice (first on line " +
                             std::to_string(it->second + 1) + ")");
      }
      line_of[*index] = k.start.line;
      by_index[*index] = name_of(value, "names[" + std::to_string(*index) + "]");
    }
    const long long n = static_cast<long long>(by_index.size());
    if (n > 0 && by_index.rbegin()->first != n - 1) {
      std::string missing;
      size_t num_missing = 0;
      for (long long k = 0; k <= by_index.rbegin()->first && num_missing <= 10; ++k) {
        if (by_index.count(k)) continue;
        if (++num_missing <= 10) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
      }
      throw InputError(path, names_where,
                       "names: a map must hold every index 0.." + std::to_string(by_index.rbegin()->first) +
                           " without gaps; missing " + missing + (num_missing > 10 ? " and more" : ""));
    }
    for (auto& entry : by_index) out.push_back(std::move(entry.second));
  } else {
    throw InputError(path, names_where, "names: must be a list or a map {index: name}");
  }
  if (out.empty()) throw InputError(path, names_where, "names: holds no name");
  if (nc_id) {
    // As Ultralytics compares it: len(names) == nc, Python's == (3.0 and 3 alike).
    const Node& nc = nodes[*nc_id];
    bool equal = false;
    if (nc.kind == Node::kScalar) {
      const Value v = ValueOf(nc);
      if (v.kind == Yaml11Kind::kInt || v.kind == Yaml11Kind::kBool) {
        equal = v.integer && *v.integer == static_cast<long long>(count);
      } else if (v.kind == Yaml11Kind::kFloat) {
        equal = v.real == static_cast<double>(count);
      }
    }
    if (!equal) {
      throw InputError(path, "line " + std::to_string(nc.start.line + 1),
                       "nc: " + YamlQuoted(nc.kind == Node::kScalar ? nc.value : "(a list or a map)") +
                           " does not match the " + std::to_string(count) + " names");
    }
  }
  return out;
}

}  // namespace avdet
