// Names of prediction category ids: where a prediction's `category_id`
// (or a YOLO class index) gets its class name.
//
// Sources (PredCategoriesFromSpec):
//   "gt"      the ground truth's own COCO categories (the default when the
//             ground truth is COCO JSON);
//   "coco"    the COCO detection ids 1..90 with their 80 names, what
//             COCO-pretrained detectors and detectron2 on COCO write, and
//             Ultralytics and YOLOv5 only when they validate on COCO
//             val2017 itself (the default for VOC ground truth);
//   "coco80"  the same 80 names on contiguous ids 0..79, as YOLO class
//             indices of a COCO-trained model number them;
//   "ultralytics" ids 1..n name the n class names of the ground truth's
//             YOLO names (--yolo-names), what current Ultralytics
//             `val save_json` writes for a dataset of one's own (its class
//             map is range(1, nc + 1)); the default for a COCO results file
//             against YOLO ground truth; "ultralytics:FILE" takes the names
//             from FILE (a data.yaml or classes.txt), for any ground truth;
//   "yolov5"  ids 0..n-1 name the same names (YOLOv5 `val.py --save-json`
//             and early Ultralytics 8, class map range(1000)); the default
//             for YOLO prediction files (their class column) against YOLO
//             ground truth; "yolov5:FILE" as above;
//   any other text: a JSON file holding a COCO "categories" list, either a
//             whole COCO file ({"categories": [{id, name}, ...]}) or the
//             list itself.
// Names compare exactly, case included ("Car" is not "car").
// An id the source does not know is an error that says which of the other
// sources know every id of the file (CategoryFitHint).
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
  // The spec it was made from: "gt", "coco", "coco80", "ultralytics",
  // "yolov5" (with ":FILE" when the names came from one) or a path.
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
  // The distinct ids met by ForId (known ones only).
  size_t NumIds() const { return by_id_.size(); }
  std::vector<int64_t> KnownIds() const;
  std::vector<std::string>& class_names() { return class_names_; }

 private:
  const CategoryNames* names_;
  std::unordered_map<int64_t, int32_t> by_id_;
  std::unordered_map<std::string, int32_t> by_name_;
  std::vector<std::string> class_names_;
};

// The class names of a COCO "categories" list, one per category in its
// order: its name, or, for categories that share a name, the name with the
// id ("car (id 3)", "car (id 7)"), so that each id is a class of its own as
// pycocotools scores it (per catId) rather than two merged into one.
std::vector<std::string> CocoClassNames(const std::vector<std::pair<int64_t, std::string>>& categories);
// The first name two of `categories` share, with their ids; nullopt when
// every name is its own.
struct SharedCategoryName {
  std::string name;
  int64_t first_id = 0, second_id = 0;
};
std::optional<SharedCategoryName> FindSharedCategoryName(const std::vector<std::pair<int64_t, std::string>>& categories);

// The 80 COCO detection categories on their original ids 1..90.
const CategoryNames& CocoDetectionCategories();
// The same names on contiguous ids 0..79.
const CategoryNames& Coco80Categories();
// A COCO "categories" list from `path` (see above).
CategoryNames ReadCategoriesFile(const std::string& path);
// The ground truth's COCO categories, named by their class names
// (CocoClassNames); an InputError when it has none.
CategoryNames GroundTruthCategories(const GroundTruthSet& gt);

// Class names on class-index ids: `names[k]` on id k + first_id (1 for
// "ultralytics", 0 for "yolov5").
CategoryNames ClassIndexCategories(const std::vector<std::string>& names, int64_t first_id, std::string spec,
                                   std::string names_source);

// What the predictions' ids are read by when no spec is given.
enum class PredictionFileKind { kCocoResults, kYoloFiles };

// The spec taken for an empty `spec`: "gt" for COCO ground truth,
// "ultralytics" for COCO results against YOLO ground truth, "yolov5" for
// YOLO prediction files against YOLO ground truth, "coco80" for YOLO
// prediction files otherwise, "coco" for COCO results otherwise.
std::string DefaultPredCategorySpec(const GroundTruthSet& gt, PredictionFileKind kind);

// The source named by `spec`; an empty spec picks DefaultPredCategorySpec.
// Against COCO ground truth whose categories share a name, every source
// but "gt" is an InputError: its names cannot say which of the ids a
// prediction of that name is for.
CategoryNames PredCategoriesFromSpec(std::string_view spec, const GroundTruthSet& gt,
                                     PredictionFileKind kind = PredictionFileKind::kCocoResults);

// The sources the ids of a results file could be read by, for
// CategoryFitHint: gt (when the ground truth lists COCO categories),
// ultralytics and yolov5 (on the ground truth's YOLO names, or on the names
// `taken` came from), coco and coco80; `taken` itself left out.
std::vector<CategoryNames> CandidateCategories(const GroundTruthSet& gt, const CategoryNames& taken);

// "the file's 34 category ids (0..75) fit: ultralytics, yolov5, coco80
// (pass --pred-categories NAME); not coco: 12 is no COCO detection id"
// for the distinct ids of a file and the candidate sources; when none
// fits, says so and names a categories file as the way out.
std::string CategoryFitHint(std::vector<int64_t> ids, const std::vector<CategoryNames>& candidates);

}  // namespace avdet
