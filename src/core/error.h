// InputError: the one exception type thrown at the IO boundary.
//
// Its message always names the file, the position inside it (an XML line,
// a JSON path, or a line:column for syntax errors) and what was expected.
// The CLI catches it, prints what() and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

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

}  // namespace avdet
