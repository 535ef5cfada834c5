#include "avdet/io/yaml_compose.h"

#include <yaml.h>

#include <algorithm>
#include <map>

#include "avdet/core/error.h"
#include "avdet/io/json_text.h"

namespace avdet::yaml_compose {
namespace {

std::string AnchorQuoted(std::string_view text) { return "\"" + PrintableText(text.substr(0, 60)) + "\""; }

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
            throw InputError(path_, Where(start.line, start.column), "the alias *" + AnchorQuoted(name) + " has no anchor");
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
                         "the anchor &" + AnchorQuoted(name) + " is given twice; PyYAML refuses a repeated anchor");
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

}  // namespace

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


Document Compose(const std::string& path, std::string_view text, const std::vector<Position>& tabs) {
  Parser parser(path, tabs);
  parser.Compose(text);
  return {parser.nodes(), parser.root()};
}

}  // namespace avdet::yaml_compose
