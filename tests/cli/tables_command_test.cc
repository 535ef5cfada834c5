// avdet reproduce and avdet tables through the real program.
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

TEST(ReproduceCommand, WritesTheWholeMainJobIntoOneFolder) {
  testing::ScratchDir dir;
  const std::string out = (dir.path() / "r").string();
  std::string text;
  ASSERT_EQ(RunAvdet("reproduce --out '" + out + "' --resamples 100", &text), 0) << text;
  for (const char* f : {"index.md", "table1/table.md", "table1/table.tex", "table1/table.json", "table1/pr_full_iou0.1.png",
                        "heuristic/heuristic.json", "snr/snr_curve.png", "snr/snr_curve.tex", "predictions/framediff.json",
                        "predictions/bgsub.json", "predictions/bgsub+camera-motion.json",
                        "dataset/contact_sheet.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  EXPECT_THAT(text, HasSubstr("Frame Differencing"));
  EXPECT_THAT(text, HasSubstr("not provided"));
  EXPECT_THAT(text, HasSubstr("volume heuristic precision"));
  std::ifstream in(fs::path(out) / "table1" / "table.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["rows"].size(), 12u);  // 5 baselines, background subtraction with and without camera motion, 5 AV-Det rows
  EXPECT_EQ(j["rows"][0]["splits"]["full"]["AP@0.1"]["published"].get<double>(), 0.3921);
}

TEST(TablesCommand, BadManifestFailsWithItsName) {
  testing::ScratchDir dir;
  std::string text;
  const std::string m = dir.Write("m.json", R"({"ground_truth": "nowhere.json", "rows": [{"name": "x", "predictions": "p.json"}]})");
  EXPECT_NE(RunAvdet("tables --manifest '" + m + "' --out '" + dir.path().string() + "/t'", &text), 0);
  EXPECT_THAT(text, HasSubstr("nowhere.json"));
}

}  // namespace
}  // namespace avdet
