// InputError: the one exception type thrown at the IO boundary.
//
// Its message always names the file, the position inside it (an XML line,
// a JSON path, or a line:column for syntax errors) and what was expected.
// The CLI catches it, prints what() and exits non-zero.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace avdet {

class InputError : public std::runtime_error {
 public:
  // `where` is a position such as "line 12" or "[3].bbox[2]"; may be empty.
  InputError(const std::string& file, const std::string& where,
             const std::string& what)
      : std::runtime_error(Compose(file, where, what)),
        file_(file),
        where_(where) {}

  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  static std::string Compose(const std::string& file, const std::string& where,
                             const std::string& what) {
    std::string message = file;
    if (!where.empty()) message += ": " + where;
    return message + ": " + what;
  }

  std::string file_;
  std::string where_;
};

// For IsValid(std::string* error) functions: fills *error when it is not
// null and returns false, so that `return Invalid(error, "...");` reads as
// the rule it reports.
inline bool Invalid(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

// The most bytes of a value a message quotes (PrintableText): an image key,
// a name, a line read from a file. Longer values are cut.
inline constexpr size_t kMaxQuotedBytes = 200;
// The most bytes of a path a message quotes (PATH_MAX).
inline constexpr size_t kMaxMessagePathBytes = 4096;
// The most bytes of a whole message the program prints (BoundedMessage).
inline constexpr size_t kMaxMessageBytes = 3 * kMaxMessagePathBytes;

// `text` with bytes outside printable ASCII written as \xNN, so that a
// message quoting a binary file stays one readable line; a text longer than
// `max_bytes` is cut there, marked "...(N bytes)" with its whole length, so
// that a message quoting a 1 MB value stays one short line.
inline std::string PrintableText(std::string_view text, size_t max_bytes = kMaxQuotedBytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  const size_t whole = text.size();
  if (whole > max_bytes) text = text.substr(0, max_bytes);
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  if (whole > text.size()) out += "...(" + std::to_string(whole) + " bytes)";
  return out;
}

// `message` as the program prints it: at most kMaxMessageBytes, the middle
// of a longer one cut ("...(N bytes cut)..."), so that its start (the file,
// the position) and its end (what was expected) stay.
inline std::string BoundedMessage(std::string_view message) {
  if (message.size() <= kMaxMessageBytes) return std::string(message);
  const size_t keep = kMaxMessageBytes / 2;
  return std::string(message.substr(0, keep)) + "...(" + std::to_string(message.size() - 2 * keep) + " bytes cut)..." +
         std::string(message.substr(message.size() - keep));
}

}  // namespace avdet
