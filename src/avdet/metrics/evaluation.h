// Scoring a prediction set against ground truth: per-image measurements
// (IoU and centre-distance matrices once per image, then matching), then
// one combine step per split (AP per IoU threshold, CD).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/core/split.h"
#include "avdet/metrics/average_precision.h"
#include "avdet/metrics/center_distance.h"
#include "avdet/metrics/matching.h"
#include "avdet/metrics/protocol.h"

namespace avdet {

// Which boxes take part, by label (Detection::label, an index into each
// set's class_names). Inactive: every box, whatever its label.
struct LabelSelection {
  bool active = false;
  std::vector<int32_t> gt_labels;    // ground-truth labels kept
  std::vector<int32_t> pred_labels;  // prediction labels kept

  bool KeepsGt(int32_t label) const { return !active || Has(gt_labels, label); }
  bool KeepsPred(int32_t label) const { return !active || Has(pred_labels, label); }

 private:
  static bool Has(const std::vector<int32_t>& labels, int32_t label) {
    for (int32_t l : labels) {
      if (l == label) return true;
    }
    return false;
  }
};

struct EvaluationOptions {
  // How AP is matched and integrated (protocol.h).
  Protocol protocol = Protocol::kCoco;
  // IoU thresholds of the AP figures; each in (0, 1]. The paper's: 0.1, 0.2, 0.3.
  std::vector<double> iou_thresholds = {0.1, 0.2, 0.3};
  // coco only: predictions kept per image, highest scores first (pycocotools'
  // maxDets); 0 keeps all. voc and voc11 never truncate.
  int max_dets = 100;
  // CD's score filter.
  CenterDistanceOptions center_distance;
  // Keep per-detection precision/recall curves in the results.
  bool keep_curves = true;
  // Threads for the per-image stage and the thresholds' AP (and, in
  // `avdet score`, for opening the predictions beside the ground truth);
  // 0: one per hardware thread (ResolvedThreads).
  int num_threads = 0;
  int ResolvedThreads() const;
  // The boxes that take part: the selected classes are pooled into one and
  // matched class-agnostically. Boxes of other labels are dropped before
  // maxDets, so they take no match and no slot.
  LabelSelection labels;
  // coco only: ground truth whose area (Detection::RangeArea) lies outside
  // is ignored, and so is an unmatched prediction outside it.
  AreaRange area_range = kAreaAll;
  // Measure CD (the per-image assignment); off where only AP is wanted.
  bool center_distance_enabled = true;

  // False, with a reason in *error, if a field is out of range.
  bool IsValid(std::string* error) const;
};

// The per-image stage: one match record and one CD measurement per
// ground-truth image, in gt.images() order.
struct ImageEvaluations {
  MatchTable matches;
  std::vector<CenterDistanceImage> center_distance;  // empty when CD is off
  // Per image: ground-truth boxes, ignored ones among them, and predictions
  // of the selected labels (before maxDets).
  std::vector<uint32_t> num_gt, num_gt_ignored, num_predictions;
};

// The most ground-truth boxes, and the most predictions, one image may
// hold. An image's IoU and centre-distance matrices grow with the product
// of the two and CD's assignment with its cube; 10,000 is far above any
// real image (COCO's densest hold a few hundred boxes) and keeps one image
// under a gigabyte.
inline constexpr size_t kMaxBoxesPerImage = 10000;

// The first image holding more than kMaxBoxesPerImage ground-truth boxes or
// predictions, if any.
struct BoxCountExcess {
  bool predictions = false;  // which side: predictions, else ground truth
  size_t image = 0;          // index into gt.images()
  size_t count = 0;
};
std::optional<BoxCountExcess> FindBoxCountExcess(const PredictionSet& preds, const GroundTruthSet& gt);

// Throws std::length_error naming the image when FindBoxCountExcess finds one.
ImageEvaluations EvaluateImages(const PredictionSet& preds, const GroundTruthSet& gt,
                                const EvaluationOptions& options);
// Its two passes, for callers that time them apart: the matching (every
// field but center_distance), then CD's assignment into
// out->center_distance (whatever options.center_distance_enabled says).
// Each runs over image ranges on options.num_threads threads; the figures
// never depend on the count.
ImageEvaluations MatchImages(const PredictionSet& preds, const GroundTruthSet& gt,
                             const EvaluationOptions& options);
void MeasureCenterDistances(const PredictionSet& preds, const GroundTruthSet& gt, const EvaluationOptions& options,
                            ImageEvaluations* out);

struct SplitResult {
  std::string name;
  std::vector<std::string> scene_patterns;
  int64_t num_images = 0;
  int64_t num_gt = 0;            // ground-truth boxes, ignored ones included
  int64_t num_gt_ignored = 0;    // difficult or crowd
  int64_t num_predictions = 0;   // before maxDets truncation
  std::vector<ApResult> ap;      // parallel to options.iou_thresholds
  CenterDistanceResult center_distance;
};

struct EvaluationResult {
  EvaluationOptions options;
  std::vector<SplitResult> splits;
};

// Requires: options.IsValid(); preds built against gt.
EvaluationResult Evaluate(const PredictionSet& preds, const GroundTruthSet& gt,
                          const std::vector<Split>& splits, const EvaluationOptions& options);

// The combine step alone, from per-image measurements EvaluateImages made
// with the same options (so several callers can share them).
EvaluationResult CombineSplits(const ImageEvaluations& images, const GroundTruthSet& gt,
                               const std::vector<Split>& splits, const EvaluationOptions& options);

}  // namespace avdet
