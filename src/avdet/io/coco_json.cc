#include "avdet/io/coco_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "avdet/core/error.h"

namespace avdet {
namespace coco_json {

Box ReadCocoBox(JsonInput& input, od::value value, const JsonPath& where) {
  double v[4];
  int n = 0;
  ForEachElement(input, input.Array(value, where), where, [&](od::value x, const JsonPath& at) {
    if (n == 4) input.Fail(where, "expected [x, y, width, height], found more than 4 elements");
    v[n++] = input.Number(x, at);
  });
  if (n != 4) {
    input.Fail(where, "expected [x, y, width, height] (4 numbers), found " + std::to_string(n) +
                          " element(s)");
  }
  if (v[2] < 0) input.Fail(where.Index(2), "expected a width >= 0, found " + std::to_string(v[2]));
  if (v[3] < 0) input.Fail(where.Index(3), "expected a height >= 0, found " + std::to_string(v[3]));
  for (int i = 0; i < 4; ++i) {
    if (std::fabs(v[i]) > kMaxCoordinate) {
      char found[32];
      std::snprintf(found, sizeof found, "%g", v[i]);
      input.Fail(where.Index(i), std::string("expected a coordinate within +-1e9 pixels, found ") + found);
    }
  }
  return Box{v[0], v[1], v[2], v[3]};
}

std::optional<size_t> FindCut(std::string_view text, size_t from, size_t limit) {
  limit = std::min(limit, text.size());
  for (size_t p = std::max<size_t>(from, 1); p + 2 < limit; ++p) {
    const void* hit = std::memchr(text.data() + p, ',', limit - 2 - p);
    if (!hit) return std::nullopt;
    p = static_cast<size_t>(static_cast<const char*>(hit) - text.data());
    if (text[p - 1] != '}' || !JsonSpace(text[p + 1])) continue;
    size_t q = p + 1;
    while (q < text.size() && JsonSpace(text[q])) ++q;
    if (q < text.size() && text[q] == '{') return p;
  }
  return std::nullopt;
}

std::vector<size_t> CutArray(MappedFile* file, size_t begin, size_t limit, size_t chunk_bytes,
                             std::vector<std::pair<size_t, char>>* overwritten) {
  const std::string_view text = file->view();
  limit = std::min(limit, text.size());
  chunk_bytes = std::max<size_t>(chunk_bytes, 16);
  std::vector<size_t> cuts;
  for (size_t target = begin + chunk_bytes; target + chunk_bytes / 2 < limit; target += chunk_bytes) {
    if (!cuts.empty() && target <= cuts.back() + 2) continue;
    const std::optional<size_t> cut = FindCut(text, target, std::min(limit, target + chunk_bytes / 2));
    if (!cut) continue;
    // The comma ends the chunk before as "]", the space after it starts the next as "[".
    const char after = text[*cut + 1];
    if (!file->SetByte(*cut, ']')) break;
    if (!file->SetByte(*cut + 1, '[')) {
      file->SetByte(*cut, ',');
      break;
    }
    overwritten->emplace_back(*cut, ',');
    overwritten->emplace_back(*cut + 1, after);
    cuts.push_back(*cut);
  }
  return cuts;
}

}  // namespace coco_json
}  // namespace avdet
