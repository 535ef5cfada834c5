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

int Avdet(const std::string& args, std::string* out) {
  return testing::RunCommand(std::string("'") + AVDET_BINARY + "' " + args, out);
}

// One tiny synthetic dataset for all tests here.
const std::string& Dataset() { return testing::SharedSyntheticDataset(); }

TEST(HeuristicCommand, LabelsADatasetAndWritesItsOutputs) {
  testing::ScratchDir out;
  std::string text;
  ASSERT_EQ(Avdet("heuristic --dataset '" + Dataset() + "/train' --out '" + out.path().string() + "'", &text), 0) << text;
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
  const std::string frames = Dataset() + "/train/street01/eval/cam0_rectified";
  const std::string out = " --out '" + dir.path().string() + "/o'";
  const std::string not_audio = dir.Write("x.wav", "RIFF nonsense");
  std::string text;
  EXPECT_NE(Avdet("heuristic --audio '" + not_audio + "' --frames '" + frames + "'" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("x.wav"));
  const std::string wav = Dataset() + "/train/street01.wav";
  EXPECT_NE(Avdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --channels 9" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("channel 9 is out of range"));
  EXPECT_NE(Avdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --window 100" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("shorter than"));
  EXPECT_NE(Avdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --offset 500" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("outside the recording"));
  const std::string labels = dir.Write("labels.txt", "0 4\nfive six\n");
  EXPECT_NE(Avdet("heuristic --audio '" + wav + "' --frames '" + frames + "' --labels '" + labels + "'" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("labels.txt: line 2"));
  testing::ScratchDir empty;
  EXPECT_NE(Avdet("heuristic --dataset '" + empty.path().string() + "'" + out, &text), 0);
  EXPECT_THAT(text, HasSubstr("no <scene>.wav"));
}

TEST(NoiseCommand, WritesANoisyCopyAndRefusesToOverwriteItsInput) {
  testing::ScratchDir dir;
  const std::string wav = Dataset() + "/train/street01.wav";
  const std::string noisy = (dir.path() / "noisy.wav").string();
  std::string text;
  ASSERT_EQ(Avdet("noise '" + wav + "' '" + noisy + "' --snr 20 --seed 4", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("20 dB"));
  EXPECT_TRUE(fs::exists(noisy));
  EXPECT_NE(Avdet("noise '" + noisy + "' '" + noisy + "' --snr 20", &text), 0);
  EXPECT_THAT(text, HasSubstr("is an input of this command"));
  EXPECT_NE(Avdet("noise '" + dir.Write("bad.wav", "no") + "' '" + noisy + "2' --snr 20", &text), 0);
  EXPECT_THAT(text, HasSubstr("bad.wav"));
  EXPECT_FALSE(fs::exists(noisy + "2"));
}

TEST(SnrSweepCommand, WritesTheCurveAndScoresPredictionsPerSnr) {
  testing::ScratchDir out;
  std::string text;
  // Predictions "trained at 40 dB": the ground truth itself, so AP@0.1 is
  // 1 up to pycocotools' epsilon.
  const std::string gt = Dataset() + "/test/coco_gt.json";
  std::ifstream in(gt);
  const auto coco = nlohmann::json::parse(in);
  nlohmann::json preds = nlohmann::json::array();
  for (const auto& a : coco["annotations"]) {
    preds.push_back({{"image_id", a["image_id"]}, {"category_id", 1}, {"bbox", a["bbox"]}, {"score", 0.9}});
  }
  const std::string pred_path = out.Write("pred40.json", preds.dump());
  ASSERT_EQ(Avdet("snr-sweep --dataset '" + Dataset() + "/train' --snr 0,40,none --seeds 2 --gt '" + gt +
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

namespace avdet {
namespace {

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

namespace avdet {
namespace {

TEST(ReproduceCommand, WritesTheWholeMainJobIntoOneFolder) {
  testing::ScratchDir dir;
  const std::string out = (dir.path() / "r").string();
  std::string text;
  ASSERT_EQ(Avdet("reproduce --out '" + out + "' --resamples 100", &text), 0) << text;
  for (const char* f : {"index.md", "table1/table.md", "table1/table.tex", "table1/table.json", "table1/pr_full_iou0.1.png",
                        "heuristic/heuristic.json", "snr/snr_curve.png", "snr/snr_curve.tex", "predictions/framediff.json",
                        "dataset/contact_sheet.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  EXPECT_THAT(text, HasSubstr("Frame Differencing"));
  EXPECT_THAT(text, HasSubstr("not provided"));
  EXPECT_THAT(text, HasSubstr("volume heuristic precision"));
  std::ifstream in(fs::path(out) / "table1" / "table.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["rows"].size(), 10u);  // 5 baselines, 5 AV-Det rows
  EXPECT_EQ(j["rows"][0]["splits"]["full"]["AP@0.1"]["published"].get<double>(), 0.3921);
}

TEST(TablesCommand, BadManifestFailsWithItsName) {
  testing::ScratchDir dir;
  std::string text;
  const std::string m = dir.Write("m.json", R"({"ground_truth": "nowhere.json", "rows": [{"name": "x", "predictions": "p.json"}]})");
  EXPECT_NE(Avdet("tables --manifest '" + m + "' --out '" + dir.path().string() + "/t'", &text), 0);
  EXPECT_THAT(text, HasSubstr("nowhere.json"));
}

}  // namespace
}  // namespace avdet
