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

int Avdet(const std::string& args, std::string* out) {
  return testing::RunCommand(std::string("'") + AVDET_BINARY + "' " + args, out);
}

// One tiny synthetic dataset for all tests here.
const std::string& Dataset() { return testing::SharedSyntheticDataset(); }

TEST(BaselineCommand, WritesResultsThatScoreAndTuneSearchesAGrid) {
  testing::ScratchDir out;
  std::string text;
  const std::string pred = (out.path() / "fd.json").string();
  ASSERT_EQ(Avdet("baseline framediff --dataset '" + Dataset() + "' --out '" + pred + "' --threads 2", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("framediff:"));
  ASSERT_EQ(Avdet("score --gt '" + Dataset() + "/test' --pred '" + pred + "'", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("AP@0.1"));
  ASSERT_EQ(Avdet("tune framediff --dataset '" + Dataset() + "' --param threshold=15:25:10 --param close=17:25:8", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("4 points"));
  EXPECT_THAT(text, HasSubstr("best: --set threshold="));
}

TEST(BaselineCommand, BadInputFailsWithoutAnOutputFile) {
  testing::ScratchDir dir;
  const std::string pred = (dir.path() / "out.json").string();
  std::string text;
  dir.Write("frames/img_1.png", "not an image");
  dir.Write("frames/img_2.png", "not an image");
  EXPECT_NE(Avdet("baseline framediff --frames '" + (dir.path() / "frames").string() + "' --out '" + pred + "'", &text), 0);
  EXPECT_THAT(text, HasSubstr("img_1.png"));
  EXPECT_FALSE(fs::exists(pred));
  EXPECT_NE(Avdet("baseline flow --flow-backend flo --flo-dir '" + dir.path().string() + "' --dataset '" + Dataset() +
                      "' --out '" + pred + "'",
                  &text),
            0);
  EXPECT_THAT(text, HasSubstr(".flo"));
  EXPECT_FALSE(fs::exists(pred));
  EXPECT_NE(Avdet("baseline framediff --dataset '" + Dataset() + "' --set nonsense=3 --out '" + pred + "'", &text), 0);
  EXPECT_THAT(text, HasSubstr("no parameter \"nonsense\""));
  EXPECT_NE(Avdet("baseline detector --dataset '" + Dataset() + "' --out '" + pred + "'", &text), 0);
  EXPECT_THAT(text, HasSubstr("--model"));
}

}  // namespace
}  // namespace avdet
