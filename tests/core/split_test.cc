#include "avdet/core/split.h"

#include <gtest/gtest.h>

namespace avdet {
namespace {

ImageInfo Image(const std::string& key) { return ImageInfo{key, SceneOfKey(key), {}, 0, 0}; }

TEST(Split, FullContainsEverything) {
  const Split full = FullSplit();
  EXPECT_EQ(full.name, "full");
  EXPECT_TRUE(full.Contains(Image("granadaallee1/img_1_2")));
  EXPECT_TRUE(full.Contains(Image("img_without_scene")));
}

TEST(Split, PatternsMatchScenesNotFileNames) {
  const Split dynamic{"dynamic", {"*handheld*", "zinkmatttenstr1_moving"}};
  EXPECT_TRUE(dynamic.Contains(Image("herrmanmitschstr4_handheld/img_3_4")));
  EXPECT_TRUE(dynamic.Contains(Image("zinkmatttenstr1_moving/img_3_4")));
  EXPECT_FALSE(dynamic.Contains(Image("herrmanmitschstr4/img_3_4")));
  // The pattern is matched against the scene, so a file name cannot match.
  EXPECT_FALSE(dynamic.Contains(Image("static/handheld_img")));
}

}  // namespace
}  // namespace avdet
