#include "avdet/core/box.h"

#include <gtest/gtest.h>

#include <sstream>

#include "avdet/core/dataset.h"

namespace avdet {
namespace {

TEST(Box, CornersAndCentre) {
  const Box b = Box::FromCorners(10, 20, 40, 30);  // 30 x 10
  EXPECT_EQ(b, (Box{10, 20, 30, 10}));
  EXPECT_DOUBLE_EQ(b.Area(), 300.0);
  EXPECT_DOUBLE_EQ(b.CenterX(), 25.0);
  EXPECT_DOUBLE_EQ(b.CenterY(), 25.0);
  EXPECT_DOUBLE_EQ(b.Right(), 40.0);
  EXPECT_DOUBLE_EQ(b.Bottom(), 30.0);
}

TEST(Box, DegenerateBoxHasZeroArea) {
  EXPECT_DOUBLE_EQ((Box{5, 5, 0, 7}).Area(), 0.0);
}

TEST(Box, Prints) {
  std::ostringstream os;
  os << Detection{Box{1, 2, 3, 4}, 0.5, true, false};
  EXPECT_EQ(os.str(), "Detection(Box(x=1, y=2, w=3, h=4), score=0.5, ignore)");
}

TEST(Dataset, SceneOfKey) {
  EXPECT_EQ(SceneOfKey("granadaallee1/img_00012_1620000000"), "granadaallee1");
  EXPECT_EQ(SceneOfKey("a/b/img_1"), "a/b");
  EXPECT_EQ(SceneOfKey("000001"), "");
}

TEST(Dataset, IndexFindsKeysAndIds) {
  GroundTruthSet gt;
  gt.Assign({ImageInfo{"s/a", "s", 7, 0, 0}, ImageInfo{"b", "", std::nullopt, 0, 0}},
            {{Detection{}}, {}});
  EXPECT_EQ(gt.FindByKey("b"), 1u);
  EXPECT_EQ(gt.FindById(7), 0u);
  EXPECT_FALSE(gt.FindById(0));
  EXPECT_FALSE(gt.FindByKey("s"));
  EXPECT_EQ(gt.NumBoxes(), 1u);
  EXPECT_EQ(gt.BoxesOf(0).size(), 1u);
  EXPECT_EQ(gt.BoxesOf(1).size(), 0u);
  // A copy has its own key index (views into its own strings).
  GroundTruthSet copy = gt;
  gt = GroundTruthSet();
  EXPECT_EQ(copy.FindByKey("s/a"), 0u);
}

TEST(Dataset, SparseIdsUseTheMap) {
  GroundTruthSet gt;
  gt.Assign({ImageInfo{"a", "", 5, 0, 0}, ImageInfo{"b", "", 1000000007, 0, 0}}, {{}, {}});
  EXPECT_EQ(gt.FindById(1000000007), 1u);
  EXPECT_EQ(gt.FindById(5), 0u);
  EXPECT_FALSE(gt.FindById(6));
}

TEST(Dataset, PredictionsGroupByImageInFileOrder) {
  // File order: image 1, image 0, image 1.
  PredictionSet preds;
  const std::vector<Detection> boxes = {{Box{1, 0, 1, 1}, 0.1}, {Box{2, 0, 1, 1}, 0.2},
                                        {Box{3, 0, 1, 1}, 0.3}};
  const std::vector<uint32_t> image_of = {1, 0, 1};
  preds.Assign(2, boxes, image_of);
  ASSERT_EQ(preds.BoxesOf(1).size(), 2u);
  EXPECT_EQ(preds.BoxesOf(1)[0].score, 0.1);
  EXPECT_EQ(preds.BoxesOf(1)[1].score, 0.3);
  EXPECT_EQ(preds.FileOrderOf(1)[1], 2u);
  EXPECT_EQ(preds.FileOrderOf(0)[0], 1u);
  EXPECT_EQ(preds.NumBoxes(), 3u);
}

}  // namespace
}  // namespace avdet
