#include "avdet/io/coco_writer.h"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "avdet/io/atomic_file.h"
#include "avdet/io/json_text.h"

namespace avdet {

std::string CocoResultsJson(const std::vector<CocoResult>& results) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (size_t i = 0; i < results.size(); ++i) {
    const CocoResult& r = results[i];
    const Box& b = r.bbox;
    if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.w) || !std::isfinite(b.h) ||
        !std::isfinite(r.score)) {
      throw std::invalid_argument("COCO results: detection " + std::to_string(i) + " of image " + r.image_id +
                                  " has a non-finite box or score, which JSON cannot hold");
    }
    out.push_back({{"image_id", r.image_id}, {"category_id", r.category_id},
                   {"bbox", {b.x, b.y, b.w, b.h}}, {"score", r.score}});
  }
  return JsonText(out) + "\n";
}

void WriteCocoResultsFile(const std::string& path, const std::vector<CocoResult>& results) {
  WriteFileAtomically(path, CocoResultsJson(results));
}

}  // namespace avdet
