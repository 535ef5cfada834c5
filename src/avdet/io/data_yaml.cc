#include "avdet/io/data_yaml.h"

#include <yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <regex>
#include <string_view>
#include <utility>

#include "avdet/core/error.h"
#include "avdet/io/json_text.h"
#include "avdet/io/text_file.h"
#include "avdet/io/yolo_reader.h"

namespace avdet {
namespace {

std::string YamlQuoted(std::string_view text, size_t limit = 60) {
  std::string out = "\"" + PrintableText(text.substr(0, limit));
  return out + (text.size() > limit ? "...\"" : "\"");
}

std::string LineOf(size_t line) { return "line " + std::to_string(line + 1); }

std::string Where(size_t line, size_t column) {
  return "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1);
}

// What PyYAML's SafeLoader makes of a plain (unquoted, untagged) scalar: its
// implicit resolvers (bool, int, float, null, timestamp, merge, value), and
// Python's str() of the value.
enum class Yaml11Kind { kStr, kInt, kFloat, kBool, kNull, kDate, kTimestamp, kRefused };

struct Yaml11Value {
  Yaml11Kind kind = Yaml11Kind::kStr;
  std::string text;           // str(value); for kRefused, why
  std::optional<long long> integer;  // a kInt's value, where it fits
};

// Python's repr() of a float: the shortest digits that round-trip, in
// positional notation for exponents -4..15, else d.ddde+XX.
std::string PythonFloatRepr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  if (x == 0) return std::signbit(x) ? "-0.0" : "0.0";
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof buf, std::fabs(x), std::chars_format::scientific).ptr;
  const std::string_view sci(buf, static_cast<size_t>(end - buf));
  const size_t e = sci.find('e');
  std::string digits;
  for (char c : sci.substr(0, e)) {
    if (c != '.') digits.push_back(c);
  }
  int exponent = 0;
  std::from_chars(sci.data() + e + 1 + (sci[e + 1] == '+' ? 1 : 0), sci.data() + sci.size(), exponent);
  const int point = exponent + 1;  // digits[0..point) before the point
  std::string out = x < 0 ? "-" : "";
  if (point <= -4 || point > 16) {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char exp_text[16];
    std::snprintf(exp_text, sizeof exp_text, "e%c%02d", exponent < 0 ? '-' : '+', std::abs(exponent));
    out += exp_text;
  } else if (point <= 0) {
    out += "0." + std::string(static_cast<size_t>(-point), '0') + digits;
  } else if (static_cast<size_t>(point) >= digits.size()) {
    out += digits + std::string(static_cast<size_t>(point) - digits.size(), '0') + ".0";
  } else {
    out += digits.substr(0, static_cast<size_t>(point)) + "." + digits.substr(static_cast<size_t>(point));
  }
  return out;
}

// A date (and time) PyYAML's construct_yaml_timestamp accepts: Python's
// datetime ranges.
bool IsValidYaml11Timestamp(const std::smatch& m) {
  const auto number = [&](int group) { return std::atoi(m[group].str().c_str()); };
  const int year = number(1), month = number(2), day = number(3);
  if (year < 1 || month < 1 || month > 12 || day < 1) return false;
  static constexpr int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (day > kDays[month - 1] || (month == 2 && day == 29 && !leap)) return false;
  if (!m[4].matched) return true;
  if (number(4) > 23 || number(5) > 59 || number(6) > 59) return false;
  return !m[8].matched || number(8) <= 23;
}

Yaml11Value ResolveYaml11Plain(const std::string& text) {
  static const std::regex kBool("yes|Yes|YES|no|No|NO|true|True|TRUE|false|False|FALSE|on|On|ON|off|Off|OFF");
  static const std::regex kInt(
      "[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+|[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+");
  static const std::regex kFloat(
      "[-+]?(?:[0-9][0-9_]*)\\.[0-9_]*(?:[eE][-+][0-9]+)?|\\.[0-9_]+(?:[eE][-+][0-9]+)?"
      "|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\\.[0-9_]*|[-+]?\\.(?:inf|Inf|INF)|\\.(?:nan|NaN|NAN)");
  static const std::regex kNull("~|null|Null|NULL|");
  static const std::regex kTimestamp(
      "([0-9]{4})-([0-9]{1,2})-([0-9]{1,2})"
      "(?:(?:[Tt]|[ ]+)([0-9]{1,2}):([0-9]{2}):([0-9]{2})(?:\\.[0-9]*)?(?:[ ]*(?:Z|([-+])([0-9]{1,2})(?::[0-9]{2})?))?)?");
  Yaml11Value value;
  value.text = text;
  // PyYAML's resolvers by first character: anything else is a string.
  if (!text.empty() && std::string_view("yYnNtTfFoO-+0123456789.~<=").find(text[0]) == std::string_view::npos) {
    return value;
  }
  // Only short scalars can be anything but a string; a long one of number
  // characters is refused rather than converted (std::regex recurses).
  if (text.size() > 256) {
    if (text.find_first_not_of("0123456789_:.+-eEbxabcdefABCDEF") == std::string::npos) {
      return {Yaml11Kind::kRefused, "a number too long to convert as PyYAML does", std::nullopt};
    }
    return value;
  }
  if (text == "<<" || text == "=") {
    return {Yaml11Kind::kRefused, "PyYAML's safe_load cannot read a plain " + text + "; quote it", std::nullopt};
  }
  if (std::regex_match(text, kNull)) return {Yaml11Kind::kNull, "None", std::nullopt};
  if (std::regex_match(text, kBool)) {
    const char c = text[0];
    const bool truth = c == 'y' || c == 'Y' || c == 't' || c == 'T' || text == "on" || text == "On" || text == "ON";
    return {Yaml11Kind::kBool, truth ? "True" : "False", std::nullopt};
  }
  std::string bare;  // without underscores and sign, as construct_yaml_int/float
  for (char c : text) {
    if (c != '_') bare.push_back(c);
  }
  const bool negative = !bare.empty() && bare[0] == '-';
  if (!bare.empty() && (bare[0] == '-' || bare[0] == '+')) bare.erase(0, 1);
  if (std::regex_match(text, kInt)) {
    unsigned __int128 magnitude = 0;
    bool fits = true;
    const auto add_digits = [&](std::string_view digits, unsigned base, unsigned __int128* out) {
      if (digits.empty()) return false;
      unsigned __int128 v = 0;
      for (char c : digits) {
        const unsigned d = c >= 'a' ? static_cast<unsigned>(c - 'a' + 10)
                           : c >= 'A' ? static_cast<unsigned>(c - 'A' + 10)
                                      : static_cast<unsigned>(c - '0');
        v = v * base + d;
        if (v > (static_cast<unsigned __int128>(1) << 64)) fits = false;
        if (!fits) return true;
      }
      *out = v;
      return true;
    };
    bool ok = true;
    std::string python;
    if (bare == "0") {
      magnitude = 0;
    } else if (bare.starts_with("0b")) {
      ok = add_digits(std::string_view(bare).substr(2), 2, &magnitude);
    } else if (bare.starts_with("0x")) {
      ok = add_digits(std::string_view(bare).substr(2), 16, &magnitude);
    } else if (bare[0] == '0') {
      ok = add_digits(bare, 8, &magnitude);
    } else if (bare.find(':') != std::string::npos) {
      size_t from = 0;
      while (fits) {
        const size_t to = bare.find(':', from);
        unsigned __int128 part = 0;
        add_digits(std::string_view(bare).substr(from, to == std::string::npos ? std::string::npos : to - from), 10,
                   &part);
        magnitude = magnitude * 60 + part;
        if (magnitude > (static_cast<unsigned __int128>(1) << 64)) fits = false;
        if (to == std::string::npos) break;
        from = to + 1;
      }
    } else {
      python = (negative ? "-" : "") + bare;  // decimal: the digits themselves
      if (bare.size() <= 18) {
        long long v = 0;
        std::from_chars(bare.data(), bare.data() + bare.size(), v);
        value.integer = negative ? -v : v;
      }
      return {Yaml11Kind::kInt, python, value.integer};
    }
    if (!ok) return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to an integer", std::nullopt};
    if (!fits) return {Yaml11Kind::kRefused, "an integer too large to convert as PyYAML does", std::nullopt};
    char digits[48];
    char* p = digits + sizeof digits;
    unsigned __int128 m = magnitude;
    do {
      *--p = static_cast<char>('0' + static_cast<int>(m % 10));
      m /= 10;
    } while (m != 0);
    python = (negative && magnitude != 0 ? "-" : "") + std::string(p, digits + sizeof digits);
    if (magnitude < (static_cast<unsigned __int128>(1) << 62)) {
      value.integer = static_cast<long long>(magnitude) * (negative ? -1 : 1);
    }
    return {Yaml11Kind::kInt, python, value.integer};
  }
  if (std::regex_match(text, kFloat)) {
    std::string lower = bare;
    for (char& c : lower) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    const auto python_float = [](const std::string& digits, double* out) {
      if (digits.empty()) return false;
      char* end = nullptr;
      *out = std::strtod(digits.c_str(), &end);
      return end == digits.c_str() + digits.size();
    };
    double x = 0;
    if (lower == ".inf") {
      x = HUGE_VAL;
    } else if (lower == ".nan") {
      x = std::nan("");
    } else if (lower.find(':') != std::string::npos) {
      std::vector<std::string> parts;
      size_t from = 0;
      for (;;) {
        const size_t to = lower.find(':', from);
        parts.push_back(lower.substr(from, to == std::string::npos ? std::string::npos : to - from));
        if (to == std::string::npos) break;
        from = to + 1;
      }
      double base = 1;
      for (size_t k = parts.size(); k-- > 0;) {
        double part = 0;
        if (!python_float(parts[k], &part)) {
          return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to a number", std::nullopt};
        }
        x += part * base;
        base *= 60;
      }
    } else if (!python_float(lower, &x)) {
      return {Yaml11Kind::kRefused, "PyYAML cannot convert " + text + " to a number", std::nullopt};
    }
    return {Yaml11Kind::kFloat, PythonFloatRepr(negative ? -x : x), std::nullopt};
  }
  if (std::smatch m; std::regex_match(text, m, kTimestamp)) {
    if (!IsValidYaml11Timestamp(m)) {
      return {Yaml11Kind::kRefused, "PyYAML reads " + text + " as a date and cannot convert it", std::nullopt};
    }
    const bool date_only = !m[4].matched && m[2].length() == 2 && m[3].length() == 2;
    if (!m[4].matched && !date_only) return value;  // 2020-1-1 matches only the long form: a string
    return {date_only ? Yaml11Kind::kDate : Yaml11Kind::kTimestamp, text, std::nullopt};
  }
  return value;
}

// The UTF-8 sequence at text[i]: its length (0 where it is not UTF-8) and
// code point.
int Utf8Sequence(std::string_view text, size_t i, uint32_t* code) {
  const unsigned char c = static_cast<unsigned char>(text[i]);
  if (c < 0x80) {
    *code = c;
    return 1;
  }
  const int length = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 && c < 0xf0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
  if (length == 0 || i + static_cast<size_t>(length) > text.size()) return 0;
  uint32_t value = length == 2 ? c & 0x1fu : length == 3 ? c & 0x0fu : c & 0x07u;
  for (int k = 1; k < length; ++k) {
    const unsigned char next = static_cast<unsigned char>(text[i + static_cast<size_t>(k)]);
    if ((next & 0xc0) != 0x80) return 0;
    value = (value << 6) | (next & 0x3fu);
  }
  if ((length == 3 && value < 0x800) || (length == 4 && (value < 0x10000 || value > 0x10ffff)) ||
      (value >= 0xd800 && value <= 0xdfff)) {
    return 0;
  }
  *code = value;
  return length;
}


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
               std::vector<Position>* boms, std::vector<size_t>* line_starts) {
  Position at;
  line_starts->assign(1, 0);
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const auto refuse = [&](const std::string& what) { throw InputError(path, Where(at.line, at.column), what); };
    uint32_t code = c;
    int length = 1;
    if (c >= 0x80) {
      length = Utf8Sequence(text, i, &code);
      if (length == 0) refuse("a byte that is not UTF-8; PyYAML (Ultralytics) reads data.yaml as UTF-8");
    }
    const bool printable = code == 0x09 || code == 0x0a || code == 0x0d || (code >= 0x20 && code <= 0x7e) ||
                           code == 0x85 || (code >= 0xa0 && code <= 0xd7ff) || (code >= 0xe000 && code <= 0xfffd) ||
                           code >= 0x10000;
    if (!printable) refuse("a control character (U+" + std::to_string(code) + "); PyYAML refuses it");
    if (code == '\t') tabs->push_back(at);
    if (code == 0xfeff && at.column == 0) boms->push_back(at);
    i += static_cast<size_t>(length);
    // Line breaks as both count them: LF, CR LF, CR, NEL, LS, PS.
    const bool crlf = code == '\r' && i < text.size() && text[i] == '\n';
    if (crlf) ++i;
    if (code == '\n' || code == '\r' || code == 0x85 || code == 0x2028 || code == 0x2029) {
      ++at.line;
      at.column = 0;
      line_starts->push_back(i);
    } else {
      ++at.column;
    }
  }
}

constexpr const char* kTabRefused =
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

constexpr std::string_view kStrTag = "tag:yaml.org,2002:str";
constexpr std::string_view kSeqTag = "tag:yaml.org,2002:seq";
constexpr std::string_view kMapTag = "tag:yaml.org,2002:map";
constexpr size_t kMaxDepth = 200;
constexpr size_t kMaxNodes = 1'000'000;

class Parser {
 public:
  // `tabs`: where the text's tabs are (a parse error at one says so).
  Parser(const std::string& path, const std::vector<Position>& tabs) : path_(path), tabs_(tabs) {
    yaml_parser_initialize(&parser_);
  }
  ~Parser() { yaml_parser_delete(&parser_); }
  Parser(const Parser&) = delete;
  Parser& operator=(const Parser&) = delete;

  // The document's nodes; the root is nodes()[root()]. Throws InputError.
  void Compose(std::string_view text) {
    yaml_parser_set_input_string(&parser_, reinterpret_cast<const unsigned char*>(text.data()), text.size());
    yaml_parser_set_encoding(&parser_, YAML_UTF8_ENCODING);
    int documents = 0;
    std::vector<size_t> open;  // the collections being read
    for (;;) {
      yaml_event_t event;
      if (!yaml_parser_parse(&parser_, &event)) {
        const yaml_mark_t& m = parser_.problem_mark;
        if (std::find(tabs_.begin(), tabs_.end(), Position{m.line, m.column}) != tabs_.end()) {
          throw InputError(path_, Where(m.line, m.column), kTabRefused);
        }
        std::string what = "malformed YAML: ";
        if (parser_.context) {
          const yaml_mark_t& c = parser_.context_mark;
          what += std::string(parser_.context) + " from " + Where(c.line, c.column) + ", ";
        }
        what += parser_.problem ? parser_.problem : "a parse error";
        throw InputError(path_, Where(m.line, m.column), what);
      }
      struct Deleter {
        yaml_event_t* e;
        ~Deleter() { yaml_event_delete(e); }
      } deleter{&event};
      const Position start{event.start_mark.line, event.start_mark.column};
      const Position end{event.end_mark.line, event.end_mark.column};
      switch (event.type) {
        case YAML_STREAM_END_EVENT:
          return;
        case YAML_DOCUMENT_START_EVENT:
          if (++documents > 1) {
            throw InputError(path_, Where(start.line, start.column),
                             "a second YAML document; PyYAML's safe_load reads a data.yaml of one document");
          }
          anchors_.clear();
          break;
        case YAML_ALIAS_EVENT: {
          const std::string name = reinterpret_cast<const char*>(event.data.alias.anchor);
          const auto it = anchors_.find(name);
          if (it == anchors_.end()) {
            throw InputError(path_, Where(start.line, start.column), "the alias *" + YamlQuoted(name) + " has no anchor");
          }
          Attach(open, it->second, start);
          break;
        }
        case YAML_SCALAR_EVENT: {
          Node node;
          node.value.assign(reinterpret_cast<const char*>(event.data.scalar.value), event.data.scalar.length);
          node.tag = TagOf(event.data.scalar.tag);
          node.tagged = event.data.scalar.tag != nullptr;
          // PyYAML resolves a scalar tagged `!` as if plain, an empty one too
          // (libyaml's event leaves that one unresolved).
          node.resolve = event.data.scalar.plain_implicit != 0 || IsNonSpecific(event.data.scalar.tag);
          node.block = event.data.scalar.style == YAML_LITERAL_SCALAR_STYLE ||
                       event.data.scalar.style == YAML_FOLDED_SCALAR_STYLE;
          node.in_flow = !open.empty() && nodes_[open.back()].flow;
          node.quoted = event.data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
                        event.data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
          node.start = start;
          node.end = end;
          Attach(open, Add(std::move(node), event.data.scalar.anchor, start), start);
          break;
        }
        case YAML_SEQUENCE_START_EVENT:
        case YAML_MAPPING_START_EVENT: {
          const bool sequence = event.type == YAML_SEQUENCE_START_EVENT;
          if (open.size() >= kMaxDepth) {
            throw InputError(path_, Where(start.line, start.column),
                             "lists and maps nested more than " + std::to_string(kMaxDepth) + " deep");
          }
          Node node;
          node.kind = sequence ? Node::kSequence : Node::kMapping;
          node.tag = TagOf(sequence ? event.data.sequence_start.tag : event.data.mapping_start.tag);
          node.tagged = (sequence ? event.data.sequence_start.tag : event.data.mapping_start.tag) != nullptr;
          node.start = start;
          node.flow = sequence ? event.data.sequence_start.style == YAML_FLOW_SEQUENCE_STYLE
                               : event.data.mapping_start.style == YAML_FLOW_MAPPING_STYLE;
          const size_t id =
              Add(std::move(node), sequence ? event.data.sequence_start.anchor : event.data.mapping_start.anchor, start);
          Attach(open, id, start);
          open.push_back(id);
          break;
        }
        case YAML_SEQUENCE_END_EVENT:
        case YAML_MAPPING_END_EVENT:
          nodes_[open.back()].closed = true;
          open.pop_back();
          break;
        default:
          break;
      }
    }
  }

  const std::vector<Node>& nodes() const { return nodes_; }
  std::optional<size_t> root() const { return root_; }

 private:
  static bool IsNonSpecific(const unsigned char* tag) {
    return tag != nullptr && std::string_view(reinterpret_cast<const char*>(tag)) == "!";
  }
  static std::string TagOf(const unsigned char* tag) {
    if (tag == nullptr) return "";
    std::string t = reinterpret_cast<const char*>(tag);
    return t == "!" ? "" : t;
  }

  size_t Add(Node node, const unsigned char* anchor, Position at) {
    if (nodes_.size() >= kMaxNodes) {
      throw InputError(path_, Where(at.line, at.column), "more than " + std::to_string(kMaxNodes) + " YAML nodes");
    }
    nodes_.push_back(std::move(node));
    const size_t id = nodes_.size() - 1;
    if (anchor != nullptr) {
      const std::string name = reinterpret_cast<const char*>(anchor);
      if (!anchors_.emplace(name, id).second) {
        throw InputError(path_, Where(at.line, at.column),
                         "the anchor &" + YamlQuoted(name) + " is given twice; PyYAML refuses a repeated anchor");
      }
    }
    return id;
  }

  void Attach(const std::vector<size_t>& open, size_t id, Position) {
    if (open.empty()) {
      root_ = id;
      return;
    }
    nodes_[open.back()].children.push_back(id);
  }

  const std::string& path_;
  const std::vector<Position>& tabs_;
  yaml_parser_t parser_;
  std::vector<Node> nodes_;
  std::map<std::string, size_t> anchors_;
  std::optional<size_t> root_;
};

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

// The byte offset of a position (line_starts: each line's first byte).
size_t OffsetOf(std::string_view text, const std::vector<size_t>& line_starts, Position at) {
  if (at.line >= line_starts.size()) return text.size();
  size_t i = line_starts[at.line];
  for (size_t c = 0; c < at.column && i < text.size(); ++c) {
    uint32_t code = 0;
    const int length = Utf8Sequence(text, i, &code);
    i += length > 0 ? static_cast<size_t>(length) : 1;
  }
  return i;
}

// Where libyaml's scanner reads what PyYAML's refuses, or reads otherwise:
// a plain scalar holding ? inside [] or {} (PyYAML ends it there), a block
// scalar header (| or >) followed by a comment with no space before it.
void CheckScannerDifferences(const std::string& path, std::string_view text, const std::vector<size_t>& line_starts,
                             const std::vector<Node>& nodes) {
  for (const Node& node : nodes) {
    const std::string where = Where(node.start.line, node.start.column);
    if (node.tagged) {
      // PyYAML's tag runs to the next space, libyaml's ends at a flow
      // indicator or a quote as well: `[!,x]` is a tag !,x to one and ! to
      // the other.
      static constexpr std::string_view kTagCharacters =
          "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz-;/?:@&=+$_.!~*'()%<>#";
      size_t at = OffsetOf(text, line_starts, node.start);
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
      size_t at = OffsetOf(text, line_starts, node.start);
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

// Python's == between two hashable scalar values (dict keys).
bool SameKey(const Value& a, const Value& b) {
  const auto numeric = [](const Value& v) {
    return v.kind == Yaml11Kind::kInt || v.kind == Yaml11Kind::kBool || v.kind == Yaml11Kind::kFloat;
  };
  if (numeric(a) && numeric(b)) {
    if (a.kind == Yaml11Kind::kFloat || b.kind == Yaml11Kind::kFloat) {
      const auto as_double = [](const Value& v) {
        return v.kind == Yaml11Kind::kFloat ? v.real : v.integer ? static_cast<double>(*v.integer) : std::nan("");
      };
      return as_double(a) == as_double(b);
    }
    if (a.integer && b.integer) return *a.integer == *b.integer;
    return a.text == b.text;  // ints too large for long long: their decimal text
  }
  if (a.kind != b.kind) return false;
  return a.text == b.text;
}

// The entries of a mapping as a Python dict holds them: each distinct key
// once, at its first place, with the value of its last entry.
std::vector<std::pair<size_t, size_t>> DictEntries(const std::vector<Node>& nodes, const Node& map) {
  std::vector<std::pair<size_t, size_t>> out;
  std::vector<Value> keys;
  for (size_t k = 0; k + 1 < map.children.size(); k += 2) {
    const Value key = ValueOf(nodes[map.children[k]]);
    const auto it = std::find_if(keys.begin(), keys.end(), [&](const Value& seen) { return SameKey(seen, key); });
    if (it != keys.end()) {
      out[static_cast<size_t>(it - keys.begin())].second = map.children[k + 1];
    } else {
      keys.push_back(key);
      out.emplace_back(map.children[k], map.children[k + 1]);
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
  Parser parser(path, tabs);
  parser.Compose(view);
  const std::vector<Node>& nodes = parser.nodes();
  // A tab is read alike only inside a quoted scalar.
  for (const Position& tab : tabs) {
    const bool quoted = std::any_of(nodes.begin(), nodes.end(), [&](const Node& n) {
      return n.kind == Node::kScalar && n.quoted && n.start < tab && tab < n.end;
    });
    if (!quoted) {
      throw InputError(path, Where(tab.line, tab.column), kTabRefused);
    }
  }
  CheckScannerDifferences(path, view, line_starts, nodes);
  CheckNodes(path, nodes);
  if (!parser.root() || nodes[*parser.root()].kind != Node::kMapping) {
    const Position at = parser.root() ? nodes[*parser.root()].start : Position{};
    throw InputError(path, parser.root() ? LineOf(at.line) : "", "expected a YAML mapping holding names:");
  }
  const Node& root = nodes[*parser.root()];
  std::optional<size_t> names_id, nc_id;
  // A key twice: PyYAML (Ultralytics) takes the last; refused, so that a
  // data.yaml says what it means once.
  for (size_t k = 0; k < root.children.size(); k += 2) {
    const Value key = ValueOf(nodes[root.children[k]]);
    for (size_t j = 0; j < k; j += 2) {
      if (SameKey(ValueOf(nodes[root.children[j]]), key)) {
        throw InputError(path, LineOf(nodes[root.children[k]].start.line),
                         "the key " + YamlQuoted(nodes[root.children[k]].value) + " appears twice (first on line " +
                             std::to_string(nodes[root.children[j]].start.line + 1) +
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
