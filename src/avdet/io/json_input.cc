#include "avdet/io/json_input.h"

#include <cmath>
#include <optional>
#include <vector>

#include "avdet/io/json_document.h"

namespace avdet {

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

namespace {
simdjson::ondemand::parser& ThreadParser() {
  thread_local simdjson::ondemand::parser parser;
  return parser;
}
}  // namespace

void ReserveThreadParser(size_t bytes) {
  simdjson::ondemand::parser& parser = ThreadParser();
  if (parser.capacity() >= bytes) return;
  const simdjson::error_code error = parser.allocate(bytes);
  static_cast<void>(error);  // on failure iterate() allocates again and reports it
}

JsonInput::JsonInput(std::string path) : path_(std::move(path)), file_(std::make_unique<MappedFile>(path_)) {
  text_ = file_->view();
  try {
    Start(ThreadParser(), file_->padded());
  } catch (const InputError&) {
    file_->CheckUnchanged();  // zeros where the file shrank are no fault of its text
    throw;
  }
}

JsonInput::JsonInput(std::string path, OwnParser)
    : path_(std::move(path)),
      file_(std::make_unique<MappedFile>(path_)),
      own_parser_(std::make_unique<simdjson::ondemand::parser>()) {
  text_ = file_->view();
  try {
    Start(*own_parser_, file_->padded());
  } catch (const InputError&) {
    file_->CheckUnchanged();
    throw;
  }
}

void JsonInput::CheckUnchanged() const {
  if (file_) file_->CheckUnchanged();
}

JsonInput::JsonInput(std::string path, simdjson::padded_string_view text)
    : path_(std::move(path)), text_(text.data(), text.size()) {
  Start(ThreadParser(), text);
}

JsonInput::JsonInput(std::string path, simdjson::padded_string_view text, OwnParser)
    : path_(std::move(path)),
      text_(text.data(), text.size()),
      own_parser_(std::make_unique<simdjson::ondemand::parser>()) {
  Start(*own_parser_, text);
}

void JsonInput::Start(simdjson::ondemand::parser& parser, simdjson::padded_string_view text) {
  if (text_.empty()) throw InputError(path_, "", "empty file, expected JSON");
  CheckJsonText(path_, text_);
  const simdjson::error_code error = parser.iterate(text).get(document_);
  if (error) Fail(error, JsonPath{}, "a JSON document");
}

void JsonInput::Fail(const JsonPath& where, const std::string& what) const {
  CheckUnchanged();
  throw InputError(path_, where.ToString(), what);
}

void JsonInput::Fail(simdjson::error_code error, const JsonPath& where,
                     std::string_view expected) {
  CheckUnchanged();
  if (error != simdjson::INCORRECT_TYPE && error != simdjson::NUMBER_OUT_OF_RANGE) {
    auto syntax = LocateJsonSyntaxError(text_);
    // A number out of range is named by its JSON path below.
    if (syntax && !(error == simdjson::NUMBER_ERROR && syntax->second.find("out of range") != std::string::npos)) {
      throw InputError(path_, syntax->first, syntax->second);
    }
  }
  if (error == simdjson::NUMBER_ERROR || error == simdjson::NUMBER_OUT_OF_RANGE) {
    Fail(where, "expected " + std::string(expected) + ", found a number out of range");
  }
  Fail(where, "expected " + std::string(expected) + " (" +
                  std::string(simdjson::error_message(error)) + ")");
}

std::string JsonInput::DescribeType(simdjson::ondemand::value v) {
  simdjson::ondemand::json_type type;
  // A value without a type is malformed JSON (a NaN literal, say): locate it.
  if (const auto error = v.type().get(type)) Fail(error, JsonPath{}, "a JSON value");
  switch (type) {
    case simdjson::ondemand::json_type::array: return "an array";
    case simdjson::ondemand::json_type::object: return "an object";
    case simdjson::ondemand::json_type::number: return "a number";
    case simdjson::ondemand::json_type::string: return "a string";
    case simdjson::ondemand::json_type::boolean: return "a boolean";
    case simdjson::ondemand::json_type::null: return "null";
  }
  return "an unknown value";
}

simdjson::ondemand::object JsonInput::ObjectFault(simdjson::ondemand::value v, const JsonPath& where) {
  simdjson::ondemand::object o;
  const auto error = v.get_object().get(o);
  if (error == simdjson::INCORRECT_TYPE) Fail(where, "expected an object, found " + DescribeType(v));
  if (error) Fail(error, where, "an object");
  return o;
}

simdjson::ondemand::array JsonInput::ArrayFault(simdjson::ondemand::value v, const JsonPath& where) {
  simdjson::ondemand::array a;
  const auto error = v.get_array().get(a);
  if (error == simdjson::INCORRECT_TYPE) Fail(where, "expected an array, found " + DescribeType(v));
  if (error) Fail(error, where, "an array");
  return a;
}

std::string_view JsonInput::StringFault(simdjson::ondemand::value v, const JsonPath& where) {
  std::string_view s;
  const auto error = v.get_string().get(s);
  if (error == simdjson::INCORRECT_TYPE) Fail(where, "expected a string, found " + DescribeType(v));
  if (error) Fail(error, where, "a string");
  return s;
}

int64_t JsonInput::IntegerFault(simdjson::ondemand::value v, const JsonPath& where) {
  int64_t i;
  auto error = v.get_int64().get(i);
  if (!error) return i;
  if (error == simdjson::INCORRECT_TYPE || error == simdjson::NUMBER_OUT_OF_RANGE) {
    double d;
    if (!v.get_double().get(d) && std::isfinite(d) && d == std::floor(d) &&
        std::fabs(d) < 9.0e15) {
      return static_cast<int64_t>(d);  // 3.0 reads as 3
    }
    const std::string type = DescribeType(v);
    if (type == "a number") {
      std::string_view token = v.raw_json_token();
      while (!token.empty() && (token.back() == ' ' || token.back() == '\n' || token.back() == '\r' || token.back() == '\t')) {
        token.remove_suffix(1);
      }
      Fail(where, "expected an integer of at most 15 digits, found " + std::string(token.substr(0, 40)));
    }
    Fail(where, "expected an integer, found " + type);
  }
  Fail(error, where, "an integer");
}

double JsonInput::NumberFault(simdjson::ondemand::value v, const JsonPath& where) {
  double d;
  const auto error = v.get_double().get(d);
  if (error == simdjson::INCORRECT_TYPE) Fail(where, "expected a number, found " + DescribeType(v));
  if (error) Fail(error, where, "a finite number");
  if (!std::isfinite(d)) Fail(where, "expected a finite number");
  return d;
}

void JsonInput::ReleaseRead() {
  const char* location = nullptr;
  if (!file_ || document_.current_location().get(location)) return;
  // A margin behind the walk: what it reads next lies ahead of it.
  constexpr size_t kMargin = size_t{1} << 16;
  const size_t at = static_cast<size_t>(location - text_.data());
  if (at < released_ + 2 * kMargin) return;
  file_->Release(released_, at - kMargin);
  released_ = at - kMargin;
}

simdjson::ondemand::object JsonInput::RootObject() {
  simdjson::ondemand::object o;
  const auto error = document_.get_object().get(o);
  if (error == simdjson::INCORRECT_TYPE) Fail(JsonPath{}, "expected an object at the top level");
  if (error) Fail(error, JsonPath{}, "an object");
  return o;
}

simdjson::ondemand::array JsonInput::RootArray() {
  simdjson::ondemand::array a;
  const auto error = document_.get_array().get(a);
  if (error == simdjson::INCORRECT_TYPE) Fail(JsonPath{}, "expected an array at the top level");
  if (error) Fail(error, JsonPath{}, "an array");
  return a;
}

void JsonInput::ExpectEnd() {
  CheckUnchanged();
  // At the end of the document there is no location left.
  const char* location = nullptr;
  if (document_.current_location().get(location) != simdjson::OUT_OF_BOUNDS) {
    if (auto syntax = LocateJsonSyntaxError(text_)) {
      throw InputError(path_, syntax->first, syntax->second);
    }
    Fail(JsonPath{}, "unexpected content after the top-level value");
  }
}

}  // namespace avdet
