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

}  // namespace
}  // namespace avdet
