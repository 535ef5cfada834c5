// COCO ground truth and COCO results: keys, ids, crowd flags, class
// filtering, image_id resolution, and errors that name file, JSON path and
// what was expected.
#include "avdet/io/coco_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <optional>
#include <vector>
#include <string>

#include "avdet/core/error.h"
#include "avdet/io/categories.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using testing::ScratchDir;

// Three images listed out of id order; one without file_name; one in a
// scene directory whose name holds a dot.
constexpr const char* kGroundTruth = R"({
  "images": [
    {"id": 30, "file_name": "sceneA/img_000012_1620000000123.jpg", "width": 640, "height": 480},
    {"id": 10, "file_name": "top.png"},
    {"id": 7},
    {"id": 20, "file_name": "seq.v2/img_5"}
  ],
  "annotations": [
    {"id": 1, "image_id": 30, "category_id": 1, "bbox": [1, 2, 3, 4], "iscrowd": 0},
    {"id": 2, "image_id": 10, "category_id": 2, "bbox": [5.5, 6, 7, 8.25], "iscrowd": 1},
    {"id": 3, "image_id": 30, "category_id": 3, "bbox": [10, 20, 0, 0]},
    {"id": 4, "image_id": 20, "category_id": 1, "bbox": [0, 0, 2, 2]}
  ],
  "categories": [
    {"id": 1, "name": "car"},
    {"id": 2, "name": "person"},
    {"id": 3, "name": "truck"}
  ]
})";

// Runs `read`, expecting an InputError whose file is `file`, whose
// position is `where`, and whose message names both and holds `expected`.
void ExpectCocoError(const std::function<void()>& read, const std::string& file,
                      const std::string& where, const std::string& expected) {
  try {
    read();
    ADD_FAILURE() << "no InputError thrown; expected one at " << where;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.where(), where);
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr(file));
    EXPECT_THAT(what, HasSubstr(where));
    EXPECT_THAT(what, HasSubstr(expected));
  }
}

using testing::BoxesOf;

std::vector<uint32_t> FileOrder(const PredictionSet& p, size_t image) {
  const auto order = p.FileOrderOf(image);
  return {order.begin(), order.end()};
}

size_t IdIndex(const GroundTruthSet& gt, int64_t id) {
  const std::optional<size_t> i = gt.FindById(id);
  EXPECT_TRUE(i.has_value()) << "image id " << id;
  return i.value_or(0);
}

using testing::KeyIndex;

size_t IndexOf(const GroundTruthSet& gt, const std::string& key) { return KeyIndex(gt, key); }

TEST(CocoGroundTruth, KeysAreFileNamesWithoutExtensionAndScenesTheirDirectory) {
  const ScratchDir dir;
  const GroundTruthSet gt = ReadCocoGroundTruth(dir.Write("gt.json", kGroundTruth));
  EXPECT_EQ(gt.source, GroundTruthSource::kCoco);
  ASSERT_EQ(gt.images().size(), 4u);
  // Sorted by id: 7, 10, 20, 30.
  EXPECT_EQ(gt.images()[0].key, "7");  // no file_name: the id as text
  EXPECT_EQ(gt.images()[0].scene, "");
  EXPECT_EQ(gt.images()[1].key, "top");
  EXPECT_EQ(gt.images()[1].scene, "");
  // The dot in the directory name is not an extension.
  EXPECT_EQ(gt.images()[2].key, "seq.v2/img_5");
  EXPECT_EQ(gt.images()[2].scene, "seq.v2");
  EXPECT_EQ(gt.images()[3].key, "sceneA/img_000012_1620000000123");
  EXPECT_EQ(gt.images()[3].scene, "sceneA");
  EXPECT_EQ(gt.images()[3].width, 640);
  EXPECT_EQ(gt.images()[3].height, 480);
  EXPECT_EQ(gt.images()[1].width, 0);  // unknown
  EXPECT_EQ(gt.images()[1].height, 0);
}

TEST(CocoGroundTruth, ImagesSortedByIdAndBoxesFollowTheirImage) {
  const ScratchDir dir;
  const GroundTruthSet gt = ReadCocoGroundTruth(dir.Write("gt.json", kGroundTruth));
  ASSERT_EQ(gt.images().size(), 4u);
  ASSERT_EQ(gt.NumImages(), 4u);
  EXPECT_EQ(gt.images()[0].id, 7);
  EXPECT_EQ(gt.images()[1].id, 10);
  EXPECT_EQ(gt.images()[2].id, 20);
  EXPECT_EQ(gt.images()[3].id, 30);
  EXPECT_EQ(IdIndex(gt, 30), 3u);
  EXPECT_EQ(KeyIndex(gt, "top"), 1u);

  EXPECT_TRUE(BoxesOf(gt, 0).empty());  // id 7 has no annotation
  ASSERT_EQ(BoxesOf(gt, 1).size(), 1u);
  EXPECT_EQ(BoxesOf(gt, 1)[0].box, (Box{5.5, 6, 7, 8.25}));
  ASSERT_EQ(BoxesOf(gt, 2).size(), 1u);
  EXPECT_EQ(BoxesOf(gt, 2)[0].box, (Box{0, 0, 2, 2}));
  // Id 30: annotations 1 and 3, in file order; a zero-size box is legal.
  ASSERT_EQ(BoxesOf(gt, 3).size(), 2u);
  EXPECT_EQ(BoxesOf(gt, 3)[0].box, (Box{1, 2, 3, 4}));
  EXPECT_EQ(BoxesOf(gt, 3)[1].box, (Box{10, 20, 0, 0}));
  EXPECT_EQ(gt.NumBoxes(), 4u);
}

TEST(CocoGroundTruth, IsCrowdMakesAnIgnoredCrowdRegion) {
  const ScratchDir dir;
  const GroundTruthSet gt = ReadCocoGroundTruth(dir.Write("gt.json", kGroundTruth));
  const Detection crowd = BoxesOf(gt, IndexOf(gt, "top")).at(0);  // iscrowd 1
  EXPECT_TRUE(crowd.ignore);
  EXPECT_TRUE(crowd.crowd);
  EXPECT_EQ(crowd.score, 1.0);
  const auto& scene = BoxesOf(gt, IndexOf(gt, "sceneA/img_000012_1620000000123"));
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_FALSE(scene[0].ignore);  // iscrowd 0
  EXPECT_FALSE(scene[0].crowd);
  EXPECT_FALSE(scene[1].ignore);  // no iscrowd
  EXPECT_FALSE(scene[1].crowd);
}

TEST(CocoGroundTruth, EveryAnnotationKeepsItsCategoryAsALabel) {
  const ScratchDir dir;
  const std::string path = dir.Write("gt.json", kGroundTruth);
  const GroundTruthSet gt = ReadCocoGroundTruth(path);
  EXPECT_EQ(gt.NumBoxes(), 4u);
  ASSERT_EQ(gt.class_names, (std::vector<std::string>{"car", "person", "truck"}));
  ASSERT_EQ(gt.coco_categories.size(), 3u);
  const auto& scene = BoxesOf(gt, IndexOf(gt, "sceneA/img_000012_1620000000123"));
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(gt.class_names[scene[0].label], "car");
  EXPECT_EQ(gt.class_names[scene[1].label], "truck");
  EXPECT_EQ(gt.class_names[BoxesOf(gt, IndexOf(gt, "top")).at(0).label], "person");
  EXPECT_EQ(scene[0].area, -1.0);  // no area member: w x h is used
}

TEST(CocoGroundTruth, AreaMemberAndUnknownCategory) {
  const ScratchDir dir;
  const std::string good = dir.Write("good.json", R"({"images": [{"id": 1}],
    "annotations": [{"id": 0, "image_id": 1, "category_id": 5, "bbox": [0, 0, 10, 10], "area": 42.5}]})");
  const GroundTruthSet gt = ReadCocoGroundTruth(good);
  ASSERT_EQ(gt.NumBoxes(), 1u);
  EXPECT_EQ(gt.BoxesOf(0)[0].area, 42.5);
  EXPECT_EQ(gt.BoxesOf(0)[0].RangeArea(), 42.5);
  EXPECT_EQ(gt.class_names, (std::vector<std::string>{"5"}));  // no categories: the id as text
  ASSERT_EQ(gt.notes.size(), 1u);                               // annotation id 0
  EXPECT_THAT(gt.notes[0], ::testing::HasSubstr("id 0"));
  const std::string bad = dir.Write("bad.json", R"({"images": [{"id": 1}],
    "annotations": [{"image_id": 1, "category_id": 5, "bbox": [0, 0, 1, 1]}],
    "categories": [{"id": 1, "name": "car"}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(bad); }, bad, "annotations[0].category_id", "not listed");
}

// Categories that share a name stay apart, one class per id as pycocotools
// scores them (per catId), named with their ids; predictions named through
// the ground truth's ids land on each; any other source is refused.
TEST(CocoGroundTruth, CategoriesThatShareANameAreKeptApartById) {
  const ScratchDir dir;
  const std::string path = dir.Write("gt.json", R"({"images": [{"id": 1}],
    "annotations": [{"id": 1, "image_id": 1, "category_id": 3, "bbox": [0, 0, 10, 10]},
                    {"id": 2, "image_id": 1, "category_id": 7, "bbox": [50, 50, 10, 10]}],
    "categories": [{"id": 3, "name": "car"}, {"id": 5, "name": "bus"}, {"id": 7, "name": "car"}]})");
  const GroundTruthSet gt = ReadCocoGroundTruth(path);
  ASSERT_EQ(gt.class_names, (std::vector<std::string>{"car (id 3)", "bus", "car (id 7)"}));
  EXPECT_EQ(gt.class_names[gt.BoxesOf(0)[0].label], "car (id 3)");
  EXPECT_EQ(gt.class_names[gt.BoxesOf(0)[1].label], "car (id 7)");
  EXPECT_EQ(gt.coco_categories[2].second, "car");  // as the file has it
  const CategoryNames by_gt = PredCategoriesFromSpec("gt", gt);
  EXPECT_EQ(by_gt.NameOf(7), "car (id 7)");
  const std::string pred = dir.Write("pred.json", R"([{"image_id": 1, "category_id": 7, "bbox": [50, 50, 10, 10], "score": 0.9}])");
  ResultsReadOptions options;
  options.categories = &by_gt;
  const PredictionSet preds = ReadCocoResults(pred, gt, options);
  EXPECT_EQ(preds.class_names.at(preds.BoxesOf(0)[0].label), "car (id 7)");
  try {
    PredCategoriesFromSpec("coco", gt);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("categories 3 and 7 share the name \"car\""));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--pred-categories gt"));
  }
  // A name that would repeat a told-apart one: refused where it is read.
  const std::string clash = dir.Write("clash.json", R"j({"images": [{"id": 1}], "annotations": [],
    "categories": [{"id": 3, "name": "car"}, {"id": 7, "name": "car"}, {"id": 8, "name": "car (id 3)"}]})j");
  ExpectCocoError([&] { ReadCocoGroundTruth(clash); }, clash, "categories[2].name",
                  "categories 3 and 8 would both be the class \"car (id 3)\"");
}

// Results against the ground truth above.
class CocoResults : public ::testing::Test {
 protected:
  void SetUp() override { gt_ = ReadCocoGroundTruth(dir_.Write("gt.json", kGroundTruth)); }
  std::string Write(const std::string& content) { return dir_.Write("pred.json", content); }

  ScratchDir dir_;
  GroundTruthSet gt_;
};

TEST_F(CocoResults, IntegerIdsNameCocoImageIds) {
  const PredictionSet p = ReadCocoResults(Write(R"([
    {"image_id": 30, "category_id": 1, "bbox": [1, 2, 3, 4], "score": 0.9},
    {"image_id": 7, "bbox": [0, 0, 1, 1], "score": 0.25},
    {"image_id": 30, "bbox": [4, 3, 2, 1], "score": 0.5}
  ])"), gt_);
  EXPECT_EQ(p.num_read, 3u);
  EXPECT_EQ(p.num_dropped_unknown, 0u);
  EXPECT_EQ(p.NumBoxes(), 3u);
  ASSERT_EQ(p.NumImages(), gt_.images().size());
  const size_t i30 = IdIndex(gt_, 30), i7 = IdIndex(gt_, 7);
  ASSERT_EQ(BoxesOf(p, i30).size(), 2u);
  EXPECT_EQ(BoxesOf(p, i30)[0], (Detection{Box{1, 2, 3, 4}, 0.9}));
  EXPECT_EQ(BoxesOf(p, i30)[1], (Detection{Box{4, 3, 2, 1}, 0.5}));
  EXPECT_EQ(FileOrder(p, i30), (std::vector<uint32_t>{0, 2}));
  ASSERT_EQ(BoxesOf(p, i7).size(), 1u);
  EXPECT_EQ(BoxesOf(p, i7)[0], (Detection{Box{0, 0, 1, 1}, 0.25}));
  EXPECT_EQ(FileOrder(p, i7), (std::vector<uint32_t>{1}));
}

TEST_F(CocoResults, StringIdsNameKeysWithOrWithoutExtension) {
  const PredictionSet p = ReadCocoResults(Write(R"([
    {"image_id": "sceneA/img_000012_1620000000123", "bbox": [1, 1, 1, 1], "score": 0.1},
    {"image_id": "sceneA/img_000012_1620000000123.jpg", "bbox": [2, 2, 2, 2], "score": 0.2},
    {"image_id": "top.png", "bbox": [3, 3, 3, 3], "score": 0.3},
    {"image_id": "top", "bbox": [4, 4, 4, 4], "score": 0.4},
    {"image_id": "7", "bbox": [5, 5, 5, 5], "score": 0.5}
  ])"), gt_);
  EXPECT_EQ(p.num_read, 5u);
  const auto& scene = BoxesOf(p, IdIndex(gt_, 30));
  ASSERT_EQ(scene.size(), 2u);
  EXPECT_EQ(scene[0].box, (Box{1, 1, 1, 1}));
  EXPECT_EQ(scene[1].box, (Box{2, 2, 2, 2}));
  const auto& top = BoxesOf(p, IdIndex(gt_, 10));
  ASSERT_EQ(top.size(), 2u);
  EXPECT_EQ(top[0].score, 0.3);
  EXPECT_EQ(top[1].score, 0.4);
  // The image without file_name is keyed by its id's text.
  ASSERT_EQ(BoxesOf(p, IdIndex(gt_, 7)).size(), 1u);
  EXPECT_EQ(BoxesOf(p, IdIndex(gt_, 7))[0].score, 0.5);
}

TEST_F(CocoResults, StringKeysResolveAgainstVocStyleGroundTruth) {
  // Keys from a directory tree, built by hand as the VOC reader would.
  GroundTruthSet gt;
  gt.source = GroundTruthSource::kVoc;
  gt.Assign({ImageInfo{"sceneA/img_000012_1620000000123", "sceneA", std::nullopt},
             ImageInfo{"sceneB_handheld/img_000003_1620000000456", "sceneB_handheld",
                       std::nullopt}},
            std::vector<std::vector<Detection>>(2));
  const PredictionSet p = ReadCocoResults(Write(R"([
    {"image_id": "sceneB_handheld/img_000003_1620000000456", "bbox": [0, 0, 1, 1], "score": 1},
    {"image_id": "sceneA/img_000012_1620000000123.png", "bbox": [0, 0, 2, 2], "score": 1}
  ])"), gt);
  ASSERT_EQ(p.NumImages(), 2u);
  ASSERT_EQ(BoxesOf(p, 0).size(), 1u);
  EXPECT_EQ(BoxesOf(p, 0)[0].box, (Box{0, 0, 2, 2}));
  EXPECT_EQ(FileOrder(p, 0), (std::vector<uint32_t>{1}));
  ASSERT_EQ(BoxesOf(p, 1).size(), 1u);
  EXPECT_EQ(BoxesOf(p, 1)[0].box, (Box{0, 0, 1, 1}));
  // An integer id cannot name an image of a source without ids.
  ExpectCocoError([&] { ReadCocoResults(Write(R"([{"image_id": 1, "bbox": [0, 0, 1, 1],
                                                    "score": 1}])"), gt); },
                   (dir_.path() / "pred.json").string(), "[0].image_id", "image id 1");
}

TEST_F(CocoResults, DropUnknownImagesCountsWhatItDrops) {
  const std::string path = Write(R"([
    {"image_id": 10, "bbox": [0, 0, 1, 1], "score": 0.9},
    {"image_id": 99, "bbox": [0, 0, 1, 1], "score": 0.8},
    {"image_id": "nowhere/img_1", "bbox": [0, 0, 1, 1], "score": 0.7},
    {"image_id": 10, "bbox": [1, 1, 1, 1], "score": 0.6}
  ])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1].image_id",
                   "image id 99 is not in the ground truth");
  const PredictionSet p = ReadCocoResults(path, gt_, ResultsReadOptions{true});
  EXPECT_EQ(p.num_read, 4u);
  EXPECT_EQ(p.num_dropped_unknown, 2u);
  EXPECT_EQ(p.NumBoxes(), 2u);
  // The kept predictions keep their positions in the file.
  EXPECT_EQ(FileOrder(p, IdIndex(gt_, 10)), (std::vector<uint32_t>{0, 3}));
}

TEST_F(CocoResults, EmptyArrayReadsNothing) {
  const PredictionSet p = ReadCocoResults(Write("[]"), gt_);
  EXPECT_EQ(p.num_read, 0u);
  EXPECT_EQ(p.NumBoxes(), 0u);
  EXPECT_EQ(p.NumImages(), gt_.images().size());
}

// ---- Bad input: every error names file, position and expectation. ----

TEST_F(CocoResults, MalformedJsonGivesLineAndColumn) {
  // A missing comma between "bbox" and "score" on the third line.
  const std::string path = Write(
      "[\n"
      "  {\"image_id\": 10, \"bbox\": [0, 0, 1, 1], \"score\": 0.5},\n"
      "  {\"image_id\": 10, \"bbox\": [0, 0, 1, 1] \"score\": 0.5}\n"
      "]\n");
  try {
    ReadCocoResults(path, gt_);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(e.where(), HasSubstr("line 3"));
    EXPECT_THAT(e.where(), HasSubstr("column"));
    EXPECT_THAT(std::string(e.what()), HasSubstr(path));
    EXPECT_THAT(std::string(e.what()), HasSubstr("JSON"));
  }
}

TEST_F(CocoResults, NanLiteralIsRejected) {
  const std::string path =
      Write("[{\"image_id\": 10, \"bbox\": [0, 0, 1, 1],\n \"score\": NaN}]");
  try {
    ReadCocoResults(path, gt_);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    // NaN is not JSON: a syntax error, located by line and column. "NaN"
    // starts at column 11 of line 2 (" \"score\": " is 10 characters).
    EXPECT_EQ(e.where(), "line 2, column 11");
    EXPECT_THAT(std::string(e.what()), HasSubstr(path));
    EXPECT_THAT(std::string(e.what()), HasSubstr("NaN"));
  }
}

TEST_F(CocoResults, MissingRequiredFields) {
  const std::string ok = R"({"image_id": 10, "bbox": [0, 0, 1, 1], "score": 0.5})";
  std::string path = Write("[" + ok + R"(, {"bbox": [0, 0, 1, 1], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1]",
                   "missing required field \"image_id\"");
  path = Write("[" + ok + R"(, {"image_id": 10, "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1]",
                   "missing required field \"bbox\"");
  path = Write("[" + ok + R"(, {"image_id": 10, "bbox": [0, 0, 1, 1]}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1]",
                   "missing required field \"score\"");
}

TEST_F(CocoResults, WrongTypes) {
  std::string path = Write(R"([{"image_id": 10, "bbox": [0, 0, 1, 1], "score": "0.5"}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[0].score",
                   "expected a number, found a string");
  path = Write(R"([{"image_id": 10, "bbox": [0, 0, "1", 1], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[0].bbox[2]",
                   "expected a number, found a string");
  path = Write(R"([{"image_id": null, "bbox": [0, 0, 1, 1], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[0].image_id",
                   "expected an integer id or a string key");
  path = Write(R"([{"image_id": 10, "bbox": [0, 0, 1, 1], "score": 0.5}, 3])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1]", "expected an object");
}

TEST_F(CocoResults, BadBoxes) {
  const std::string ok = R"({"image_id": 10, "bbox": [0, 0, 1, 1], "score": 0.5})";
  std::string path = Write("[" + ok + R"(, {"image_id": 10, "bbox": [0, 0, 1], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1].bbox",
                   "(4 numbers), found 3 element");
  path = Write("[" + ok + R"(, {"image_id": 10, "bbox": [0, 0, -1, 1], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1].bbox[2]",
                   "expected a width >= 0");
  path = Write("[" + ok + R"(, {"image_id": 10, "bbox": [0, 0, 1, -0.5], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[1].bbox[3]",
                   "expected a height >= 0");
  path = Write(R"([{"image_id": 10, "bbox": {"x": 0}, "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[0].bbox",
                   "expected an array, found an object");
}

TEST_F(CocoResults, UnknownImagesFailWithoutTheDropOption) {
  std::string path = Write(R"([{"image_id": 11, "bbox": [0, 0, 1, 1], "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[0].image_id",
                   "image id 11 is not in the ground truth");
  path = Write(R"([{"image_id": "sceneB/img_000013_1620000000123", "bbox": [0, 0, 1, 1],
                    "score": 0.5}])");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "[0].image_id",
                   "image key \"sceneB/img_000013_1620000000123\" is not in the ground truth");
}

TEST_F(CocoResults, RootMustBeAnArray) {
  const std::string path = Write(R"({"image_id": 10, "bbox": [0, 0, 1, 1], "score": 0.5})");
  ExpectCocoError([&] { ReadCocoResults(path, gt_); }, path, "$", "expected an array");
}

TEST(CocoGroundTruthErrors, RootMustBeAnObject) {
  const ScratchDir dir;
  const std::string path = dir.Write("gt.json", R"([{"id": 1}])");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "$", "expected an object");
}

TEST(CocoGroundTruthErrors, DuplicatedImageId) {
  const ScratchDir dir;
  const std::string path = dir.Write(
      "gt.json", R"({"images": [{"id": 1, "file_name": "a.jpg"}, {"id": 1, "file_name": "b.jpg"}],
                     "annotations": []})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "images[1].id",
                   "duplicated image id 1");
}

TEST(CocoGroundTruthErrors, AnnotationNamingAnUnknownImage) {
  const ScratchDir dir;
  const std::string path = dir.Write(
      "gt.json", R"({"images": [{"id": 1}],
                     "annotations": [{"image_id": 2, "bbox": [0, 0, 1, 1]}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "annotations[0].image_id",
                   "image id 2 is not listed in \"images\"");
}

TEST(CocoGroundTruthErrors, MissingAndMistypedFields) {
  const ScratchDir dir;
  std::string path = dir.Write("gt.json", R"({"annotations": []})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "$",
                   "missing required field \"images\"");
  path = dir.Write("gt.json", R"({"images": [{"id": 1}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "$",
                   "missing required field \"annotations\"");
  path = dir.Write("gt.json", R"({"images": [{"id": 1}], "annotations": [{"bbox": [0, 0, 1, 1]}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "annotations[0]",
                   "missing required field \"image_id\"");
  path = dir.Write("gt.json", R"({"images": [{"id": 1}], "annotations": [{"image_id": 1}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "annotations[0]",
                   "missing required field \"bbox\"");
  path = dir.Write("gt.json", R"({"images": [{"id": "1"}], "annotations": []})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "images[0].id",
                   "expected an integer, found a string");
  path = dir.Write("gt.json", R"({"images": [{"id": 1}],
      "annotations": [{"image_id": 1, "bbox": [0, 0, 1, 1], "iscrowd": 2}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "annotations[0].iscrowd",
                   "expected 0 or 1");
  path = dir.Write("gt.json", R"({"images": [{"id": 1}],
      "annotations": [{"image_id": 1, "bbox": [0, 0, -2, 1]}]})");
  ExpectCocoError([&] { ReadCocoGroundTruth(path); }, path, "annotations[0].bbox[2]",
                   "expected a width >= 0");
}

TEST(CocoGroundTruthErrors, MissingFile) {
  const ScratchDir dir;
  const std::string path = (dir.path() / "absent.json").string();
  try {
    ReadCocoGroundTruth(path);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(std::string(e.what()), HasSubstr(path));
  }
}

}  // namespace
}  // namespace avdet
