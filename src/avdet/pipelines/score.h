// The score job: read ground truth and predictions in any supported
// format, select classes, evaluate per split, and COCO's summary; what
// `avdet score` runs and prints.
//
// Classes (docs/metrics.md):
//   no class option  every box takes part, pooled into one class; a warning
//                    when the predictions carry several category ids.
//   classes          the ground truth and predictions of the named classes
//                    (by name, on both sides), pooled into one class and
//                    matched class-agnostically, the paper's single
//                    "vehicle" class. A name neither side has is an error
//                    that lists the names each side has.
//   per_class        each selected class (every class either side has,
//                    without `classes`) evaluated on its own, as pycocotools
//                    with useCats=1 and that category; the split's AP@t is
//                    the mean over classes with ground truth in the split
//                    (the others are null and named), its CD the mean over
//                    classes whose CD is defined.
// Prediction category ids are named by `pred_categories` (categories.h).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/core/split.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/metrics/coco_summary.h"
#include "avdet/metrics/errors.h"
#include "avdet/metrics/evaluation.h"

namespace avdet {

struct ScoreOptions {
  // Ground truth: a COCO JSON file, a VOC XML directory or a YOLO labels
  // directory (ground_truth_reader.h).
  std::string gt_path;
  // YOLO ground truth: names file and images directory.
  GroundTruthReadOptions gt_read;
  // Predictions: COCO results JSON, or a directory of YOLO prediction
  // files (class cx cy w h conf).
  std::string pred_path;
  // Splits file (JSON); empty: one split "full" of every image.
  std::string splits_path;
  // Splits given in memory (the Python module); when set, splits_path is unused.
  std::optional<std::vector<Split>> splits;
  // Names of prediction category ids: "gt", "coco", "coco80" or a
  // categories file; empty: "gt" for COCO ground truth, else "coco" (YOLO
  // predictions: the ground truth's YOLO names, else "coco80").
  std::string pred_categories;
  // Classes selected by name; empty: every class.
  std::vector<std::string> classes;
  // Evaluate each selected class on its own and average.
  bool per_class = false;
  // Also compute COCOeval.summarize()'s twelve figures.
  bool coco_summary = false;
  // Drop predictions whose image is not in the ground truth, with a
  // warning (an error when that drops every prediction).
  bool drop_unknown = false;
  // Protocol, thresholds, maxDets, CD.
  EvaluationOptions evaluation;
  // The error breakdown per split (metrics/errors.h): TIDE's error types at
  // the foreground IoU `errors_iou` (unset: the first IoU threshold) and the
  // background IoU `background_iou` (unset: the lower of 0.1 and half the
  // foreground IoU), each prediction kept per image as maxDets says (coco;
  // voc keeps all); one class when classes are pooled, every selected class
  // with per_class (classification errors between them, and their mean).
  bool errors = false;
  std::optional<double> errors_iou, background_iou;
  // Static vehicles for the breakdown's static type: ground truth in any
  // form ReadGroundTruth reads, its images named by the scored ground
  // truth's keys, never matched nor missed. Empty: none.
  std::string static_path;
  // The same in memory (the Python module), parallel to the ground truth's
  // images; when set, static_path is unused.
  std::optional<StaticBoxes> static_boxes;

  // False, with a reason in *error (when not null), if an option is invalid.
  bool IsValid(std::string* error) const;
};

// One stage of a score run, for `avdet score --timing`: "map the
// predictions" (open, map, find the chunks), "read ground truth", "parse
// predictions" (beside the ground truth with more than one thread),
// "resolve image keys and classes", then per class (summed over classes)
// "per-image matching", "CD assignment", "combine splits", and "COCO
// summary" when asked for.
struct ScoreStage {
  std::string name;
  double seconds = 0;     // wall time
  double peak_mib = 0;    // the process's peak resident memory by the stage's end (MiB; 0: unknown)
  bool beside = false;    // ran at the same time as the stage before it
};

// One class of a per-class run.
struct ClassScore {
  std::string name;
  EvaluationResult result;            // its own figures, per split
  ImageEvaluations images;            // its per-image measurements
  std::vector<CocoSummary> summary;   // per split, with coco_summary
  std::vector<CocoAccumulation> accumulation;  // per split, with coco_summary
};

struct ScoreResult {
  // The split figures: the pooled selection's, or per class the means.
  EvaluationResult result;
  // Pooled: the per-image measurements of the selection.
  ImageEvaluations images;
  bool per_class = false;
  std::vector<std::string> selection;  // selected names; empty: all
  std::vector<ClassScore> classes;     // per-class mode, in selection order
  // Per split: the classes without ground truth in it (left out of means).
  std::vector<std::vector<std::string>> without_gt;
  // Per split, with coco_summary.
  std::vector<CocoSummary> coco_summary;
  // Per split, with errors: the breakdown (its class ids index
  // error_classes), what each box is, the foreground and background IoU.
  std::vector<ErrorBreakdown> errors;
  std::vector<std::string> error_classes;
  ErrorTypes error_types;
  StaticBoxes static_boxes;
  // The ground truth scored (shared with the caller of ScoreSets, never
  // copied); IncrementalScore: the images only.
  std::shared_ptr<const GroundTruthSet> gt;
  size_t num_gt_boxes = 0;  // ground-truth boxes read
  std::vector<Split> splits;
  size_t num_predictions_read = 0;
  size_t num_predictions_dropped = 0;
  size_t num_predictions = 0;  // after dropping
  std::vector<std::string> warnings;  // one line each, for stderr
  std::vector<std::string> notes;     // facts about the inputs, one line each
  // Each stage in the order run (ScoreStage).
  std::vector<ScoreStage> stages;
};

// Static vehicles (ScoreOptions::static_path) read as ground truth and laid
// out along gt's images by key; an image gt lacks is an InputError naming
// `path` unless it has no box.
StaticBoxes ReadStaticBoxes(const std::string& path, const GroundTruthSet& gt);

// Throws InputError for bad input, std::invalid_argument for bad options.
ScoreResult RunScore(const ScoreOptions& options);

// The scoring half of RunScore, on sets already in memory (preds built
// against gt): class selection, evaluation per split, per class, COCO's
// summary. The reading fields of `options` are unused; gt_path and
// pred_path name the two inputs in messages, `pred_naming` says what named
// the predictions' classes. Throws InputError (a class option the data
// cannot satisfy) or std::invalid_argument (bad options).
ScoreResult ScoreSets(std::shared_ptr<const GroundTruthSet> gt, const PredictionSet& preds, std::vector<Split> splits,
                      const ScoreOptions& options, const std::string& pred_naming = "their class names");

// Scoring image by image, for a validation loop that never holds every
// prediction: Add each image once, read Result() at any point. Because
// evaluation is per-image measurements then one combine step, Result()
// equals ScoreSets on the images added, in the order added, each image's
// predictions numbered after the previous images' (the file order that
// breaks ties between equal scores). Classes are matched by name: each
// Add names its own labels. Per-class runs list the classes as ScoreSets
// does for sets whose class_names follow `class_order` (Result's
// argument; names it lacks follow in text order): the ground truth's names,
// then the names only predictions have. COCO's summary and the error
// breakdown need every prediction at once and are refused here (use ScoreSets).
class IncrementalScore {
 public:
  // Throws std::invalid_argument for invalid options or coco_summary.
  IncrementalScore(const ScoreOptions& options, std::vector<Split> splits);

  // One image: its ground truth and predictions, each Detection::label an
  // index into the matching names (kNoLabel: no class). Throws
  // std::invalid_argument for a key already added or a label out of range.
  void Add(const ImageInfo& image, const std::vector<Detection>& gt, const std::vector<std::string>& gt_names,
           const std::vector<Detection>& preds, const std::vector<std::string>& pred_names);

  size_t NumImages() const { return images_.size(); }

  // The figures so far; throws InputError as ScoreSets would (a class
  // option no image satisfies).
  ScoreResult Result(const std::vector<std::string>& class_order = {}) const;

 private:
  // One class's (or the pooled selection's) measurements, image by image.
  struct Track {
    ImageEvaluations images;
  };
  ImageEvaluations Measure(const GroundTruthSet& gt, const PredictionSet& preds, const LabelSelection& labels) const;
  void Extend(Track* track, const ImageEvaluations& image) const;

  ScoreOptions options_;
  std::vector<Split> splits_;
  std::vector<ImageInfo> images_;
  std::unordered_set<std::string> keys_;
  size_t num_gt_boxes_ = 0, num_predictions_ = 0;
  Track pooled_;                            // no class option, or the selection pooled
  std::map<std::string, Track> classes_;    // per_class: by name
  std::set<std::string> seen_gt_names_, seen_pred_names_;
  ImageEvaluations empty_;                  // one image with nothing, for classes first seen late
};

// IoU thresholds from text: a comma-separated list of numbers and ranges
// "start:stop:step", a range being numpy's linspace(start, stop,
// round((stop - start) / step) + 1) as pycocotools builds its thresholds
// ("0.5:0.95:0.05" gives COCO's ten). Throws std::invalid_argument naming
// the bad item; at most 1000 thresholds.
std::vector<double> ParseIouThresholds(std::string_view text);

}  // namespace avdet
