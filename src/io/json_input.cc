#include "avdet/io/json_input.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <vector>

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

std::string JsonPath::ToString() const {
  std::vector<const JsonPath*> chain;
  for (const JsonPath* p = this; p != nullptr; p = p->parent) chain.push_back(p);
  std::string out;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const JsonPath& p = **it;
    if (p.parent == nullptr) continue;  // the root
    if (p.index >= 0) {
      out += "[" + std::to_string(p.index) + "]";
    } else {
      if (!out.empty()) out += ".";
      out += p.field;
    }
  }
  return out.empty() ? "$" : out;
}

std::string_view JsonTypeName(simdjson::dom::element e) {
  switch (e.type()) {
    case simdjson::dom::element_type::ARRAY: return "an array";
    case simdjson::dom::element_type::OBJECT: return "an object";
    case simdjson::dom::element_type::INT64:
    case simdjson::dom::element_type::UINT64: return "an integer";
    case simdjson::dom::element_type::DOUBLE: return "a number";
    case simdjson::dom::element_type::STRING: return "a string";
    case simdjson::dom::element_type::BOOL: return "a boolean";
    case simdjson::dom::element_type::NULL_VALUE: return "null";
  }
  return "an unknown value";
}

JsonInput::JsonInput(std::string path) : path_(std::move(path)) {
  auto loaded = simdjson::padded_string::load(path_);
  if (loaded.error()) {
    throw InputError(path_, "", "cannot read file (" +
                                    std::string(simdjson::error_message(loaded.error())) + ")");
  }
  text_ = std::move(loaded).value_unsafe();
  auto parsed = parser_.parse(text_);
  if (!parsed.error()) {
    root_ = parsed.value_unsafe();
    return;
  }
  // Locate the fault with nlohmann-json, which reports byte positions.
  const std::string_view view(text_.data(), text_.size());
  try {
    [[maybe_unused]] const auto unused = nlohmann::json::parse(view.begin(), view.end());
  } catch (const nlohmann::json::parse_error& e) {
    const size_t at = e.byte > 0 ? e.byte - 1 : 0;
    std::string what = "invalid JSON";
    const std::string_view rest = view.substr(std::min(at, view.size()));
    for (std::string_view bad : {"NaN", "Infinity", "-Infinity", "inf", "-inf", "nan"}) {
      if (rest.starts_with(bad)) {
        what = "'" + std::string(bad) + "' is not a JSON number; expected a finite number";
        break;
      }
    }
    if (what == "invalid JSON") {
      // nlohmann's message names what it expected; drop its own prefix.
      std::string detail = e.what();
      const size_t colon = detail.find("syntax error");
      what += ": " + (colon == std::string::npos ? detail : detail.substr(colon));
    }
    throw InputError(path_, LineColumn(view, at), what);
  } catch (const nlohmann::json::exception&) {
  }
  throw InputError(path_, "", "invalid JSON (" +
                                  std::string(simdjson::error_message(parsed.error())) +
                                  "; a number may be out of range)");
}

void JsonInput::Fail(const JsonPath& where, const std::string& what) const {
  throw InputError(path_, where.ToString(), what);
}

simdjson::dom::object JsonInput::Object(simdjson::dom::element e, const JsonPath& where) const {
  simdjson::dom::object o;
  if (e.get(o) != simdjson::SUCCESS) {
    Fail(where, "expected an object, found " + std::string(JsonTypeName(e)));
  }
  return o;
}

simdjson::dom::array JsonInput::Array(simdjson::dom::element e, const JsonPath& where) const {
  simdjson::dom::array a;
  if (e.get(a) != simdjson::SUCCESS) {
    Fail(where, "expected an array, found " + std::string(JsonTypeName(e)));
  }
  return a;
}

std::string_view JsonInput::String(simdjson::dom::element e, const JsonPath& where) const {
  std::string_view s;
  if (e.get(s) != simdjson::SUCCESS) {
    Fail(where, "expected a string, found " + std::string(JsonTypeName(e)));
  }
  return s;
}

int64_t JsonInput::Integer(simdjson::dom::element e, const JsonPath& where) const {
  int64_t i;
  if (e.get(i) == simdjson::SUCCESS) return i;
  double d;
  if (e.get(d) == simdjson::SUCCESS && std::isfinite(d) && d == std::floor(d) &&
      std::fabs(d) < 9.0e15) {
    return static_cast<int64_t>(d);  // 3.0 is accepted as 3
  }
  Fail(where, "expected an integer, found " + std::string(JsonTypeName(e)));
}

double JsonInput::Number(simdjson::dom::element e, const JsonPath& where) const {
  double d;
  if (e.get(d) != simdjson::SUCCESS) {
    Fail(where, "expected a number, found " + std::string(JsonTypeName(e)));
  }
  if (!std::isfinite(d)) Fail(where, "expected a finite number");
  return d;
}

simdjson::dom::element JsonInput::Member(simdjson::dom::object o, std::string_view name,
                                         const JsonPath& where) const {
  simdjson::dom::element e;
  if (o[name].get(e) != simdjson::SUCCESS) {
    Fail(where, "missing required field \"" + std::string(name) + "\"");
  }
  return e;
}

}  // namespace avdet
