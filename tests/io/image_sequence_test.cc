// Image names img_<number>_<timestamp> and the times of frames (io/image_sequence.h).
#include "avdet/io/image_sequence.h"

#include <gtest/gtest.h>

namespace avdet {
namespace {

TEST(ImageNames, ParseAndTimes) {
  const auto a = ParseFrameName("img_00012_1632732002400");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->number, 12);
  EXPECT_EQ(*a->timestamp, 1632732002400);
  EXPECT_FALSE(ParseFrameName("frame_0001"));
  EXPECT_FALSE(ParseFrameName("img_12_x"));
  EXPECT_FALSE(ParseFrameName("img_-3_4"));
  EXPECT_EQ(DetectTimestampUnit(1632732002), TimestampUnit::kSeconds);
  EXPECT_EQ(DetectTimestampUnit(1632732002400), TimestampUnit::kMilliseconds);
  EXPECT_EQ(DetectTimestampUnit(1632732002400000), TimestampUnit::kMicroseconds);
  EXPECT_EQ(DetectTimestampUnit(1632732002400000000), TimestampUnit::kNanoseconds);
  std::vector<Frame> frames = {{"", "img_0_1000", {0, 1000}}, {"", "img_1_1200", {1, 1200}}};
  FrameTimeOptions o;
  o.unit = TimestampUnit::kMilliseconds;
  EXPECT_EQ(FrameTimes(frames, o, "x"), (std::vector<double>{0.0, 0.2}));
  o.frame_rate = 5;
  o.offset_s = 1;
  EXPECT_EQ(FrameTimes(frames, o, "x"), (std::vector<double>{1.0, 1.2}));
}

TEST(ImageNames, FrameTimeOptionsAreChecked) {
  FrameTimeOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.frame_rate = -5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_FALSE(o.IsValid(nullptr));
  std::vector<Frame> frames = {{"", "img_0_1000", {0, 1000}}};
  EXPECT_THROW(FrameTimes(frames, o, "x"), std::invalid_argument);
  o.frame_rate = 5;
  o.offset_s = 1e300;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace avdet
