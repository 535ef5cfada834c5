#include "avdet/metrics/center_distance.h"

#include <cmath>

#include "avdet/core/error.h"

#include "avdet/metrics/assignment.h"
#include "avdet/metrics/center_distance_matrix.h"

namespace avdet {

bool CenterDistanceOptions::IsValid(std::string* error) const {
  if (!std::isfinite(min_score)) return Invalid(error, "CD min_score must be finite");
  return true;
}

CenterDistanceImage MeasureCenterDistance(std::span<const Detection> preds,
                                          std::span<const Detection> gts,
                                          const CenterDistanceOptions& options,
                                          CenterDistanceScratch* scratch) {
  std::vector<Detection>& kept_preds = scratch->preds;
  std::vector<Detection>& kept_gts = scratch->gts;
  kept_preds.clear();
  kept_gts.clear();
  for (const Detection& p : preds) {
    if (p.score >= options.min_score) kept_preds.push_back(p);
  }
  for (const Detection& g : gts) {
    if (!g.ignore) kept_gts.push_back(g);
  }
  CenterDistanceImage image;
  image.num_gt = static_cast<int>(kept_gts.size());
  image.num_pred = static_cast<int>(kept_preds.size());
  if (kept_preds.empty() || kept_gts.empty()) return image;
  Matrix& distances = scratch->distances;
  CenterDistanceMatrix(kept_preds, kept_gts, &distances);
  const std::vector<int> assignment = MinCostAssignment(distances);
  for (size_t r = 0; r < assignment.size(); ++r) {
    if (assignment[r] < 0) continue;
    image.distance_sum += distances(r, static_cast<size_t>(assignment[r]));
    ++image.num_pairs;
  }
  return image;
}

CenterDistanceResult CombineCenterDistance(std::span<const CenterDistanceImage* const> images,
                                           const CenterDistanceOptions& options) {
  CenterDistanceResult result;
  result.min_score = options.min_score;
  double sum_of_image_means = 0.0;
  double sum_of_distances = 0.0;
  for (const CenterDistanceImage* image : images) {
    if (image->num_gt > 0 && image->num_pred > 0) {
      ++result.images_with_both;
      result.pairs += image->num_pairs;
      sum_of_image_means += image->distance_sum / image->num_pairs;
      sum_of_distances += image->distance_sum;
    } else if (image->num_gt > 0) {
      ++result.images_gt_only;
    } else if (image->num_pred > 0) {
      ++result.images_pred_only;
    }
  }
  if (result.images_with_both == 0) {
    result.undefined_reason = "no image has both ground truth and predictions";
  } else {
    result.cd = sum_of_image_means / static_cast<double>(result.images_with_both);
    result.mean_over_pairs = sum_of_distances / static_cast<double>(result.pairs);
  }
  return result;
}

}  // namespace avdet
