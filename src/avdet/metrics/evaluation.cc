#include "avdet/metrics/evaluation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "avdet/core/matrix.h"
#include "avdet/core/parallel.h"
#include "avdet/metrics/iou.h"

namespace avdet {
namespace {

// The number of predictions of image i that take part (selected labels).
size_t SelectedPredictions(const PredictionSet& preds, const EvaluationOptions& options, size_t i) {
  const std::span<const Detection> boxes = preds.BoxesOf(i);
  if (!options.labels.active) return boxes.size();
  size_t n = 0;
  for (const Detection& d : boxes) n += options.labels.KeepsPred(d.label);
  return n;
}

// The number of those image i keeps for AP (maxDets under coco).
uint32_t KeptPredictions(size_t n, const EvaluationOptions& options) {
  if (options.protocol == Protocol::kCoco && options.max_dets > 0) {
    return static_cast<uint32_t>(std::min(n, static_cast<size_t>(options.max_dets)));
  }
  return static_cast<uint32_t>(n);
}

// The boxes of one image that take part (the selected labels), in copies
// reused from image to image.
struct Selection {
  std::vector<Detection> preds, gts;
  std::vector<uint32_t> order;

  void Select(const PredictionSet& all_preds, const GroundTruthSet& gt, const LabelSelection& labels, size_t i,
              std::span<const Detection>* image_preds, std::span<const Detection>* image_gts,
              std::span<const uint32_t>* image_order) {
    *image_preds = all_preds.BoxesOf(i);
    *image_order = all_preds.FileOrderOf(i);
    *image_gts = gt.BoxesOf(i);
    if (!labels.active) return;
    preds.clear();
    order.clear();
    for (size_t k = 0; k < image_preds->size(); ++k) {
      if (!labels.KeepsPred((*image_preds)[k].label)) continue;
      preds.push_back((*image_preds)[k]);
      order.push_back((*image_order)[k]);
    }
    gts.clear();
    for (const Detection& g : *image_gts) {
      if (labels.KeepsGt(g.label)) gts.push_back(g);
    }
    *image_preds = preds;
    *image_order = order;
    *image_gts = gts;
  }
};

// Matches images [first, last) into their slots of `out` (laid out in advance).
void EvaluateRange(const PredictionSet& preds, const GroundTruthSet& gt,
                   const EvaluationOptions& options, size_t first, size_t last,
                   ImageEvaluations* out) {
  const IouConvention convention = IsVocFamily(options.protocol) ? IouConvention::kPlusOne
                                                                 : IouConvention::kContinuous;
  Matrix iou;
  std::vector<uint32_t> order;
  std::vector<Detection> sorted;
  std::vector<double> scores;
  std::vector<uint32_t> file_order;
  std::vector<MatchOutcome> outcomes;
  std::vector<Detection> ranged_gts;
  Selection selection;
  const bool coco = options.protocol == Protocol::kCoco;
  for (size_t i = first; i < last; ++i) {
    std::span<const Detection> image_preds, image_gts;
    std::span<const uint32_t> image_order;
    selection.Select(preds, gt, options.labels, i, &image_preds, &image_gts, &image_order);
    out->num_gt[i] = static_cast<uint32_t>(image_gts.size());
    out->num_gt_ignored[i] = static_cast<uint32_t>(image_gts.size()) - CountPositives(image_gts);
    out->num_predictions[i] = static_cast<uint32_t>(image_preds.size());
    // pycocotools ignores ground truth outside the area range ("all" too).
    std::span<const Detection> match_gts = image_gts;
    if (coco && NeedsAreaRange(image_gts, options.area_range)) {
      ApplyAreaRange(image_gts, options.area_range, &ranged_gts);
      match_gts = ranged_gts;
    }

    // Evaluation order: stable sort by descending score, then maxDets. An
    // image's few predictions are sorted by insertion (stable, and without
    // the buffer std::stable_sort allocates), many by std::stable_sort.
    order.resize(image_preds.size());
    std::iota(order.begin(), order.end(), 0u);
    const auto higher = [&](uint32_t a, uint32_t b) { return image_preds[a].score > image_preds[b].score; };
    if (order.size() <= 16) {
      for (size_t k = 1; k < order.size(); ++k) {
        const uint32_t item = order[k];
        size_t j = k;
        for (; j > 0 && higher(item, order[j - 1]); --j) order[j] = order[j - 1];
        order[j] = item;
      }
    } else {
      std::stable_sort(order.begin(), order.end(), higher);
    }
    order.resize(KeptPredictions(image_preds.size(), options));
    sorted.clear();
    scores.clear();
    file_order.clear();
    for (uint32_t k : order) {
      sorted.push_back(image_preds[k]);
      scores.push_back(image_preds[k].score);
      file_order.push_back(image_order[k]);
    }

    IouMatrix(sorted, match_gts, convention, &iou);
    if (coco) {
      MatchCoco(iou, sorted, match_gts, options.iou_thresholds, &outcomes, options.area_range);
    } else {
      MatchVoc(iou, match_gts, options.iou_thresholds, &outcomes);
    }
    out->matches.SetImage(i, scores, file_order, outcomes, CountPositives(match_gts));
  }
}

// CD's assignment of images [first, last) into their slots of out->center_distance.
void CenterDistanceRange(const PredictionSet& preds, const GroundTruthSet& gt, const EvaluationOptions& options,
                         size_t first, size_t last, ImageEvaluations* out) {
  CenterDistanceScratch scratch;
  Selection selection;
  for (size_t i = first; i < last; ++i) {
    std::span<const Detection> image_preds, image_gts;
    std::span<const uint32_t> image_order;
    selection.Select(preds, gt, options.labels, i, &image_preds, &image_gts, &image_order);
    out->center_distance[i] = MeasureCenterDistance(image_preds, image_gts, options.center_distance, &scratch);
  }
}

// Runs range(first, last) over [0, n) on `threads` threads, each its own share.
template <typename Range>
void OverRanges(size_t n, size_t threads, Range range) {
  ParallelFor(threads, static_cast<int>(threads),
              [&](size_t s) { range(n * s / threads, n * (s + 1) / threads); });
}

// Below a few thousand images a thread costs more than it saves.
size_t ImageThreads(const EvaluationOptions& options, size_t n) {
  return std::min(static_cast<size_t>(options.ResolvedThreads()), std::max<size_t>(1, n / 4096));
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
  if (!center_distance.IsValid(error)) return false;
  if (num_threads < 0) return fail("num_threads must be >= 0");
  return true;
}

std::optional<BoxCountExcess> FindBoxCountExcess(const PredictionSet& preds, const GroundTruthSet& gt) {
  for (size_t i = 0; i < gt.NumImages(); ++i) {
    if (gt.BoxesOf(i).size() > kMaxBoxesPerImage) return BoxCountExcess{false, i, gt.BoxesOf(i).size()};
    if (i < preds.NumImages() && preds.BoxesOf(i).size() > kMaxBoxesPerImage) {
      return BoxCountExcess{true, i, preds.BoxesOf(i).size()};
    }
  }
  return std::nullopt;
}

int EvaluationOptions::ResolvedThreads() const {
  return num_threads > 0 ? num_threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

ImageEvaluations MatchImages(const PredictionSet& preds, const GroundTruthSet& gt,
                             const EvaluationOptions& options) {
  if (const std::optional<BoxCountExcess> e = FindBoxCountExcess(preds, gt)) {
    throw std::length_error("image \"" + gt.images()[e->image].key + "\" holds " + std::to_string(e->count) +
                            (e->predictions ? " predictions" : " ground-truth boxes") + "; at most " +
                            std::to_string(kMaxBoxesPerImage) + " per image are evaluated");
  }
  const size_t n = gt.NumImages();
  std::vector<uint32_t> counts(n);
  for (size_t i = 0; i < n; ++i) counts[i] = KeptPredictions(SelectedPredictions(preds, options, i), options);
  ImageEvaluations out;
  out.matches = MatchTable::Sized(options.iou_thresholds.size(), counts);
  out.num_gt.resize(n);
  out.num_gt_ignored.resize(n);
  out.num_predictions.resize(n);
  // Each thread fills its own range of images.
  OverRanges(n, ImageThreads(options, n), [&](size_t first, size_t last) {
    EvaluateRange(preds, gt, options, first, last, &out);
  });
  return out;
}

void MeasureCenterDistances(const PredictionSet& preds, const GroundTruthSet& gt, const EvaluationOptions& options,
                            ImageEvaluations* out) {
  const size_t n = gt.NumImages();
  out->center_distance.assign(n, CenterDistanceImage{});
  OverRanges(n, ImageThreads(options, n), [&](size_t first, size_t last) {
    CenterDistanceRange(preds, gt, options, first, last, out);
  });
}

ImageEvaluations EvaluateImages(const PredictionSet& preds, const GroundTruthSet& gt,
                                const EvaluationOptions& options) {
  ImageEvaluations out = MatchImages(preds, gt, options);
  if (options.center_distance_enabled) MeasureCenterDistances(preds, gt, options, &out);
  return out;
}

EvaluationResult Evaluate(const PredictionSet& preds, const GroundTruthSet& gt,
                          const std::vector<Split>& splits, const EvaluationOptions& options) {
  return CombineSplits(EvaluateImages(preds, gt, options), gt, splits, options);
}

EvaluationResult CombineSplits(const ImageEvaluations& images, const GroundTruthSet& gt,
                               const std::vector<Split>& splits, const EvaluationOptions& options) {
  EvaluationResult result;
  result.options = options;
  const std::vector<uint32_t> pooled = PooledOrder(images.matches, options.protocol, options.ResolvedThreads());
  AveragePrecisionOptions ap_options;
  ap_options.protocol = options.protocol;
  ap_options.keep_curve = options.keep_curves;
  ap_options.threads = options.ResolvedThreads();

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
      ++split_result.num_images;
      split_result.num_gt += images.num_gt[i];
      split_result.num_gt_ignored += images.num_gt_ignored[i];
      split_result.num_predictions += images.num_predictions[i];
      if (!images.center_distance.empty()) distances.push_back(&images.center_distance[i]);
    }
    // A split of every image needs no selection.
    const std::vector<bool> every;
    const bool every_image = split_result.num_images == static_cast<int64_t>(gt.NumImages());
    split_result.ap = ComputeAveragePrecision(images.matches, pooled, every_image ? every : in_split,
                                              options.iou_thresholds, ap_options);
    if (!images.center_distance.empty()) {
      split_result.center_distance = CombineCenterDistance(distances, options.center_distance);
    } else {
      split_result.center_distance.undefined_reason = "not measured";
    }
    result.splits.push_back(std::move(split_result));
  }
  return result;
}

}  // namespace avdet
