#include "avdet/metrics/center_distance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace avdet {
namespace {

// The total distance of a greedy matcher: the globally closest pair first,
// then the closest of the rest (nearest-first and prediction-order greedy
// agree on the case below).
double GreedyDistanceSum(const std::vector<Detection>& preds, const std::vector<Detection>& gts) {
  std::vector<bool> used_p(preds.size()), used_g(gts.size());
  double sum = 0;
  for (size_t n = 0; n < std::min(preds.size(), gts.size()); ++n) {
    double best = 1e300;
    size_t bp = 0, bg = 0;
    for (size_t p = 0; p < preds.size(); ++p) {
      for (size_t g = 0; g < gts.size(); ++g) {
        if (used_p[p] || used_g[g]) continue;
        const double dx = preds[p].box.CenterX() - gts[g].box.CenterX();
        const double dy = preds[p].box.CenterY() - gts[g].box.CenterY();
        if (std::hypot(dx, dy) < best) best = std::hypot(dx, dy), bp = p, bg = g;
      }
    }
    used_p[bp] = used_g[bg] = true;
    sum += best;
  }
  return sum;
}

TEST(CenterDistance, OptimalAssignmentNotGreedy) {
  // gt centres x = 0 and 40; prediction centres x = 30 and 80 (all y = 5).
  // Greedy takes the closest pair (30, 40) at 10, leaving (80, 0) at 80: 90.
  // The optimal assignment pairs (30, 0) and (80, 40): 30 + 40 = 70.
  const std::vector<Detection> gts = {{Box{-5, 0, 10, 10}}, {Box{35, 0, 10, 10}}};
  const std::vector<Detection> preds = {{Box{25, 0, 10, 10}, 0.9}, {Box{75, 0, 10, 10}, 0.9}};
  ASSERT_DOUBLE_EQ(GreedyDistanceSum(preds, gts), 90.0);  // the case separates the two
  CenterDistanceScratch scratch;
  const auto image = MeasureCenterDistance(preds, gts, CenterDistanceOptions{0.5}, &scratch);
  EXPECT_EQ(image.num_pairs, 2);
  EXPECT_DOUBLE_EQ(image.distance_sum, 70.0);
}

TEST(CenterDistance, ScoreFilterAndIgnoredGroundTruth) {
  const std::vector<Detection> gts = {{Box{0, 0, 10, 10}}, {Box{50, 0, 10, 10}, 1.0, true}};
  const std::vector<Detection> preds = {{Box{3, 4, 10, 10}, 0.5}, {Box{0, 0, 10, 10}, 0.49}};
  CenterDistanceScratch scratch;
  const auto image = MeasureCenterDistance(preds, gts, CenterDistanceOptions{0.5}, &scratch);
  EXPECT_EQ(image.num_gt, 1);
  EXPECT_EQ(image.num_pred, 1);  // 0.49 < 0.5
  EXPECT_DOUBLE_EQ(image.distance_sum, 5.0);
}

TEST(CenterDistance, CombineMeansOverImagesAndPairs) {
  // Image 1: pairs 2 and 4 (mean 3); image 2: one pair 9; image 3: gt only;
  // image 4: predictions only. CD = (3 + 9) / 2 = 6; pooled = 15 / 3 = 5.
  const CenterDistanceImage a{2, 2, 2, 6.0}, b{1, 3, 1, 9.0}, c{2, 0, 0, 0.0}, d{0, 1, 0, 0.0};
  const std::vector<const CenterDistanceImage*> images = {&a, &b, &c, &d};
  const auto r = CombineCenterDistance(images, CenterDistanceOptions{0.5});
  ASSERT_TRUE(r.cd);
  EXPECT_DOUBLE_EQ(*r.cd, 6.0);
  EXPECT_DOUBLE_EQ(*r.mean_over_pairs, 5.0);
  EXPECT_EQ(r.images_with_both, 2);
  EXPECT_EQ(r.images_gt_only, 1);
  EXPECT_EQ(r.images_pred_only, 1);
  EXPECT_EQ(r.pairs, 3);
}

TEST(CenterDistance, UndefinedWithoutImagesHavingBoth) {
  const CenterDistanceImage c{2, 0, 0, 0.0};
  const std::vector<const CenterDistanceImage*> images = {&c};
  const auto r = CombineCenterDistance(images, CenterDistanceOptions{0.5});
  EXPECT_FALSE(r.cd);
  EXPECT_FALSE(r.mean_over_pairs);
  EXPECT_FALSE(r.undefined_reason.empty());
}

}  // namespace
}  // namespace avdet
