#include "avdet/core/dataset.h"

#include <algorithm>
#include <stdexcept>

namespace avdet {

std::string SceneOfKey(std::string_view key) {
  const size_t slash = key.rfind('/');
  return slash == std::string_view::npos ? std::string() : std::string(key.substr(0, slash));
}

GroundTruthSet::GroundTruthSet(const GroundTruthSet& other)
    : source(other.source),
      path(other.path),
      class_names(other.class_names),
      coco_categories(other.coco_categories),
      notes(other.notes),
      images_(other.images_),
      boxes_(other.boxes_),
      offsets_(other.offsets_) {
  BuildIndex();  // the key index holds views into this object's strings
}

GroundTruthSet& GroundTruthSet::operator=(const GroundTruthSet& other) {
  if (this != &other) *this = GroundTruthSet(other);
  return *this;
}

void GroundTruthSet::Assign(std::vector<ImageInfo> new_images, std::vector<Detection> boxes_flat,
                            std::vector<uint32_t> offsets) {
  if (offsets.size() != new_images.size() + 1 || offsets.back() != boxes_flat.size()) {
    throw std::invalid_argument("GroundTruthSet::Assign: offsets do not match");
  }
  images_ = std::move(new_images);
  boxes_ = std::move(boxes_flat);
  offsets_ = std::move(offsets);
  BuildIndex();
}

void GroundTruthSet::Assign(std::vector<ImageInfo> new_images,
                            const std::vector<std::vector<Detection>>& per_image) {
  std::vector<Detection> flat;
  std::vector<uint32_t> offsets = {0};
  for (const auto& boxes : per_image) {
    flat.insert(flat.end(), boxes.begin(), boxes.end());
    offsets.push_back(static_cast<uint32_t>(flat.size()));
  }
  Assign(std::move(new_images), std::move(flat), std::move(offsets));
}

void GroundTruthSet::BuildIndex() {
  dense_ids_.clear();
  sparse_ids_.clear();
  key_index_ = std::make_unique<KeyIndex>();
  int64_t lo = INT64_MAX, hi = INT64_MIN;
  size_t with_id = 0;
  for (size_t i = 0; i < images_.size(); ++i) {
    if (images_[i].id) {
      lo = std::min(lo, *images_[i].id);
      hi = std::max(hi, *images_[i].id);
      ++with_id;
    }
  }
  has_ids_ = with_id > 0;
  if (with_id == 0) return;
  const uint64_t span = static_cast<uint64_t>(hi) - static_cast<uint64_t>(lo);
  if (span < 4 * with_id + 64) {
    dense_id_base_ = lo;
    dense_ids_.assign(span + 1, -1);
    for (size_t i = 0; i < images_.size(); ++i) {
      if (images_[i].id) dense_ids_[static_cast<size_t>(*images_[i].id - lo)] = static_cast<int32_t>(i);
    }
  } else {
    sparse_ids_.reserve(with_id);
    for (size_t i = 0; i < images_.size(); ++i) {
      if (images_[i].id) sparse_ids_.emplace(*images_[i].id, i);
    }
  }
}

std::optional<size_t> GroundTruthSet::FindById(int64_t id) const {
  if (!dense_ids_.empty()) {
    if (id < dense_id_base_ || static_cast<uint64_t>(id - dense_id_base_) >= dense_ids_.size()) {
      return std::nullopt;
    }
    const int32_t i = dense_ids_[static_cast<size_t>(id - dense_id_base_)];
    return i < 0 ? std::nullopt : std::optional<size_t>(static_cast<size_t>(i));
  }
  const auto it = sparse_ids_.find(id);
  return it == sparse_ids_.end() ? std::nullopt : std::optional<size_t>(it->second);
}

const GroundTruthSet::KeyIndex& GroundTruthSet::Keys() const {
  if (!key_index_) key_index_ = std::make_unique<KeyIndex>();  // a set moved from, then used again
  KeyIndex& index = *key_index_;
  std::call_once(index.built, [&] {
    index.keys.reserve(images_.size());
    for (size_t i = 0; i < images_.size(); ++i) {
      const auto [it, inserted] = index.keys.emplace(images_[i].key, i);
      if (!inserted && !index.first_duplicate) index.first_duplicate = std::pair(it->second, i);
    }
  });
  return index;
}

std::optional<size_t> GroundTruthSet::FindByKey(std::string_view key) const {
  const KeyIndex& index = Keys();
  const auto it = index.keys.find(key);
  return it == index.keys.end() ? std::nullopt : std::optional<size_t>(it->second);
}

std::vector<uint32_t> ImageOffsets(size_t num_images, std::span<const uint32_t> image_of) {
  std::vector<uint32_t> offsets(num_images + 1, 0);
  for (uint32_t image : image_of) ++offsets[image + 1];
  for (size_t i = 0; i < num_images; ++i) offsets[i + 1] += offsets[i];
  return offsets;
}

std::vector<uint32_t> GroupByImage(size_t num_images, std::span<const uint32_t> image_of,
                                   std::vector<uint32_t>* slot_source) {
  std::vector<uint32_t> offsets = ImageOffsets(num_images, image_of);
  std::vector<uint32_t> next(offsets.begin(), offsets.end() - 1);
  slot_source->resize(image_of.size());
  for (size_t k = 0; k < image_of.size(); ++k) {
    (*slot_source)[next[image_of[k]]++] = static_cast<uint32_t>(k);
  }
  return offsets;
}

void GroundTruthSet::SetBoxes(const std::vector<Detection>& boxes,
                              std::span<const uint32_t> image_of) {
  if (boxes.size() != image_of.size()) throw std::invalid_argument("SetBoxes: sizes differ");
  SetBoxesBy(image_of, [&](uint32_t k) { return boxes[k]; });
}

void PredictionSet::Assign(size_t num_images, const std::vector<Detection>& boxes,
                           std::span<const uint32_t> image_of,
                           std::span<const uint32_t> file_position) {
  if (boxes.size() != image_of.size()) throw std::invalid_argument("PredictionSet::Assign: sizes differ");
  AssignBy(num_images, image_of, file_position, [&](uint32_t k) { return boxes[k]; });
}

}  // namespace avdet
