#include "avdet/io/json_document.h"

#include <stdexcept>

#include <algorithm>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/mapped_file.h"

namespace avdet {
namespace {

// Line and column (1-based) of byte `offset` in `text`.
std::string LineColumn(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  size_t line = 1, column = 1;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace

std::optional<std::pair<std::string, std::string>> LocateJsonSyntaxError(std::string_view text) {
  try {
    [[maybe_unused]] const auto doc = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
      return std::pair{std::string("line 1, column 1"), std::string("the file is empty; expected JSON")};
    }
    const size_t at = e.byte > 0 ? e.byte - 1 : 0;
    const std::string_view rest = text.substr(std::min(at, text.size()));
    for (std::string_view bad : {"NaN", "Infinity", "-Infinity", "-NaN", "inf", "-inf", "nan"}) {
      if (rest.starts_with(bad)) {
        return std::pair{LineColumn(text, at),
                         "'" + std::string(bad) + "' is not a JSON number; expected a finite number"};
      }
    }
    std::string detail = e.what();
    const size_t pos = detail.find("syntax error");
    if (pos != std::string::npos) detail = detail.substr(pos);
    return std::pair{LineColumn(text, at), "malformed JSON: " + PrintableText(detail)};
  } catch (const nlohmann::json::out_of_range& e) {
    // "number overflow parsing '1e400'": locate the number.
    const std::string detail = e.what();
    const size_t open = detail.find("parsing '");
    if (open != std::string::npos) {
      const size_t start = open + 9, close = detail.find('\'', start);
      const std::string number = detail.substr(start, close - start);
      const size_t at = text.find(number);
      if (!number.empty() && at != std::string_view::npos) {
        return std::pair{LineColumn(text, at), "the number " + PrintableText(number) + " is out of range; expected a finite number"};
      }
    }
    return std::pair{std::string(), "a number is out of range: " + PrintableText(detail)};
  } catch (const nlohmann::json::exception& e) {
    return std::pair{std::string(), std::string("malformed JSON: ") + PrintableText(e.what())};
  }
  return std::nullopt;
}

void CheckJsonText(const std::string& path, std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") {
    throw InputError(path, "byte 0",
                     "the file starts with a UTF-8 byte-order mark, which JSON does not allow; save it without one");
  }
  const size_t nul = text.find('\0');
  if (nul != std::string_view::npos) {
    throw InputError(path, "byte " + std::to_string(nul), "a NUL byte; JSON text cannot hold one (is this a JSON file?)");
  }
}

nlohmann::ordered_json ReadJsonDocument(const std::string& path, const std::string& what,
                                        const nlohmann::ordered_json::parser_callback_t& callback) {
  if (path.empty()) throw std::invalid_argument("no path given for " + what);
  const MappedFile file(path);  // InputError for a missing file or a directory
  const std::string_view text = file.view();
  try {
    CheckJsonText(path, text);
  } catch (const InputError&) {
    file.CheckUnchanged();  // zeros where the file shrank are no fault of its text
    throw;
  }
  // A key twice in one object is refused: JSON leaves its meaning open
  // (nlohmann keeps the last, other readers the first).
  struct Object {
    std::vector<std::string> keys;
    std::string key;  // the member being read
  };
  std::vector<Object> objects;
  const auto where = [&] {
    std::string w;
    for (size_t i = 0; i + 1 < objects.size(); ++i) w += (w.empty() ? "" : ".") + PrintableText(objects[i].key);
    return w.empty() ? std::string("$") : w;
  };
  const nlohmann::ordered_json::parser_callback_t checked = [&](int depth, nlohmann::ordered_json::parse_event_t event,
                                                               nlohmann::ordered_json& parsed) {
    using Event = nlohmann::ordered_json::parse_event_t;
    if (event == Event::object_start) objects.emplace_back();
    if (event == Event::object_end && !objects.empty()) objects.pop_back();
    if (event == Event::key && !objects.empty() && parsed.is_string()) {
      Object& object = objects.back();
      const std::string& key = parsed.get_ref<const std::string&>();
      if (std::find(object.keys.begin(), object.keys.end(), key) != object.keys.end()) {
        throw InputError(path, where(), "the key " + PrintableText("\"" + key + "\"") +
                                            " appears twice in one object; expected each key once (" + what + ")");
      }
      object.keys.push_back(key);
      object.key = key;
    }
    return callback ? callback(depth, event, parsed) : true;
  };
  try {
    nlohmann::ordered_json doc = nlohmann::ordered_json::parse(text.begin(), text.end(), checked);
    file.CheckUnchanged();
    return doc;
  } catch (const InputError&) {
    file.CheckUnchanged();
    throw;
  } catch (const nlohmann::json::exception&) {
    file.CheckUnchanged();
    if (auto syntax = LocateJsonSyntaxError(text)) throw InputError(path, syntax->first, syntax->second + " (" + what + ")");
    throw InputError(path, "", "cannot read " + what);
  }
}

std::string StringMember(const nlohmann::ordered_json& object, const std::string& name,
                         const std::string& file, const std::string& where, const std::string& fallback) {
  const auto it = object.find(name);
  if (it == object.end()) return fallback;
  if (!it->is_string()) throw InputError(file, where.empty() ? name : where + "." + name, "expected a string");
  return it->get<std::string>();
}

}  // namespace avdet
