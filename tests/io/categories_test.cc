// The names of prediction category ids: COCO's 1..90 and 0..79 tables, a
// categories file, the ground truth's own categories, and the defaults.
#include "avdet/io/categories.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "avdet/core/error.h"
#include "avdet/io/coco_reader.h"
#include "test_util.h"

namespace avdet {
namespace {

TEST(Categories, CocoDetectionIds) {
  const CategoryNames& coco = CocoDetectionCategories();
  EXPECT_EQ(coco.categories.size(), 80u);
  EXPECT_EQ(coco.NameOf(1), "person");
  EXPECT_EQ(coco.NameOf(3), "car");
  EXPECT_EQ(coco.NameOf(4), "motorcycle");
  EXPECT_EQ(coco.NameOf(6), "bus");
  EXPECT_EQ(coco.NameOf(8), "truck");
  EXPECT_EQ(coco.NameOf(90), "toothbrush");
  EXPECT_FALSE(coco.NameOf(12).has_value());  // one of COCO's unused ids
  EXPECT_FALSE(coco.NameOf(0).has_value());
}

TEST(Categories, Coco80IsContiguous) {
  const CategoryNames& coco80 = Coco80Categories();
  EXPECT_EQ(coco80.NameOf(0), "person");
  EXPECT_EQ(coco80.NameOf(2), "car");
  EXPECT_EQ(coco80.NameOf(5), "bus");
  EXPECT_EQ(coco80.NameOf(7), "truck");
  EXPECT_EQ(coco80.NameOf(79), "toothbrush");
  EXPECT_FALSE(coco80.NameOf(80).has_value());
}

TEST(Categories, FileAsListOrCocoObject) {
  const testing::ScratchDir dir;
  const CategoryNames list = ReadCategoriesFile(dir.Write("a.json", R"([{"id": 7, "name": "car"}])"));
  EXPECT_EQ(list.NameOf(7), "car");
  const CategoryNames object =
      ReadCategoriesFile(dir.Write("b.json", R"({"categories": [{"id": 1, "name": "bus"}], "images": []})"));
  EXPECT_EQ(object.NameOf(1), "bus");
  EXPECT_THROW(ReadCategoriesFile(dir.Write("c.json", R"([{"id": 1}])")), InputError);
  EXPECT_THROW(ReadCategoriesFile(dir.Write("d.json", R"([{"id": 1, "name": "a"}, {"id": 1, "name": "b"}])")),
               InputError);
}

TEST(Categories, DefaultsFollowTheGroundTruth) {
  const testing::ScratchDir dir;
  const GroundTruthSet coco = ReadCocoGroundTruth(dir.Write(
      "gt.json", R"({"images": [], "annotations": [], "categories": [{"id": 1, "name": "vehicle"}]})"));
  EXPECT_EQ(PredCategoriesFromSpec("", coco).spec, "gt");
  EXPECT_EQ(PredCategoriesFromSpec("", coco).NameOf(1), "vehicle");
  GroundTruthSet voc;
  voc.source = GroundTruthSource::kVoc;
  EXPECT_EQ(PredCategoriesFromSpec("", voc).spec, "coco");
  EXPECT_EQ(PredCategoriesFromSpec("coco80", voc).spec, "coco80");
  EXPECT_THROW(PredCategoriesFromSpec("gt", voc), InputError);  // VOC has no category ids
}

GroundTruthSet YoloGroundTruth(std::vector<std::string> names) {
  GroundTruthSet gt;
  gt.source = GroundTruthSource::kYolo;
  gt.path = "labels/test";
  gt.class_names = std::move(names);
  return gt;
}

TEST(Categories, ClassIndexSources) {
  const GroundTruthSet yolo = YoloGroundTruth({"car", "bus", "truck"});
  const CategoryNames ultralytics = PredCategoriesFromSpec("ultralytics", yolo);
  EXPECT_EQ(ultralytics.NameOf(1), "car");
  EXPECT_EQ(ultralytics.NameOf(3), "truck");
  EXPECT_FALSE(ultralytics.NameOf(0).has_value());
  EXPECT_FALSE(ultralytics.NameOf(4).has_value());
  const CategoryNames yolov5 = PredCategoriesFromSpec("yolov5", yolo);
  EXPECT_EQ(yolov5.NameOf(0), "car");
  EXPECT_EQ(yolov5.NameOf(2), "truck");
  EXPECT_FALSE(yolov5.NameOf(3).has_value());
  // The defaults against YOLO labels: a results file as current Ultralytics
  // writes it, prediction files by their 0-based class column.
  EXPECT_EQ(PredCategoriesFromSpec("", yolo).spec, "ultralytics");
  EXPECT_EQ(PredCategoriesFromSpec("", yolo, PredictionFileKind::kYoloFiles).spec, "yolov5");
  GroundTruthSet voc;
  voc.source = GroundTruthSource::kVoc;
  EXPECT_EQ(PredCategoriesFromSpec("", voc, PredictionFileKind::kYoloFiles).spec, "coco80");
  // Names from a file, for ground truth without YOLO names.
  const testing::ScratchDir dir;
  const std::string names = dir.Write("classes.txt", "car\nbus\n");
  const CategoryNames from_file = PredCategoriesFromSpec("ultralytics:" + names, voc);
  EXPECT_EQ(from_file.NameOf(2), "bus");
  EXPECT_EQ(from_file.spec, "ultralytics:" + names);
  EXPECT_EQ(PredCategoriesFromSpec("yolov5:" + names, voc).NameOf(0), "car");
  try {
    PredCategoriesFromSpec("ultralytics", voc);
    ADD_FAILURE() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("ultralytics:FILE"));
  }
}

TEST(Categories, FitHintNamesTheSourcesThatKnowEveryId) {
  const GroundTruthSet yolo = YoloGroundTruth(std::vector<std::string>(80, "x"));
  const CategoryNames taken = PredCategoriesFromSpec("ultralytics", yolo);
  const std::vector<CategoryNames> candidates = CandidateCategories(yolo, taken);
  // The taken source is never a candidate.
  for (const CategoryNames& c : candidates) EXPECT_NE(c.spec, "ultralytics");
  // 0 is no 1-based index, 12 no COCO id: the 0-based sources fit.
  EXPECT_EQ(CategoryFitHint({0, 12, 75}, candidates),
            "the file's 3 category ids (0..75) fit: yolov5, coco80 (pass --pred-categories yolov5, or another of them); not coco: 0 is "
            "no COCO detection id");
  // Several, and the reasons of the others.
  EXPECT_EQ(CategoryFitHint({1, 3, 8}, candidates),
            "the file's 3 category ids (1..8) fit: yolov5, coco, coco80 (pass --pred-categories yolov5, or another of them)");
  // Exactly one.
  EXPECT_EQ(CategoryFitHint({0, 79, 79}, CandidateCategories(yolo, PredCategoriesFromSpec("yolov5", yolo))),
            "the file's 2 category ids (0..79) fit: coco80 (pass --pred-categories coco80); not ultralytics: 0 is no "
            "1-based class index, not coco: 0 is no COCO detection id");
  // None.
  const std::string none = CategoryFitHint({-1, 5}, candidates);
  EXPECT_THAT(none, ::testing::HasSubstr("fit none of the known sources"));
  EXPECT_THAT(none, ::testing::HasSubstr("not yolov5: -1 is no 0-based class index"));
  EXPECT_THAT(none, ::testing::HasSubstr("not coco80: -1 is outside 0..79"));
  const std::string past = CategoryFitHint({200}, candidates);
  EXPECT_THAT(past, ::testing::HasSubstr("not yolov5: 200 is past the last of its 80 names (id 79)"));
}

}  // namespace
}  // namespace avdet
