// CocoResultsJson / WriteCocoResultsFile: the member order real tools
// write, doubles that read back exactly, and a round trip through the reader.
#include "avdet/io/coco_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/core/error.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/json_text.h"
#include "test_util.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;
using testing::ScratchDir;

TEST(CocoWriter, EmptyListIsAnEmptyArray) { EXPECT_EQ(CocoResultsJson({}), "[]\n"); }

TEST(CocoWriter, MembersInDetectron2Order) {
  const std::string json = CocoResultsJson({{"street01/img_3", 3, Box{1.5, 2, 30, 40}, 0.875}});
  EXPECT_EQ(json, "[{\"image_id\":\"street01/img_3\",\"category_id\":3,\"bbox\":[1.5,2.0,30.0,40.0],\"score\":0.875}]\n");
}

// A name that is not UTF-8 (a Latin-1 frame name that slipped past every
// reader) is written as U+FFFD, not a type_error after the run's work.
TEST(CocoWriter, BytesThatAreNotUtf8AreReplacedNotThrown) {
  const std::string json = CocoResultsJson({{"caf\xe9/img_3", 3, Box{1, 2, 3, 4}, 0.5}});
  EXPECT_THAT(json, HasSubstr("\"image_id\":\"caf\xef\xbf\xbd/img_3\""));
  EXPECT_TRUE(IsUtf8(json));
  EXPECT_TRUE(IsUtf8("plain, \xc3\xa9t\xc3\xa9, \xe2\x82\xac, \xf0\x9f\x9a\x97"));
  for (const char* bad : {"\xe9", "\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xe2\x82"}) {
    EXPECT_FALSE(IsUtf8(bad)) << PrintableText(bad);
  }
}

TEST(CocoWriter, NonFiniteValuesAreRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  try {
    CocoResultsJson({{"a", 1, Box{0, 0, 1, 1}, 0.5}, {"b", 1, Box{0, 0, 1, 1}, nan}});
    FAIL() << "a NaN score was written";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("detection 1 of image b"));
  }
  EXPECT_THROW(CocoResultsJson({{"a", 1, Box{0, 0, std::numeric_limits<double>::infinity(), 1}, 0.5}}),
               std::invalid_argument);
}

TEST(CocoWriter, RoundTripsThroughTheReaderBitForBit) {
  GroundTruthSet gt;
  std::vector<ImageInfo> images(2);
  images[0].key = "s/img_0";
  images[1].key = "s/img_1";
  gt.Assign(images, std::vector<std::vector<Detection>>(2));
  // Values whose shortest decimal form has 17 digits.
  const std::vector<CocoResult> written = {{"s/img_1", 1, Box{0.1 + 0.2, 1.0 / 3.0, 10, 20}, 2.0 / 3.0},
                                           {"s/img_0", 1, Box{5, 6, 7, 8}, std::nextafter(0.5, 1.0)},
                                           {"s/img_1", 1, Box{1e-7, 123456.789, 0.5, 0.25}, 0.1}};
  const ScratchDir dir;
  const std::string path = (dir.path() / "results.json").string();
  WriteCocoResultsFile(path, written);
  const PredictionSet read = ReadCocoResults(path, gt);
  ASSERT_EQ(read.num_read, 3u);
  ASSERT_EQ(read.BoxesOf(0).size(), 1u);
  ASSERT_EQ(read.BoxesOf(1).size(), 2u);
  auto expect_same = [](const Detection& d, const CocoResult& r) {
    EXPECT_EQ(d.box.x, r.bbox.x);
    EXPECT_EQ(d.box.y, r.bbox.y);
    EXPECT_EQ(d.box.w, r.bbox.w);
    EXPECT_EQ(d.box.h, r.bbox.h);
    EXPECT_EQ(d.score, r.score);
  };
  expect_same(read.BoxesOf(0)[0], written[1]);
  expect_same(read.BoxesOf(1)[0], written[0]);
  expect_same(read.BoxesOf(1)[1], written[2]);
  EXPECT_EQ(read.FileOrderOf(1)[0], 0u);
  EXPECT_EQ(read.FileOrderOf(1)[1], 2u);
}

}  // namespace
}  // namespace avdet
