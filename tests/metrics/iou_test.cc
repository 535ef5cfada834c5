#include "avdet/metrics/iou.h"

#include <gtest/gtest.h>

#include "avdet/metrics/center_distance_matrix.h"

namespace avdet {
namespace {

TEST(Iou, ContinuousConvention) {
  // Two 10 x 10 boxes overlapping by 5 x 10: inter 50, union 150.
  EXPECT_DOUBLE_EQ(Iou(Box{0, 0, 10, 10}, Box{5, 0, 10, 10}, IouConvention::kContinuous), 1.0 / 3);
  EXPECT_DOUBLE_EQ(Iou(Box{0, 0, 10, 10}, Box{0, 0, 10, 10}, IouConvention::kContinuous), 1.0);
  // Touching boxes do not overlap.
  EXPECT_EQ(Iou(Box{0, 0, 10, 10}, Box{10, 0, 10, 10}, IouConvention::kContinuous), 0.0);
}

TEST(Iou, CrowdUsesPredictionArea) {
  // Prediction 10 x 10 inside a 100 x 100 crowd region: inter / area_pred = 1.
  EXPECT_DOUBLE_EQ(Iou(Box{10, 10, 10, 10}, Box{0, 0, 100, 100}, IouConvention::kContinuous, true),
                   1.0);
  EXPECT_DOUBLE_EQ(Iou(Box{10, 10, 10, 10}, Box{0, 0, 100, 100}, IouConvention::kContinuous),
                   0.01);
}

TEST(Iou, PlusOneConvention) {
  // Corners [0, 9] inclusive are 10 pixels: boxes x in [0,9] and [5,14]:
  // iw = 9 - 5 + 1 = 5, ih = 10; union = 100 + 100 - 50 = 150.
  EXPECT_DOUBLE_EQ(Iou(Box{0, 0, 9, 9}, Box{5, 0, 9, 9}, IouConvention::kPlusOne), 1.0 / 3);
  // Touching at x = 10 share one pixel column under +1: iw = 1, ih = 11.
  EXPECT_DOUBLE_EQ(Iou(Box{0, 0, 10, 10}, Box{10, 0, 10, 10}, IouConvention::kPlusOne),
                   11.0 / (121 + 121 - 11));
}

TEST(Iou, ZeroAreaBoxes) {
  // Continuous: a zero-width box never overlaps.
  EXPECT_EQ(Iou(Box{5, 0, 0, 10}, Box{0, 0, 10, 10}, IouConvention::kContinuous), 0.0);
  // +1: a zero-width box is one pixel wide: 11 / 121 of an 11 x 11 box.
  EXPECT_DOUBLE_EQ(Iou(Box{5, 0, 0, 10}, Box{0, 0, 10, 10}, IouConvention::kPlusOne),
                   11.0 / 121);
}

TEST(Iou, ExactlyAtThresholdInDouble) {
  // inter = 10, union = 100: IoU must be exactly 0.1 as pycocotools computes it.
  const double v = Iou(Box{0, 0, 10, 1}, Box{0, 0, 100, 1}, IouConvention::kContinuous);
  EXPECT_EQ(v, 10.0 / (10.0 + 100.0 - 10.0));
}

TEST(IouMatrix, RowsArePredictions) {
  const std::vector<Detection> preds = {{Box{0, 0, 10, 10}}, {Box{100, 0, 10, 10}}};
  const std::vector<Detection> gts = {{Box{100, 0, 10, 10}}};
  Matrix m;
  IouMatrix(preds, gts, IouConvention::kContinuous, &m);
  ASSERT_EQ(m.rows(), 2u);
  ASSERT_EQ(m.cols(), 1u);
  EXPECT_EQ(m(0, 0), 0.0);
  EXPECT_EQ(m(1, 0), 1.0);
}

TEST(CenterDistance, Pythagoras) {
  // Centres (5, 5) and (8, 9): distance 5.
  EXPECT_DOUBLE_EQ(CenterDistance(Box{0, 0, 10, 10}, Box{3, 4, 10, 10}), 5.0);
  Matrix m;
  const std::vector<Detection> a = {{Box{0, 0, 10, 10}}};
  const std::vector<Detection> b = {{Box{3, 4, 10, 10}}, {Box{0, 0, 10, 10}}};
  CenterDistanceMatrix(a, b, &m);
  EXPECT_DOUBLE_EQ(m(0, 0), 5.0);
  EXPECT_DOUBLE_EQ(m(0, 1), 0.0);
}

}  // namespace
}  // namespace avdet
