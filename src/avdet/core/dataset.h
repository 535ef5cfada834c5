// Ground-truth and prediction sets, as every reader produces them.
//
// An image is known by its key: the path of its annotation relative to the
// dataset root without extension ("<scene>/img_<n>_<t>"), or a COCO
// file_name without extension. Its scene is the directory part of the key
// ("" for keys without a directory). COCO sources also carry integer ids.
//
// Boxes are stored flat, image after image (offsets[i] .. offsets[i + 1]
// are image i's), so that sets of any size cost a handful of allocations.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "avdet/core/box.h"

namespace avdet {

// The largest image width or height the readers accept, in pixels.
inline constexpr int kMaxImageSide = 1000000;
// The most pixels an image the program holds in memory may have, whatever
// size a header or an index claims: a frame (a JPEG's or PNG's header, a
// video's), a heatmap (PNG, TIFF, .npy), a spectrogram snippet, an image a
// heatmap is scaled to. Checked before anything of that size is allocated.
inline constexpr int64_t kMaxImagePixels = 64000000;

// What is wrong with an image of `width` x `height` pixels that must be
// held in memory: "" when both are >= 1 and the product is at most
// `max_pixels`, else "is W x H pixels; images may have at most 64 megapixels".
inline std::string ImagePixelsProblem(int64_t width, int64_t height, int64_t max_pixels = kMaxImagePixels) {
  if (width >= 1 && height >= 1 && static_cast<double>(width) * static_cast<double>(height) <= max_pixels) return "";
  const std::string limit = max_pixels % 1000000 == 0 ? std::to_string(max_pixels / 1000000) + " megapixels"
                                                      : std::to_string(max_pixels) + " pixels";
  return "is " + std::to_string(width) + " x " + std::to_string(height) + " pixels; images may have at most " + limit;
}
// The largest box coordinate or size the readers accept, in pixels: far past
// any image, and small enough that areas and distances stay exact enough.
inline constexpr double kMaxCoordinate = 1e9;

struct ImageInfo {
  std::string key;                // "<scene>/img_<n>_<t>" or file stem
  std::string scene;              // directory part of key, "" if none
  std::optional<int64_t> id;      // COCO image id, if the source has one
  int width = 0;                  // 0 if unknown
  int height = 0;                 // 0 if unknown
};

// The directory part of a key: "a/b/img_1" -> "a/b", "img_1" -> "".
std::string SceneOfKey(std::string_view key);

// A stable counting sort by image: returns offsets (num_images + 1 of them)
// and fills slot_source[slot] = k for the item k placed in each slot.
std::vector<uint32_t> GroupByImage(size_t num_images, std::span<const uint32_t> image_of,
                                   std::vector<uint32_t>* slot_source);
// Its offsets alone: where each image's items begin, and the total last.
std::vector<uint32_t> ImageOffsets(size_t num_images, std::span<const uint32_t> image_of);

// Where the ground truth came from.
enum class GroundTruthSource { kVoc, kCoco, kYolo };

class GroundTruthSet {
 public:
  GroundTruthSource source = GroundTruthSource::kCoco;
  std::string path;  // file or directory read
  // Class names by label (Detection::label indexes them): COCO categories,
  // VOC <name>s, YOLO names. A COCO category without boxes is listed too.
  std::vector<std::string> class_names;
  // COCO only: the "categories" list as read (id, name), in file order.
  std::vector<std::pair<int64_t, std::string>> coco_categories;
  // Facts about the input that change how it compares with other tools,
  // one line each, for the user (e.g. an annotation id of 0).
  std::vector<std::string> notes;

  GroundTruthSet() = default;
  GroundTruthSet(const GroundTruthSet& other);
  GroundTruthSet& operator=(const GroundTruthSet& other);
  GroundTruthSet(GroundTruthSet&&) = default;
  GroundTruthSet& operator=(GroundTruthSet&&) = default;

  // Ascending id (COCO) or key (VOC) order.
  const std::vector<ImageInfo>& images() const { return images_; }
  size_t NumImages() const { return images_.size(); }

  // Replaces images and boxes; builds the lookups.
  void Assign(std::vector<ImageInfo> new_images, std::vector<Detection> boxes_flat,
              std::vector<uint32_t> offsets);
  void Assign(std::vector<ImageInfo> new_images,
              const std::vector<std::vector<Detection>>& per_image);

  // Replaces the boxes, keeping the images: boxes[k] belongs to image
  // image_of[k]; each image keeps the order of `boxes`.
  void SetBoxes(const std::vector<Detection>& boxes, std::span<const uint32_t> image_of);
  // The same with the boxes given one at a time, box_at(k) for k in
  // [0, image_of.size()).
  template <typename BoxAt>
  void SetBoxesBy(std::span<const uint32_t> image_of, BoxAt&& box_at) {
    // A counting sort that reads the boxes in order and writes each in its
    // image's next slot (reads in order cost less than writes in order).
    offsets_ = ImageOffsets(images_.size(), image_of);
    std::vector<uint32_t> next(offsets_.begin(), offsets_.end() - 1);
    boxes_.resize(image_of.size());
    for (size_t k = 0; k < image_of.size(); ++k) boxes_[next[image_of[k]]++] = box_at(static_cast<uint32_t>(k));
  }

  std::span<const Detection> BoxesOf(size_t image) const {
    return {boxes_.data() + offsets_[image], offsets_[image + 1] - offsets_[image]};
  }
  size_t NumBoxes() const { return boxes_.size(); }

  std::optional<size_t> FindById(int64_t id) const;
  // The first image with this key (keys repeat only in COCO files that
  // repeat a file_name; see FirstDuplicateKey).
  std::optional<size_t> FindByKey(std::string_view key) const;
  // Two images sharing a key (the first such pair in image order), if any.
  std::optional<std::pair<size_t, size_t>> FirstDuplicateKey() const { return Keys().first_duplicate; }
  // True when at least one image has a COCO id.
  bool HasIds() const { return has_ids_; }

 private:
  void BuildIndex();

  std::vector<ImageInfo> images_;
  std::vector<Detection> boxes_;
  std::vector<uint32_t> offsets_ = {0};
  // Ids: a dense table when they are compact (the common 1..N), else a map.
  int64_t dense_id_base_ = 0;
  std::vector<int32_t> dense_ids_;  // image index or -1
  std::unordered_map<int64_t, size_t> sparse_ids_;
  // The images by key, built on the first lookup (most scoring runs find
  // images by id only), once, whatever the threads.
  struct KeyIndex {
    std::once_flag built;
    std::unordered_map<std::string_view, size_t> keys;  // views into images_[].key
    std::optional<std::pair<size_t, size_t>> first_duplicate;
  };
  const KeyIndex& Keys() const;
  mutable std::unique_ptr<KeyIndex> key_index_ = std::make_unique<KeyIndex>();
  bool has_ids_ = false;
};


// Predictions grouped by ground-truth image, each image's list in the
// order of the results file. FileOrderOf(i)[k] is the position in the
// results file of BoxesOf(i)[k], which decides ties between equal scores.
class PredictionSet {
 public:
  std::string path;
  size_t num_read = 0;             // predictions in the file
  size_t num_dropped_unknown = 0;  // dropped: image not in the ground truth
  // Class names by label (Detection::label indexes them), from the
  // category ids through the chosen names source; empty without classes.
  std::vector<std::string> class_names;
  // Distinct category ids (or YOLO class indices) among the predictions.
  size_t num_category_ids = 0;

  // `image_of[k]` is the image of `boxes[k]`, both in file order, and
  // `file_position[k]` its position in the results file (k when empty).
  void Assign(size_t num_images, const std::vector<Detection>& boxes,
              std::span<const uint32_t> image_of, std::span<const uint32_t> file_position = {});
  // The same with the boxes given one at a time, box_at(k) for k in
  // [0, image_of.size()), so that a reader needs no copy of them in file order.
  template <typename BoxAt>
  void AssignBy(size_t num_images, std::span<const uint32_t> image_of, std::span<const uint32_t> file_position,
                BoxAt&& box_at) {
    if (!file_position.empty() && file_position.size() != image_of.size()) {
      throw std::invalid_argument("PredictionSet::Assign: sizes differ");
    }
    offsets_ = ImageOffsets(num_images, image_of);
    std::vector<uint32_t> next(offsets_.begin(), offsets_.end() - 1);
    boxes_.resize(image_of.size());
    file_order_.resize(image_of.size());
    for (size_t k = 0; k < image_of.size(); ++k) {
      const uint32_t slot = next[image_of[k]]++;
      boxes_[slot] = box_at(static_cast<uint32_t>(k));
      file_order_[slot] = file_position.empty() ? static_cast<uint32_t>(k) : file_position[k];
    }
  }

  std::span<const Detection> BoxesOf(size_t image) const {
    return {boxes_.data() + offsets_[image], offsets_[image + 1] - offsets_[image]};
  }
  std::span<const uint32_t> FileOrderOf(size_t image) const {
    return {file_order_.data() + offsets_[image], offsets_[image + 1] - offsets_[image]};
  }
  size_t NumImages() const { return offsets_.size() - 1; }
  size_t NumBoxes() const { return boxes_.size(); }

 private:
  std::vector<Detection> boxes_;
  std::vector<uint32_t> file_order_;
  std::vector<uint32_t> offsets_ = {0};
};

}  // namespace avdet
