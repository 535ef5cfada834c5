// Ground-truth and prediction sets, as every reader produces them.
//
// An image is known by its key: the path of its annotation relative to the
// dataset root without extension ("<scene>/img_<n>_<t>"), or a COCO
// file_name without extension. Its scene is the directory part of the key
// ("" for keys without a directory). COCO sources also carry integer ids.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "avdet/core/box.h"

namespace avdet {

struct ImageInfo {
  std::string key;                // "<scene>/img_<n>_<t>" or file stem
  std::string scene;              // directory part of key, "" if none
  std::optional<int64_t> id;      // COCO image id, if the source has one
  int width = 0;                  // 0 if unknown
  int height = 0;                 // 0 if unknown
};

// The directory part of a key: "a/b/img_1" -> "a/b", "img_1" -> "".
std::string SceneOfKey(std::string_view key);

// Where the ground truth came from; decides how prediction ids resolve.
enum class GroundTruthSource { kVoc, kCoco };

struct GroundTruthSet {
  GroundTruthSource source = GroundTruthSource::kCoco;
  std::string path;                         // file or directory read
  std::vector<ImageInfo> images;            // in ascending id (COCO) or key (VOC) order
  std::vector<std::vector<Detection>> boxes;  // boxes[i] belongs to images[i]

  // Index lookups; built by BuildIndex().
  std::unordered_map<std::string, size_t> index_by_key;
  std::unordered_map<int64_t, size_t> index_by_id;

  void BuildIndex();
  size_t NumBoxes() const;
};

// Predictions grouped by ground-truth image, each image's list in the
// order of the results file. `file_order` numbers every prediction in the
// order it appeared, which decides ties between equal scores.
struct PredictionSet {
  std::string path;
  std::vector<std::vector<Detection>> boxes;      // parallel to GroundTruthSet::images
  std::vector<std::vector<uint32_t>> file_order;  // parallel to boxes
  size_t num_read = 0;                            // predictions in the file
  size_t num_dropped_unknown = 0;                 // dropped: image not in ground truth
  size_t NumBoxes() const;
};

}  // namespace avdet
