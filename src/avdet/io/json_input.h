// Reading JSON input files with positions in every error.
//
// The file is mapped (mapped_file.h) and walked once with simdjson's On
// Demand API; values are read through the typed getters below, which throw
// InputError naming the file, the JSON path ("[12].bbox[2]",
// "annotations[3].image_id") and what was expected. When simdjson reports
// malformed JSON, the text is parsed again with nlohmann-json to name the
// line and column of the fault. Values of members a reader does not use
// are skipped by structure (brackets and strings), not validated.
//
// Each thread keeps one parser for all its inputs, so that reading a second
// file reuses the buffers of the first; a thread reads one JsonInput at a
// time. An input opened with its own parser (kOwnParser) may be opened on
// one thread and walked on another, and frees the parser's index with
// itself (the COCO ground-truth reader's, whose file may be large). A view
// of text owned elsewhere (the chunks of a results file, coco_reader.h)
// walks with the thread's parser.
#pragma once

#include <simdjson.h>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "avdet/core/error.h"
#include "avdet/io/mapped_file.h"

namespace avdet {

// A JSON path built on the stack as a reader descends: an object member
// (field) or an array element (index) below `parent`.
struct JsonPath {
  const JsonPath* parent = nullptr;
  std::string_view field;  // used when index < 0
  int64_t index = -1;

  JsonPath Field(std::string_view name) const { return JsonPath{this, name, -1}; }
  JsonPath Index(int64_t i) const { return JsonPath{this, {}, i}; }
  std::string ToString() const;  // "$" for the root
};

// Makes this thread's parser ready for texts of up to `bytes` at once, so
// that a run of inputs of about that size (the chunks of one file) allocates
// its buffers once rather than each time one is a little larger.
void ReserveThreadParser(size_t bytes);

class JsonInput {
 public:
  // Maps `path` and starts the walk (simdjson's index of the whole text);
  // throws InputError if it cannot be read.
  explicit JsonInput(std::string path);
  struct OwnParser {};
  static constexpr OwnParser kOwnParser{};
  JsonInput(std::string path, OwnParser);
  // A view of text owned elsewhere (a part of a mapped file) with at least
  // SIMDJSON_PADDING readable bytes after it, walked with this thread's
  // parser; `path` names it in messages, positions count from its start.
  JsonInput(std::string path, simdjson::padded_string_view text);
  // The same walked with a parser of its own (for a view that may be long:
  // its index goes with the input).
  JsonInput(std::string path, simdjson::padded_string_view text, OwnParser);

  const std::string& path() const { return path_; }
  size_t text_size() const { return text_.size(); }
  simdjson::ondemand::document& document() { return document_; }

  // Throws InputError when the mapped file shrank while it was read
  // (mapped_file.h); Fail and ExpectEnd call it first. Nothing for a view.
  void CheckUnchanged() const;

  [[noreturn]] void Fail(const JsonPath& where, const std::string& what) const;
  // Fails for a simdjson error met at `where` while expecting `expected`
  // ("an array", "a number", ...): malformed JSON gets a line and column.
  [[noreturn]] void Fail(simdjson::error_code error, const JsonPath& where,
                         std::string_view expected);

  // The typed getters: the common case inline (a reader calls them once
  // per value), the faults out of line. A failed get leaves the value where
  // it was, so the out-of-line half reads it again to describe it.
  [[gnu::always_inline]] simdjson::ondemand::object Object(simdjson::ondemand::value v, const JsonPath& where) {
    simdjson::ondemand::object o;
    if (v.get_object().get(o) == simdjson::SUCCESS) [[likely]] return o;
    return ObjectFault(v, where);
  }
  [[gnu::always_inline]] simdjson::ondemand::array Array(simdjson::ondemand::value v, const JsonPath& where) {
    simdjson::ondemand::array a;
    if (v.get_array().get(a) == simdjson::SUCCESS) [[likely]] return a;
    return ArrayFault(v, where);
  }
  [[gnu::always_inline]] std::string_view String(simdjson::ondemand::value v, const JsonPath& where) {
    std::string_view s;
    if (v.get_string().get(s) == simdjson::SUCCESS) [[likely]] return s;
    return StringFault(v, where);
  }
  [[gnu::always_inline]] int64_t Integer(simdjson::ondemand::value v, const JsonPath& where) {
    int64_t i;
    if (v.get_int64().get(i) == simdjson::SUCCESS) [[likely]] return i;
    return IntegerFault(v, where);
  }
  [[gnu::always_inline]] double Number(simdjson::ondemand::value v, const JsonPath& where) {  // finite
    double d;
    if (v.get_double().get(d) == simdjson::SUCCESS) [[likely]] {
      if (d - d == 0) [[likely]] return d;  // d - d is NaN for an infinity or a NaN
      Fail(where, "expected a finite number");
    }
    return NumberFault(v, where);
  }

  // Lets the system reclaim the pages of a mapped file that the walk has
  // passed (they read back from the file if a message needs them).
  void ReleaseRead();

  simdjson::ondemand::object RootObject();
  simdjson::ondemand::array RootArray();
  // Fails unless only whitespace follows the root value.
  void ExpectEnd();

 private:
  std::string DescribeType(simdjson::ondemand::value v);
  simdjson::ondemand::object ObjectFault(simdjson::ondemand::value v, const JsonPath& where);
  simdjson::ondemand::array ArrayFault(simdjson::ondemand::value v, const JsonPath& where);
  std::string_view StringFault(simdjson::ondemand::value v, const JsonPath& where);
  int64_t IntegerFault(simdjson::ondemand::value v, const JsonPath& where);
  double NumberFault(simdjson::ondemand::value v, const JsonPath& where);

  void Start(simdjson::ondemand::parser& parser, simdjson::padded_string_view text);

  std::string path_;
  std::unique_ptr<MappedFile> file_;  // none for a view
  std::string_view text_;
  size_t released_ = 0;  // bytes of text_ ReleaseRead let go
  std::unique_ptr<simdjson::ondemand::parser> own_parser_;  // with kOwnParser
  simdjson::ondemand::document document_;
};

}  // namespace avdet
