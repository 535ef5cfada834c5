// Names of prediction category ids: where a prediction's `category_id`
// (or a YOLO class index) gets its class name.
//
// Sources (PredCategoriesFromSpec):
//   "gt"      the ground truth's own COCO categories (the default when the
//             ground truth is COCO JSON);
//   "coco"    the COCO detection ids 1..90 with their 80 names, what
//             COCO-pretrained detectors, detectron2 and Ultralytics'
//             save_json export (the default otherwise);
//   "coco80"  the same 80 names on contiguous ids 0..79, as YOLO class
//             indices and some exporters number them;
//   any other text: a JSON file holding a COCO "categories" list, either a
//             whole COCO file ({"categories": [{id, name}, ...]}) or the
//             list itself.
// Names compare exactly, case included ("Car" is not "car").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

struct CategoryNames {
  // What the ids are named by, for messages: "the COCO detection ids",
  // "the ground truth's categories (gt.json)", a file name.
  std::string description;
  // The spec it was made from: "gt", "coco", "coco80" or a path.
  std::string spec;
  std::vector<std::pair<int64_t, std::string>> categories;  // id, name

  // The name of `id`, nullopt if the source has no such id.
  std::optional<std::string_view> NameOf(int64_t id) const;
  // "1, 2, 3" (at most `limit` ids, then "...").
  std::string ListIds(size_t limit = 20) const;
};

// Labels (Detection::label) for category ids and class names as a reader
// meets them: an id's name comes from `names` (nullptr: ids get kNoLabel
// and are only counted); each distinct name gets one label, in the order
// first met, and class_names() lists the names by label.
class CategoryLabels {
 public:
  explicit CategoryLabels(const CategoryNames* names = nullptr) : names_(names) {}

  // The label of `id`; nullopt when `names` has no such id.
  std::optional<int32_t> ForId(int64_t id);
  // The label of a class name, added when new.
  int32_t ForName(std::string_view name);
  // The distinct ids met by ForId.
  size_t NumIds() const { return by_id_.size(); }
  std::vector<std::string>& class_names() { return class_names_; }

 private:
  const CategoryNames* names_;
  std::unordered_map<int64_t, int32_t> by_id_;
  std::unordered_map<std::string, int32_t> by_name_;
  std::vector<std::string> class_names_;
};

// The 80 COCO detection categories on their original ids 1..90.
const CategoryNames& CocoDetectionCategories();
// The same names on contiguous ids 0..79.
const CategoryNames& Coco80Categories();
// A COCO "categories" list from `path` (see above).
CategoryNames ReadCategoriesFile(const std::string& path);
// The ground truth's COCO categories; an InputError when it has none.
CategoryNames GroundTruthCategories(const GroundTruthSet& gt);

// The source named by `spec`; an empty spec picks the default for `gt`.
CategoryNames PredCategoriesFromSpec(std::string_view spec, const GroundTruthSet& gt);

}  // namespace avdet
