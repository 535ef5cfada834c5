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
  // The grid's size before it starts, the estimate after its first point, one line.
  EXPECT_THAT(text, ::testing::ContainsRegex("avdet tune framediff: 4 grid points of [0-9]+ frame pairs each; the "
                                             "first took [0-9.]+ [a-z]+: about [0-9.]+ [a-z]+ in all\n"));
  EXPECT_THAT(text, HasSubstr("best: --set threshold="));
}

// --camera-motion: auto by default, says what it found in one line; on (also
// bare) and off force it; any other value is refused naming the option.
TEST(BaselineCommand, FindsTheHandheldSceneAndCompensatesItThere) {
  testing::ScratchDir out;
  std::string text;
  const std::string dataset = "--dataset '" + testing::SharedSyntheticDataset() + "'";
  const auto run = [&](const std::string& name, const std::string& mode) {
    const std::string pred = (out.path() / (name + ".json")).string();
    EXPECT_EQ(RunAvdet("baseline framediff " + dataset + " --out '" + pred + "' --quiet " + mode, &text), 0) << text;
    return testing::ReadFileBytes(pred);
  };
  const std::string automatic = run("auto", "");
  EXPECT_THAT(text, HasSubstr("camera motion: compensated in 1 of 2 sequences (street02_handheld"));
  const std::string off = run("off", "--camera-motion off");
  EXPECT_THAT(text, ::testing::Not(HasSubstr("camera motion")));
  EXPECT_NE(automatic, off);
  EXPECT_EQ(run("bare", "--camera-motion"), run("on", "--camera-motion on"));
  EXPECT_NE(RunAvdet("baseline framediff " + dataset + " --out '" + (out.path() / "x.json").string() +
                         "' --camera-motion sideways",
                     &text),
            0);
  EXPECT_THAT(text, HasSubstr("--camera-motion"));
  EXPECT_FALSE(fs::exists(out.path() / "x.json"));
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

// Tuned on one sequence, reported on another folder: every scored image of
// each, the chosen point's figures on the other the same as `baseline
// --preset` there scored by `avdet score`; a frames folder to report on
// needs its ground truth, and --report-gt alone is refused.
TEST(TuneCommand, TunesOnOneSequenceAndReportsOnAnotherFolder) {
  testing::ScratchDir out;
  const std::string one = testing::DataPath("realdata/ngsim_us101_1_40");
  const std::string two = testing::DataPath("realdata/ngsim_us101_2_40");
  const std::string preset = (out.path() / "preset.json").string();
  std::string text;
  ASSERT_EQ(RunAvdet("tune framediff --frames '" + one + "/frames' --gt '" + one + "/gt_coco.json' --report-on '" + two +
                         "/frames' --report-gt '" + two + "/gt_coco.json' --param blob=130:250:120 --preset-out '" +
                         preset + "'",
                     &text),
            0)
      << text;
  EXPECT_THAT(text, HasSubstr("on every scored image (39 images"));
  EXPECT_THAT(text, HasSubstr("held out, " + two + "/frames, every scored image (39 images): AP@0.1 "));
  const auto p = nlohmann::json::parse(testing::ReadFileBytes(preset));
  const std::string pred = (out.path() / "two.json").string();
  ASSERT_EQ(RunAvdet("baseline framediff --frames '" + two + "/frames' --preset '" + preset + "' --out '" + pred + "'", &text), 0) << text;
  // The scored images are those with an earlier frame: the ground truth
  // without the first (img00000), scored by `avdet score`, gives the
  // report's figures.
  auto gt = nlohmann::json::parse(testing::ReadFileBytes(two + "/gt_coco.json"));
  nlohmann::json images = nlohmann::json::array(), annotations = nlohmann::json::array();
  int first = -1;
  for (const auto& image : gt["images"]) {
    if (image["file_name"] == "img00000.jpg") first = image["id"].get<int>();
    else images.push_back(image);
  }
  ASSERT_GE(first, 0);
  for (const auto& a : gt["annotations"]) {
    if (a["image_id"].get<int>() != first) annotations.push_back(a);
  }
  gt["images"] = images;
  gt["annotations"] = annotations;
  const std::string scored_gt = out.Write("gt39.json", gt.dump());
  ASSERT_EQ(RunAvdet("score --gt '" + scored_gt + "' --pred '" + pred + "' --format json", &text), 0) << text;
  const auto scored = nlohmann::json::parse(text.substr(text.find('{')));
  EXPECT_NEAR(scored["splits"]["full"]["AP@0.1"].get<double>(), p["tuned"]["report_AP@0.1"].get<double>(), 1e-12);
  EXPECT_NEAR(scored["splits"]["full"]["AP@0.3"].get<double>(), p["tuned"]["report_AP@0.3"].get<double>(), 1e-12);
  EXPECT_NE(RunAvdet("tune framediff --frames '" + one + "/frames' --gt '" + one + "/gt_coco.json' --report-on '" + two +
                         "/frames' --param blob=130:250:120",
                     &text),
            0);
  EXPECT_THAT(text, HasSubstr("--report-on frames or a video needs --report-gt"));
  EXPECT_NE(RunAvdet("tune framediff --frames '" + one + "/frames' --gt '" + one + "/gt_coco.json' --report-gt '" + two +
                         "/gt_coco.json' --param blob=130:250:120",
                     &text),
            0);
  EXPECT_THAT(text, HasSubstr("--report-gt needs --report-on"));
}

// On a sequence annotated on every frame, the first frame has no earlier
// frame: the summary says how many frames got no prediction by
// construction, the results stay a plain COCO list, and `avdet score`
// counts that frame's vehicles as missed, as on any frame without boxes.
TEST(BaselineCommand, SaysWhichFramesHaveNoPredictionByConstruction) {
  testing::ScratchDir dir;
  const std::string data = testing::DataPath("realdata/cdnet_highway_300/frames");
  // Named so that the natural order (2, 9, 10, 11) is not the byte order (10, 11, 2, 9).
  const std::vector<std::pair<std::string, std::string>> frames = {
      {"in000470", "img2"}, {"in000471", "img9"}, {"in000472", "img10"}, {"in000473", "img11"}};
  fs::create_directories(dir.path() / "frames");
  for (const auto& [from, to] : frames) fs::copy_file(data + "/" + from + ".jpg", dir.path() / "frames" / (to + ".jpg"));
  const std::string frames_dir = (dir.path() / "frames").string();
  const std::string pred = (dir.path() / "fd.json").string();
  std::string text;
  ASSERT_EQ(RunAvdet("baseline framediff --quiet --frames '" + frames_dir + "' --out '" + pred + "'", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("framediff: 3 frames, "));
  EXPECT_THAT(text, HasSubstr("; no prediction by construction for 1 frame (1 without an earlier frame: img2)\n"));
  const auto results = nlohmann::json::parse(testing::ReadFileBytes(pred));
  ASSERT_TRUE(results.is_array());
  ASSERT_FALSE(results.empty());
  for (const auto& r : results) EXPECT_NE(r["image_id"], "img2");
  // Ground truth on every frame: the predictions themselves on the three
  // later frames, and one vehicle on the first.
  nlohmann::json gt = {{"categories", {{{"id", 1}, {"name", "vehicle"}}}}, {"images", nlohmann::json::array()},
                       {"annotations", nlohmann::json::array()}};
  for (size_t i = 0; i < frames.size(); ++i) {
    gt["images"].push_back({{"id", i + 1}, {"file_name", frames[i].second + ".jpg"}, {"width", 320}, {"height", 240}});
  }
  auto add_box = [&](int image, const nlohmann::json& bbox) {
    const double area = bbox[2].get<double>() * bbox[3].get<double>();
    gt["annotations"].push_back({{"id", gt["annotations"].size() + 1}, {"image_id", image}, {"category_id", 1},
                                 {"bbox", bbox}, {"area", area}, {"iscrowd", 0}});
  };
  add_box(1, {100, 100, 40, 30});
  for (const auto& r : results) {
    for (size_t i = 1; i < frames.size(); ++i) {
      if (r["image_id"] == frames[i].second) add_box(static_cast<int>(i + 1), r["bbox"]);
    }
  }
  const std::string gt_path = dir.Write("gt_coco.json", gt.dump());
  ASSERT_EQ(RunAvdet("score --gt '" + gt_path + "' --pred '" + pred + "' --format json", &text), 0) << text;
  const auto report = nlohmann::json::parse(text);
  // Every prediction is a true positive; the first frame's vehicle is the
  // one missed: precision 1 up to recall n / (n + 1), COCO's 101 points.
  const double n = static_cast<double>(results.size());
  int points = 0;
  for (int k = 0; k <= 100; ++k) points += k / 100.0 <= n / (n + 1) + 1e-12;
  EXPECT_NEAR(report["splits"]["full"]["AP@0.1"].get<double>(), points / 101.0, 1e-9) << text;
  // bgsub also names its warm-up.
  ASSERT_EQ(RunAvdet("baseline bgsub --quiet --set warmup=2 --frames '" + frames_dir + "' --out '" + pred + "'", &text), 0) << text;
  EXPECT_THAT(text, HasSubstr("; no prediction by construction for 2 frames (1 without an earlier frame: img2; 1 in the warm-up)\n"));
  // A one-frame baseline boxes the first frame: nothing to say.
  ASSERT_EQ(RunAvdet("baseline detector --quiet --detections '" + pred + "' --pred-categories coco --frames '" + frames_dir + "' --out '" + pred + ".2'", &text), 0) << text;
  EXPECT_THAT(text, ::testing::Not(HasSubstr("no prediction by construction")));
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
