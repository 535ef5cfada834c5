// Reads YOLO names files through avdet::ReadYoloNames, for
// scripts/check-yaml-names.py (the differential check against PyYAML):
// one path a line on standard input, one JSON line out for each, either
// {"names": [...]} or {"error": "..."}. Names are written as \u escapes
// of their bytes' code points where they are not printable ASCII, so the
// output is valid JSON whatever the bytes (a byte that is not UTF-8 is
// written as its own \u00XX and the script reports it as such).
#include <iostream>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/yolo_reader.h"

namespace {

void WriteJsonString(const std::string& text, std::string* out) {
  static const char kHex[] = "0123456789abcdef";
  out->push_back('"');
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '"' || c == '\\') {
      out->push_back('\\');
      out->push_back(static_cast<char>(c));
    } else if (c >= 0x20 && c < 0x7f) {
      out->push_back(static_cast<char>(c));
    } else {
      // Raw bytes as \u00XX; the script decodes the byte string as UTF-8.
      out->append("\\u00");
      out->push_back(kHex[c >> 4]);
      out->push_back(kHex[c & 15]);
    }
  }
  out->push_back('"');
}

}  // namespace

int main() {
  std::ios::sync_with_stdio(false);
  std::string path;
  std::string line;
  while (std::getline(std::cin, path)) {
    line.clear();
    try {
      const std::vector<std::string> names = avdet::ReadYoloNames(path);
      line = "{\"names\": [";
      for (size_t k = 0; k < names.size(); ++k) {
        if (k > 0) line += ", ";
        WriteJsonString(names[k], &line);
      }
      line += "]}";
    } catch (const avdet::InputError& e) {
      line = "{\"error\": ";
      WriteJsonString(e.what(), &line);
      line += "}";
    }
    std::cout << line << '\n' << std::flush;
  }
  return 0;
}
