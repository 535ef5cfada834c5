// CSV fields as RFC 4180 writes them: a field holding a comma, a quote or a
// line break is quoted, its quotes doubled (CsvField); CsvQuoted quotes
// always (the columns of names, so that every row reads alike).
#pragma once

#include <string>
#include <string_view>

namespace avdet {

inline std::string CsvQuoted(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

inline std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  return CsvQuoted(text);
}

}  // namespace avdet
