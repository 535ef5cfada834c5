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
