#include "avdet/core/dataset.h"

namespace avdet {

std::string SceneOfKey(std::string_view key) {
  const size_t slash = key.rfind('/');
  return slash == std::string_view::npos ? std::string() : std::string(key.substr(0, slash));
}

void GroundTruthSet::BuildIndex() {
  index_by_key.clear();
  index_by_id.clear();
  index_by_key.reserve(images.size());
  index_by_id.reserve(images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    index_by_key.emplace(images[i].key, i);
    if (images[i].id) index_by_id.emplace(*images[i].id, i);
  }
}

size_t GroundTruthSet::NumBoxes() const {
  size_t n = 0;
  for (const auto& b : boxes) n += b.size();
  return n;
}

size_t PredictionSet::NumBoxes() const {
  size_t n = 0;
  for (const auto& b : boxes) n += b.size();
  return n;
}

}  // namespace avdet
