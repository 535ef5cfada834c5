// CD, the centre-distance metric of Zürn & Burgard (Sec. V), in pixels.
//
// Definition:
//   per image: take the predictions with score >= min_score and the
//     ground truths that are not ignored; assign predictions to ground
//     truths one-to-one minimising the summed Euclidean distance between
//     box centres (x + w/2, y + h/2) (assignment.h; min(n_pred, n_gt) pairs,
//     no IoU gate); the image's CD is the mean distance over its pairs.
//   dataset (split): CD = mean of the image CDs over images that have both
//     ground truth and predictions; mean_over_pairs pools all pairs instead.
// Edge cases: an image with ground truth and no prediction, or the reverse,
//   takes no part and is counted (images_gt_only, images_pred_only); when no
//   image has both, CD is undefined (nullopt) with a reason. Zero-area boxes
//   have a centre like any other box. Scores play no role beyond the filter.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/matrix.h"

namespace avdet {

struct CenterDistanceOptions {
  // Predictions with a score below this take no part. The paper does not
  // state one; 0.5 is the toolkit's default and is named in every output.
  double min_score = 0.5;

  bool IsValid(std::string* error) const;  // a finite min_score
};

// The per-image measurement; merges by summation.
struct CenterDistanceImage {
  int num_gt = 0;          // non-ignored ground truths
  int num_pred = 0;        // predictions with score >= min_score
  int num_pairs = 0;       // min(num_gt, num_pred)
  double distance_sum = 0; // summed real distance of the assigned pairs
};

// Buffers reused across images.
struct CenterDistanceScratch {
  std::vector<Detection> preds;
  std::vector<Detection> gts;
  Matrix distances;
};

CenterDistanceImage MeasureCenterDistance(std::span<const Detection> preds,
                                          std::span<const Detection> gts,
                                          const CenterDistanceOptions& options,
                                          CenterDistanceScratch* scratch);

struct CenterDistanceResult {
  double min_score = 0.5;
  std::optional<double> cd;               // mean over images with both sides
  std::optional<double> mean_over_pairs;  // mean over all assigned pairs
  std::string undefined_reason;
  int64_t images_with_both = 0;
  int64_t images_gt_only = 0;    // ground truth, no prediction
  int64_t images_pred_only = 0;  // prediction, no ground truth
  int64_t pairs = 0;
};

CenterDistanceResult CombineCenterDistance(std::span<const CenterDistanceImage* const> images,
                                           const CenterDistanceOptions& options);

}  // namespace avdet
