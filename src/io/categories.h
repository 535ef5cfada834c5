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
