// InputError: the one exception type thrown at the IO boundary.
//
// Its message always names the file, the position inside it (an XML line,
// a JSON path, or a line:column for syntax errors) and what was expected.
// The CLI catches it, prints what() and exits non-zero.
#pragma once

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

// `text` with bytes outside printable ASCII written as \xNN, so that a
// message quoting a binary file stays one readable line.
inline std::string PrintableText(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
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
  return out;
}

}  // namespace avdet
