// avdet baseline and avdet tune through the real program.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::RunAvdet;

TEST(BaselineCommand, WritesResultsThatScoreAndTuneSearchesAGrid) {
  testing::ScratchDir out;
  std::string text;
  const std::string pred = (out.path() / "fd.json").string();
  ASSERT_EQ(RunAvdet("baseline framediff --dataset '" + testing::SharedSyntheticDataset() + "' --out '" + pred + "' --threads 2", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("framediff:"));
  ASSERT_EQ(RunAvdet("score --gt '" + testing::SharedSyntheticDataset() + "/test' --pred '" + pred + "'", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("AP@0.1"));
  ASSERT_EQ(RunAvdet("tune framediff --dataset '" + testing::SharedSyntheticDataset() + "' --param threshold=15:25:10 --param close=17:25:8", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("4 points"));
  EXPECT_THAT(text, HasSubstr("best: --set threshold="));
}

// Real footage: tuned on the first half of the scored frames, reported on
// the second, the chosen point written as a preset that `baseline
// --preset` applies as the same --set values would.
TEST(TuneCommand, ReportsOnHeldOutFramesAndWritesAPreset) {
  testing::ScratchDir out;
  const std::string data = testing::DataPath("realdata/cdnet_highway_300");
  const std::string preset = (out.path() / "preset.json").string();
  std::string text;
  ASSERT_EQ(RunAvdet("tune framediff --frames '" + data + "/frames' --fps 30 --gt '" + data +
                         "/gt_coco.json' --param close=9:25:16 --preset-out '" + preset + "'",
                     &text),
            0)
      << text;
  EXPECT_THAT(text, HasSubstr("on the first half of the scored images (115 images"));
  EXPECT_THAT(text, HasSubstr("held out, the second half of the scored images (115 images): AP@0.1 "));
  const auto p = nlohmann::json::parse(testing::ReadFileBytes(preset));
  EXPECT_EQ(p["baseline"], "framediff");
  const double close = p["parameters"]["close"].get<double>();
  EXPECT_TRUE(close == 9 || close == 25);
  EXPECT_EQ(p["tuned"]["report_images"].get<double>(), 115);
  const std::string a = (out.path() / "a.json").string(), b = (out.path() / "b.json").string();
  ASSERT_EQ(RunAvdet("baseline framediff --frames '" + data + "/frames' --fps 30 --preset '" + preset + "' --out '" + a + "'", &text), 0) << text;
  ASSERT_EQ(RunAvdet("baseline framediff --frames '" + data + "/frames' --fps 30 --set close=" +
                         std::to_string(static_cast<int>(close)) + " --out '" + b + "'",
                     &text),
            0)
      << text;
  EXPECT_EQ(testing::ReadFileBytes(a), testing::ReadFileBytes(b));
  // A preset of another baseline, or with a value the baseline refuses.
  EXPECT_NE(RunAvdet("baseline flow --frames '" + data + "/frames' --preset '" + preset + "' --out '" + a + ".2'", &text), 0);
  EXPECT_THAT(text, HasSubstr("the preset is for framediff, not flow"));
  const std::string bad = out.Write("bad.json", R"({"avdet_preset": 1, "baseline": "framediff", "parameters": {"blur": 4}})");
  EXPECT_NE(RunAvdet("baseline framediff --frames '" + data + "/frames' --preset '" + bad + "' --out '" + a + ".3'", &text), 0);
  EXPECT_THAT(text, HasSubstr("bad.json: framediff blur"));
  EXPECT_FALSE(fs::exists(a + ".2") || fs::exists(a + ".3"));
}

TEST(BaselineCommand, BadInputFailsWithoutAnOutputFile) {
  testing::ScratchDir dir;
  const std::string pred = (dir.path() / "out.json").string();
  std::string text;
  dir.Write("frames/img_1.png", "not an image");
  dir.Write("frames/img_2.png", "not an image");
  EXPECT_NE(RunAvdet("baseline framediff --frames '" + (dir.path() / "frames").string() + "' --out '" + pred + "'", &text), 0);
  EXPECT_THAT(text, HasSubstr("img_1.png"));
  EXPECT_FALSE(fs::exists(pred));
  EXPECT_NE(RunAvdet("baseline flow --flow-backend flo --flo-dir '" + dir.path().string() + "' --dataset '" + testing::SharedSyntheticDataset() +
                      "' --out '" + pred + "'",
                  &text),
            0);
  EXPECT_THAT(text, HasSubstr(".flo"));
  EXPECT_FALSE(fs::exists(pred));
  EXPECT_NE(RunAvdet("baseline framediff --dataset '" + testing::SharedSyntheticDataset() + "' --set nonsense=3 --out '" + pred + "'", &text), 0);
  EXPECT_THAT(text, HasSubstr("no parameter \"nonsense\""));
  EXPECT_NE(RunAvdet("baseline detector --dataset '" + testing::SharedSyntheticDataset() + "' --out '" + pred + "'", &text), 0);
  EXPECT_THAT(text, HasSubstr("--model"));
}

}  // namespace
}  // namespace avdet
