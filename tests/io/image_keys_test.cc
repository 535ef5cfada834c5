// The image-key rules of image_keys.h, one step at a time: COCO ids, exact
// keys, file names with their extension, bare stems, numeric stems, an
// Ultralytics file_name member, ambiguity and repeated file names.
#include "avdet/io/image_keys.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "avdet/core/error.h"
#include "avdet/io/coco_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;

GroundTruthSet WithKeys(const std::vector<std::string>& keys, bool with_ids) {
  std::vector<ImageInfo> images;
  for (size_t k = 0; k < keys.size(); ++k) {
    ImageInfo info;
    info.key = keys[k];
    info.scene = SceneOfKey(keys[k]);
    if (with_ids) info.id = static_cast<int64_t>(k + 1);
    images.push_back(info);
  }
  GroundTruthSet gt;
  gt.path = "gt.json";
  gt.Assign(std::move(images), std::vector<std::vector<Detection>>(keys.size()));
  return gt;
}

TEST(KeyParts, StemAndExtension) {
  EXPECT_EQ(KeyStem("./data/vid_4_1000.jpg"), "vid_4_1000");
  EXPECT_EQ(KeyStem("vid_4_1000"), "vid_4_1000");
  EXPECT_EQ(KeyStem("a.b/c"), "c");
  EXPECT_EQ(StripKeyExtension("./data/vid_4_1000.jpg"), "./data/vid_4_1000");
  EXPECT_EQ(StripKeyExtension("a.b/c"), "a.b/c");  // the dot is in a directory
}

TEST(ImageKeyResolver, IdsFirstThenNothingElseForCocoGroundTruth) {
  const GroundTruthSet gt = WithKeys({"./data/00001", "./data/00002"}, true);
  const ImageKeyResolver r(gt);
  EXPECT_EQ(r.ById(2, "p.json", "[0]"), 1u);
  EXPECT_FALSE(r.ById(7, "p.json", "[0]").has_value());  // ids are authoritative
}

TEST(ImageKeyResolver, ExactKeyThenFileNameThenStem) {
  const GroundTruthSet gt = WithKeys({"./data/vid_4_1000", "data/train/vid_4_1020", "sceneA/img_1_5"}, true);
  const ImageKeyResolver r(gt);
  EXPECT_EQ(r.ByKey("sceneA/img_1_5", "p", ""), 2u);          // exact
  EXPECT_EQ(r.ByKey("./data/vid_4_1000.jpg", "p", ""), 0u);   // file_name as written
  EXPECT_EQ(r.ByKey("vid_4_1020", "p", ""), 1u);              // bare stem (Ultralytics)
  EXPECT_EQ(r.ByKey("vid_4_1020.png", "p", ""), 1u);          // base name
  EXPECT_EQ(r.ByKey("/abs/elsewhere/img_1_5.jpg", "p", ""), 2u);  // another directory
  EXPECT_FALSE(r.ByKey("vid_4_9999", "p", "").has_value());
}

TEST(ImageKeyResolver, AmbiguousStemNamesTheCandidates) {
  const GroundTruthSet gt = WithKeys({"a/img_1", "b/img_1", "c/img_2"}, false);
  const ImageKeyResolver r(gt);
  EXPECT_EQ(r.ByKey("a/img_1", "p", ""), 0u);  // the exact key is not ambiguous
  EXPECT_EQ(r.ByKey("img_2", "p", ""), 2u);
  try {
    r.ByKey("img_1", "pred.json", "[3].image_id");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("pred.json: [3].image_id"));
    EXPECT_THAT(e.what(), HasSubstr("\"a/img_1\""));
    EXPECT_THAT(e.what(), HasSubstr("\"b/img_1\""));
  }
}

TEST(ImageKeyResolver, NumericStemsForGroundTruthWithoutIds) {
  const GroundTruthSet gt = WithKeys({"00001", "00002", "scene/00010", "x12"}, false);
  const ImageKeyResolver r(gt);
  EXPECT_EQ(r.ById(1, "p", ""), 0u);   // int("00001"), as Ultralytics writes it
  EXPECT_EQ(r.ById(10, "p", ""), 2u);  // the stem of a key in a folder
  EXPECT_FALSE(r.ById(12, "p", "").has_value());
  const GroundTruthSet twice = WithKeys({"a/007", "b/7"}, false);
  EXPECT_THROW(ImageKeyResolver(twice).ById(7, "p", ""), InputError);
}

TEST(ImageKeyResolver, RepeatedFileNameRefusesStringKeysOnly) {
  const testing::ScratchDir dir;
  const std::string path = dir.Write("gt.json", R"({"images": [
      {"id": 4, "file_name": "./data/a.jpg"}, {"id": 5, "file_name": "./data/a.jpg"},
      {"id": 6, "file_name": "./data/b.jpg"}], "annotations": []})");
  const GroundTruthSet gt = ReadCocoGroundTruth(path);
  const ImageKeyResolver r(gt);
  EXPECT_EQ(r.ById(5, "p", ""), 1u);  // integer ids are fine
  try {
    r.ByKey("b", "p", "");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(e.what(), HasSubstr("ids 4 and 5"));
  }
}

TEST(UltralyticsResults, FileNameMemberFindsTheImage) {
  const testing::ScratchDir dir;
  const GroundTruthSet gt = WithKeys({"sceneA/img_1_5", "sceneA/img_2_6"}, false);
  const std::string path = dir.Write("pred.json", R"([
      {"image_id": 99, "file_name": "/runs/val/img_2_6.jpg", "bbox": [0, 0, 1, 1], "score": 0.5}])");
  const PredictionSet preds = ReadCocoResults(path, gt);
  EXPECT_EQ(preds.BoxesOf(1).size(), 1u);
}

// A name read from an input names a file inside its folder, or is refused
// with the name quoted (heatmaps/<key>.npy, flow/<key>.flo).
TEST(PathInside, KeepsANameInsideItsFolder) {
  EXPECT_EQ(PathInside("heatmaps", "scene_a/img_1_100", ".npy"), "heatmaps/scene_a/img_1_100.npy");
  EXPECT_EQ(PathInside("heatmaps/", "img..1", ".npy"), "heatmaps/img..1.npy");  // ".." inside a name is a name
  EXPECT_EQ(PathInside("", "a"), "./a");
  for (const std::string& name : std::vector<std::string>{"../elsewhere/x", "/etc/passwd", "a/../../b", "a/./b", "a//b", "a/", "", ".", "..",
                                 std::string("a\0b", 3)}) {
    EXPECT_FALSE(NameOutsideReason(name).empty()) << name;
    try {
      PathInside("heatmaps", name, ".npy", "gt.json", "images[0].file_name");
      ADD_FAILURE() << "no InputError for \"" << name << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "gt.json");
      EXPECT_EQ(e.where(), "images[0].file_name");
      EXPECT_THAT(e.what(), HasSubstr("outside heatmaps"));
    }
  }
  try {
    PathInside("heatmaps", "../elsewhere/x");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "heatmaps");  // the folder, when no source is named
    EXPECT_THAT(e.what(), HasSubstr("\"../elsewhere/x\" has a \"..\" component"));
  }
}

}  // namespace
}  // namespace avdet
