#include "avdet/metrics/evaluation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <thread>

#include "avdet/core/matrix.h"
#include "avdet/metrics/iou.h"

namespace avdet {
namespace {

// The number of predictions image i keeps for AP (maxDets under coco).
uint32_t KeptPredictions(const PredictionSet& preds, const EvaluationOptions& options, size_t i) {
  const size_t n = preds.BoxesOf(i).size();
  if (options.protocol == Protocol::kCoco && options.max_dets > 0) {
    return static_cast<uint32_t>(std::min(n, static_cast<size_t>(options.max_dets)));
  }
  return static_cast<uint32_t>(n);
}

// Evaluates images [first, last) into their slots of `out` (laid out in advance).
void EvaluateRange(const PredictionSet& preds, const GroundTruthSet& gt,
                   const EvaluationOptions& options, size_t first, size_t last,
                   ImageEvaluations* out) {
  const IouConvention convention = IsVocFamily(options.protocol) ? IouConvention::kPlusOne
                                                                 : IouConvention::kContinuous;
  Matrix iou;
  CenterDistanceScratch cd_scratch;
  std::vector<uint32_t> order;
  std::vector<Detection> sorted;
  std::vector<double> scores;
  std::vector<uint32_t> file_order;
  std::vector<MatchOutcome> outcomes;
  for (size_t i = first; i < last; ++i) {
    const std::span<const Detection> image_preds = preds.BoxesOf(i);
    const std::span<const uint32_t> image_order = preds.FileOrderOf(i);
    const std::span<const Detection> image_gts = gt.BoxesOf(i);

    // Evaluation order: stable sort by descending score, then maxDets.
    order.resize(image_preds.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      return image_preds[a].score > image_preds[b].score;
    });
    order.resize(KeptPredictions(preds, options, i));
    sorted.clear();
    scores.clear();
    file_order.clear();
    for (uint32_t k : order) {
      sorted.push_back(image_preds[k]);
      scores.push_back(image_preds[k].score);
      file_order.push_back(image_order[k]);
    }

    IouMatrix(sorted, image_gts, convention, &iou);
    if (options.protocol == Protocol::kCoco) {
      MatchCoco(iou, sorted, image_gts, options.iou_thresholds, &outcomes);
    } else {
      MatchVoc(iou, image_gts, options.iou_thresholds, &outcomes);
    }
    out->matches.SetImage(i, scores, file_order, outcomes, CountPositives(image_gts));
    out->center_distance[i] =
        MeasureCenterDistance(image_preds, image_gts, options.center_distance, &cd_scratch);
  }
}

}  // namespace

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
  if (num_threads < 0) return fail("num_threads must be >= 0");
  return true;
}

ImageEvaluations EvaluateImages(const PredictionSet& preds, const GroundTruthSet& gt,
                                const EvaluationOptions& options) {
  const size_t n = gt.NumImages();
  size_t threads = options.num_threads > 0 ? static_cast<size_t>(options.num_threads)
                                           : std::max(1u, std::thread::hardware_concurrency());
  // Below a few thousand images a thread costs more than it saves.
  threads = std::min(threads, std::max<size_t>(1, n / 4096));
  std::vector<uint32_t> counts(n);
  for (size_t i = 0; i < n; ++i) counts[i] = KeptPredictions(preds, options, i);
  ImageEvaluations out;
  out.matches = MatchTable::Sized(options.iou_thresholds.size(), counts);
  out.center_distance.resize(n);
  // Each thread fills its own range of images.
  std::vector<std::thread> workers;
  for (size_t s = 1; s < threads; ++s) {
    workers.emplace_back(EvaluateRange, std::cref(preds), std::cref(gt), std::cref(options),
                         n * s / threads, n * (s + 1) / threads, &out);
  }
  EvaluateRange(preds, gt, options, 0, n / threads, &out);
  for (std::thread& w : workers) w.join();
  return out;
}

EvaluationResult Evaluate(const PredictionSet& preds, const GroundTruthSet& gt,
                          const std::vector<Split>& splits, const EvaluationOptions& options) {
  return CombineSplits(EvaluateImages(preds, gt, options), preds, gt, splits, options);
}

EvaluationResult CombineSplits(const ImageEvaluations& images, const PredictionSet& preds,
                               const GroundTruthSet& gt, const std::vector<Split>& splits,
                               const EvaluationOptions& options) {
  EvaluationResult result;
  result.options = options;
  const std::vector<uint32_t> pooled = PooledOrder(images.matches, options.protocol);
  AveragePrecisionOptions ap_options;
  ap_options.protocol = options.protocol;
  ap_options.keep_curve = options.keep_curves;

  std::vector<bool> in_split(gt.NumImages());
  std::vector<const CenterDistanceImage*> distances;
  for (const Split& split : splits) {
    SplitResult split_result;
    split_result.name = split.name;
    split_result.scene_patterns = split.scene_patterns;
    distances.clear();
    for (size_t i = 0; i < gt.NumImages(); ++i) {
      in_split[i] = split.Contains(gt.images()[i]);
      if (!in_split[i]) continue;
      const auto boxes = gt.BoxesOf(i);
      ++split_result.num_images;
      split_result.num_gt += static_cast<int64_t>(boxes.size());
      split_result.num_gt_ignored += static_cast<int64_t>(boxes.size()) - CountPositives(boxes);
      split_result.num_predictions += static_cast<int64_t>(preds.BoxesOf(i).size());
      distances.push_back(&images.center_distance[i]);
    }
    split_result.ap =
        ComputeAveragePrecision(images.matches, pooled, in_split, options.iou_thresholds, ap_options);
    split_result.center_distance = CombineCenterDistance(distances, options.center_distance);
    result.splits.push_back(std::move(split_result));
  }
  return result;
}

}  // namespace avdet
