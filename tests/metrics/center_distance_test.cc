#include "avdet/metrics/center_distance.h"

#include <gtest/gtest.h>

namespace avdet {
namespace {

TEST(CenterDistance, OptimalAssignmentNotGreedy) {
  // gt centres (5,5) and (25,5); predictions centred at (15,5) and (36,5).
  // Greedy nearest would pair (15,5) with either at 10, then (36,5) with the
  // other: 10 + 31 or 10 + 11. Optimal: (15,5)-(5,5) and (36,5)-(25,5): 10 + 11.
  const std::vector<Detection> gts = {{Box{0, 0, 10, 10}}, {Box{20, 0, 10, 10}}};
  const std::vector<Detection> preds = {{Box{10, 0, 10, 10}, 0.9}, {Box{31, 0, 10, 10}, 0.9}};
  CenterDistanceScratch scratch;
  const auto image = MeasureCenterDistance(preds, gts, CenterDistanceOptions{0.5}, &scratch);
  EXPECT_EQ(image.num_pairs, 2);
  EXPECT_DOUBLE_EQ(image.distance_sum, 21.0);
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
