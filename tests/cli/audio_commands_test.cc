// avdet heuristic, noise and snr-sweep through the real program.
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

TEST(HeuristicCommand, LabelsADatasetAndWritesItsOutputs) {
  testing::ScratchDir out;
  std::string text;
  ASSERT_EQ(RunAvdet("heuristic --dataset '" + testing::SharedSyntheticDataset() + "/train' --out '" + out.path().string() + "'", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("street01"));
  EXPECT_THAT(text, HasSubstr("all"));
  for (const char* f : {"heuristic.json", "street01.heuristic.csv", "street01.volume.png", "street02_handheld.volume.svg"}) {
    EXPECT_TRUE(fs::exists(out.path() / f)) << f;
  }
  std::ifstream in(out.path() / "heuristic.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["recordings"].size(), 2u);
  // 150 images: floor(0.15 * 150) = 22 Positive and 22 Negative per recording.
  EXPECT_EQ(j["recordings"][0]["num_positive"], 22);
  EXPECT_EQ(j["recordings"][0]["num_negative"], 22);
  EXPECT_EQ(j["recordings"][0]["per_image"].size(), 150u);
  EXPECT_FALSE(j["overall"]["overall"].is_null());
}

TEST(HeuristicCommand, BadInputFailsWithTheFileNamed) {
  testing::ScratchDir dir;
  const std::string frames = testing::SharedSyntheticDataset() + "/train/street01/eval/cam0_rectified";
  const std::string out = " --out '" + dir.path().string() + "/o'";
  const std::string not_audio = dir.Write("x.wav", "RIFF nonsense");
  std::string text;
  EXPECT_NE(RunAvdet("heuristic --audio '" + not_audio + "' --frames '" + frames + "'" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("x.wav"));
  const std::string wav = testing::SharedSyntheticDataset() + "/train/street01.wav";
  EXPECT_NE(RunAvdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --channels 9" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("channel 9 is out of range"));
  EXPECT_NE(RunAvdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --window 100" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("shorter than"));
  EXPECT_NE(RunAvdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --offset 500" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("outside the recording"));
  const std::string labels = dir.Write("labels.txt", "0 4\nfive six\n");
  EXPECT_NE(RunAvdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --labels '" + labels + "'" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("labels.txt: line 2"));
  testing::ScratchDir empty;
  EXPECT_NE(RunAvdet("heuristic --dataset '" + empty.path().string() + "'" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("no <scene>.wav"));
}

TEST(NoiseCommand, WritesANoisyCopyAndRefusesToOverwriteItsInput) {
  testing::ScratchDir dir;
  const std::string wav = testing::SharedSyntheticDataset() + "/train/street01.wav";
  const std::string noisy = (dir.path() / "noisy.wav").string();
  std::string text;
  ASSERT_EQ(RunAvdet("noise '" + wav + "' '" + noisy + "' --snr 20 --seed 4", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("20 dB"));
  EXPECT_TRUE(fs::exists(noisy));
  EXPECT_NE(RunAvdet("noise '" + noisy + "' '" + noisy + "' --snr 20", &text), 0);
  EXPECT_THAT(text, HasSubstr("is an input of this command"));
  EXPECT_NE(RunAvdet("noise '" + dir.Write("bad.wav", "no") + "' '" + noisy + "2' --snr 20", &text), 0);
  EXPECT_THAT(text, HasSubstr("bad.wav"));
  EXPECT_FALSE(fs::exists(noisy + "2"));
}

TEST(SnrSweepCommand, WritesTheCurveAndScoresPredictionsPerSnr) {
  testing::ScratchDir out;
  std::string text;
  // Predictions "trained at 40 dB": the ground truth itself, so AP@0.1 is
  // 1 up to pycocotools' epsilon.
  const std::string gt = testing::SharedSyntheticDataset() + "/test/coco_gt.json";
  std::ifstream in(gt);
  const auto coco = nlohmann::json::parse(in);
  nlohmann::json preds = nlohmann::json::array();
  for (const auto& a : coco["annotations"]) {
    preds.push_back({{"image_id", a["image_id"]}, {"category_id", 1}, {"bbox", a["bbox"]}, {"score", 0.9}});
  }
  const std::string pred_path = out.Write("pred40.json", preds.dump());
  ASSERT_EQ(RunAvdet("snr-sweep --dataset '" + testing::SharedSyntheticDataset() + "/train' --snr 0,40,none --seeds 2 --gt '" + gt +
                      "' --predictions 40='" + pred_path + "' --out '" + out.path().string() + "/sweep'",
                  &text),
            0)
      << text;
  for (const char* f : {"snr_sweep.csv", "snr_sweep.json", "snr_curve.png", "snr_curve.svg", "snr_curve.tex"}) {
    EXPECT_TRUE(fs::exists(out.path() / "sweep" / f)) << f;
  }
  std::ifstream j(out.path() / "sweep" / "snr_sweep.json");
  const auto doc = nlohmann::json::parse(j);
  ASSERT_EQ(doc["points"].size(), 3u);
  EXPECT_TRUE(doc["points"][0]["ap_at_0.1"].is_null());
  EXPECT_NEAR(doc["points"][1]["ap_at_0.1"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(doc["points"][0]["per_seed"].size(), 2u);
  EXPECT_EQ(doc["points"][2]["snr_db"], "none");
}

}  // namespace
}  // namespace avdet
