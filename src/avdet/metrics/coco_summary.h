// COCO's own summary: the twelve figures of pycocotools'
// COCOeval.summarize() (bbox), computed as COCOeval.accumulate() computes
// its arrays.
//
// Parameters, always COCO's defaults whatever else was asked: IoU
// thresholds np.linspace(.5, .95, 10), recall points np.linspace(0, 1, 101),
// maxDets 1, 10, 100, area ranges all [0, 1e10], small [0, 32^2], medium
// [32^2, 96^2], large [96^2, 1e10], bounds inclusive. A ground-truth box's
// area is its COCO "area" member where the source has one, else w x h; a
// prediction's is w x h. Ground truth outside an area range is ignored, and
// so is an unmatched prediction outside it. Matching is done once with
// maxDets 100; maxDets 1 and 10 keep each image's first 1 or 10
// predictions of that matching, as accumulate() does.
//
// Figures, in COCOeval.stats order:
//   AP    mean precision over thresholds, recall points (and classes), all areas, maxDets 100
//   AP50, AP75   the same at IoU 0.5 and 0.75 only
//   APs, APm, APl   small, medium, large areas
//   AR1, AR10, AR100   mean over thresholds (and classes) of the maximum
//                      recall with maxDets 1, 10, 100, all areas
//   ARs, ARm, ARl   maxDets 100, small, medium, large areas
// Each is the mean over the values that are defined, as pycocotools takes
// the mean over values > -1: a class without ground truth in an area
// range has no value there. A figure with no defined value (pycocotools'
// -1) is nullopt here, with a reason; never -1.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/core/split.h"
#include "avdet/metrics/evaluation.h"

namespace avdet {

// numpy's linspace(start, stop, num): start + k * ((stop - start) / (num - 1)),
// the last value set to stop.
std::vector<double> NumpyLinspace(double start, double stop, size_t num);
// COCO's ten thresholds, np.linspace(.5, 0.95, 10) (the ninth is 0.8999999999999999).
const std::vector<double>& CocoIouThresholds();

inline constexpr std::array<std::string_view, 12> kCocoSummaryNames = {
    "AP", "AP50", "AP75", "APs", "APm", "APl", "AR1", "AR10", "AR100", "ARs", "ARm", "ARl"};

// accumulate()'s arrays for one class (or one pooled selection) over one
// split: precision[area][maxdet][threshold][recall point] and
// recall[area][maxdet][threshold]; -1 where the area range holds no
// positive ground truth, as in pycocotools.
struct CocoAccumulation {
  static constexpr size_t kAreas = 4, kMaxDets = 3, kRecallPoints = 101;
  size_t num_thresholds = 0;
  std::vector<double> precision;
  std::vector<double> recall;

  double Precision(size_t a, size_t m, size_t t, size_t r) const {
    return precision[((a * kMaxDets + m) * num_thresholds + t) * kRecallPoints + r];
  }
  double Recall(size_t a, size_t m, size_t t) const { return recall[(a * kMaxDets + m) * num_thresholds + t]; }
};

struct CocoSummary {
  std::array<std::optional<double>, 12> stats;
  std::array<std::string, 12> reasons;  // why a figure is nullopt
};

// One accumulation per split, of the boxes `labels` selects (pooled into
// one class).
std::vector<CocoAccumulation> AccumulateCoco(const PredictionSet& preds, const GroundTruthSet& gt,
                                             const std::vector<Split>& splits,
                                             const LabelSelection& labels, int num_threads = 0);

// The twelve figures over the accumulations of one or more classes (one
// for a pooled selection), as summarize() with those catIds.
CocoSummary SummarizeCoco(std::span<const CocoAccumulation* const> classes);

}  // namespace avdet
