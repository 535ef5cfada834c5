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
  gt.images = {ImageInfo{"s/a", "s", 7, 0, 0}, ImageInfo{"b", "", std::nullopt, 0, 0}};
  gt.boxes.resize(2);
  gt.boxes[0].push_back(Detection{});
  gt.BuildIndex();
  EXPECT_EQ(gt.index_by_key.at("b"), 1u);
  EXPECT_EQ(gt.index_by_id.at(7), 0u);
  EXPECT_EQ(gt.index_by_id.count(0), 0u);
  EXPECT_EQ(gt.NumBoxes(), 1u);
}

}  // namespace
}  // namespace avdet
