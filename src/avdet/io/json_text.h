// Text that goes into JSON outputs: names read from inputs (class names,
// image keys, scene and frame names from file names) must be UTF-8, which
// JSON text is.
//
// Readers refuse a name that is not UTF-8 where they read it, naming the
// file (IsUtf8); every document is written through JsonText, which writes a
// byte that is not UTF-8 as U+FFFD instead of throwing (nlohmann's default),
// so that no name that slipped past a reader can end a run after its work.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace avdet {

// Whether `text` is well-formed UTF-8 (no overlong forms, no surrogates,
// nothing above U+10FFFF).
inline bool IsUtf8(std::string_view text) {
  size_t i = 0;
  const size_t n = text.size();
  while (i < n) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t length = 0;
    unsigned char low = 0x80, high = 0xbf;  // the range of the second byte
    if (c >= 0xc2 && c <= 0xdf) {
      length = 2;
    } else if (c >= 0xe0 && c <= 0xef) {
      length = 3;
      if (c == 0xe0) low = 0xa0;
      if (c == 0xed) high = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      length = 4;
      if (c == 0xf0) low = 0x90;
      if (c == 0xf4) high = 0x8f;
    } else {
      return false;
    }
    if (n - i < length) return false;
    const auto second = static_cast<unsigned char>(text[i + 1]);
    if (second < low || second > high) return false;
    for (size_t k = 2; k < length; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xc0) != 0x80) return false;
    }
    i += length;
  }
  return true;
}

// `doc` as JSON text (nlohmann's dump with `indent`), bytes that are not
// UTF-8 written as U+FFFD.
template <class Json>
std::string JsonText(const Json& doc, int indent = -1) {
  return doc.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace avdet
