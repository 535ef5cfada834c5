#include "avdet/metrics/evaluation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "avdet/core/matrix.h"
#include "avdet/metrics/iou.h"

namespace avdet {

bool EvaluationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (iou_thresholds.empty()) return fail("at least one IoU threshold is required");
  for (double t : iou_thresholds) {
    if (!std::isfinite(t) || t <= 0.0 || t > 1.0) {
      return fail("IoU thresholds must lie in (0, 1], got " + std::to_string(t));
    }
  }
  if (max_dets < 0) return fail("max_dets must be >= 0 (0 keeps all predictions)");
  if (!std::isfinite(center_distance.min_score)) return fail("CD min_score must be finite");
  return true;
}

std::vector<ImageEvaluation> EvaluateImages(const PredictionSet& preds,
                                            const GroundTruthSet& gt,
                                            const EvaluationOptions& options) {
  const IouConvention convention = IsVocFamily(options.protocol) ? IouConvention::kPlusOne
                                                                 : IouConvention::kContinuous;
  std::vector<ImageEvaluation> out(gt.images.size());
  Matrix matrix;
  std::vector<size_t> order;
  std::vector<Detection> sorted;
  for (size_t i = 0; i < gt.images.size(); ++i) {
    const std::vector<Detection>& image_preds = preds.boxes[i];
    const std::vector<Detection>& image_gts = gt.boxes[i];
    ImageEvaluation& record = out[i];

    // Evaluation order: stable sort by descending score, then maxDets.
    order.resize(image_preds.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return image_preds[a].score > image_preds[b].score;
    });
    if (options.protocol == Protocol::kCoco && options.max_dets > 0 &&
        order.size() > static_cast<size_t>(options.max_dets)) {
      order.resize(static_cast<size_t>(options.max_dets));
    }
    sorted.clear();
    record.matches.scores.clear();
    record.matches.file_order.clear();
    for (size_t k : order) {
      sorted.push_back(image_preds[k]);
      record.matches.scores.push_back(image_preds[k].score);
      record.matches.file_order.push_back(preds.file_order[i][k]);
    }

    IouMatrix(sorted, image_gts, convention, &matrix);
    if (options.protocol == Protocol::kCoco) {
      MatchCoco(matrix, sorted, image_gts, options.iou_thresholds, &record.matches);
    } else {
      MatchVoc(matrix, image_gts, options.iou_thresholds, &record.matches);
    }
    record.center_distance =
        MeasureCenterDistance(image_preds, image_gts, options.center_distance, &matrix);
  }
  return out;
}

EvaluationResult Evaluate(const PredictionSet& preds, const GroundTruthSet& gt,
                          const std::vector<Split>& splits, const EvaluationOptions& options) {
  EvaluationResult result;
  result.options = options;
  const std::vector<ImageEvaluation> images = EvaluateImages(preds, gt, options);
  AveragePrecisionOptions ap_options;
  ap_options.protocol = options.protocol;
  ap_options.keep_curve = options.keep_curves;

  std::vector<const ImageMatches*> matches;
  std::vector<const CenterDistanceImage*> distances;
  for (const Split& split : splits) {
    SplitResult split_result;
    split_result.name = split.name;
    split_result.scene_patterns = split.scene_patterns;
    matches.clear();
    distances.clear();
    for (size_t i = 0; i < gt.images.size(); ++i) {
      if (!split.Contains(gt.images[i])) continue;
      ++split_result.num_images;
      split_result.num_gt += static_cast<int64_t>(gt.boxes[i].size());
      for (const Detection& g : gt.boxes[i]) split_result.num_gt_ignored += g.ignore ? 1 : 0;
      split_result.num_predictions += static_cast<int64_t>(preds.boxes[i].size());
      matches.push_back(&images[i].matches);
      distances.push_back(&images[i].center_distance);
    }
    split_result.ap = ComputeAveragePrecision(matches, options.iou_thresholds, ap_options);
    split_result.center_distance = CombineCenterDistance(distances, options.center_distance);
    result.splits.push_back(std::move(split_result));
  }
  return result;
}

}  // namespace avdet
