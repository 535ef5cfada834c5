// `avdet score` end to end: the real binary, its formats, --out, its
// errors and warnings, and splits files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
// Ordered, so that key order (splits in file order) is kept.
using json = nlohmann::ordered_json;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::ScratchDir;

using testing::Quote;

using testing::RunAvdet;

using testing::ReadFile;

json ReadJson(const std::string& path) { return json::parse(ReadFile(path)); }

std::string Case(const std::string& file) {
  return testing::DataPath("conformance/case_01/" + file);
}

// --gt and --pred of case_01.
std::string Case01() {
  return "score --gt " + Quote(Case("gt_coco.json")) + " --pred " + Quote(Case("pred.json"));
}

TEST(ScoreCommand, TableOnCase01) {
  std::string out;
  ASSERT_EQ(RunAvdet(Case01(), &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("AP@0.1"));
  EXPECT_THAT(out, HasSubstr("AP@0.3"));
  EXPECT_THAT(out, HasSubstr("protocol coco"));
  // case_01/expected.json: coco AP@0.1 0.74917..., CD (min score 0.5) 16.89996...
  EXPECT_THAT(out, HasSubstr("0.7492"));
  EXPECT_THAT(out, HasSubstr("16.90"));
}

TEST(ScoreCommand, TimingNamesEveryStage) {
  std::string out;
  ASSERT_EQ(RunAvdet(Case01() + " --timing", &out), 0) << out;
  for (const char* stage : {"map the predictions", "read ground truth", "parse predictions",
                            "resolve image keys and classes", "per-image matching", "CD assignment", "combine splits",
                            "options, classes, other", "report"}) {
    EXPECT_NE(out.find(std::string("avdet: ") + stage), std::string::npos) << stage << "\n" << out;
  }
  // Each stage with the process's peak memory by its end.
  EXPECT_NE(out.find("MiB"), std::string::npos) << out;
}

TEST(ScoreCommand, JsonFormat) {
  const json expected = ReadJson(Case("expected.json"));
  std::string out;
  ASSERT_EQ(RunAvdet(Case01() + " --format json", &out), 0) << out;
  json report;
  ASSERT_NO_THROW(report = json::parse(out)) << out;
  EXPECT_EQ(report["protocol"], "coco");
  ASSERT_TRUE(report["splits"].contains("full"));
  const json& full = report["splits"]["full"];
  for (const char* t : {"0.1", "0.2", "0.3"}) {
    EXPECT_NEAR(full["AP@" + std::string(t)].get<double>(),
                expected["by_iou"][t]["coco"]["AP"].get<double>(), 1e-9)
        << t;
  }
  EXPECT_NEAR(full["CD"].get<double>(), expected["cd"]["min_score_0.5"]["CD"].get<double>(),
              1e-6);
  EXPECT_EQ(report["inputs"]["predictions_read"], expected["n_pred"]);
}

TEST(ScoreCommand, OptionsReachTheEvaluation) {
  const json expected = ReadJson(Case("expected.json"));
  std::string out;
  ASSERT_EQ(RunAvdet(Case01() + " --format json --protocol voc11 --iou 0.3,0.1 --cd-min-score 0",
                  &out),
            0)
      << out;
  const json report = json::parse(out);
  EXPECT_EQ(report["protocol"], "voc11");
  EXPECT_EQ(report["options"]["iou_thresholds"], json::parse("[0.3, 0.1]"));
  const json& full = report["splits"]["full"];
  EXPECT_NEAR(full["AP@0.3"].get<double>(), expected["by_iou"]["0.3"]["voc11"]["AP"].get<double>(),
              1e-9);
  EXPECT_NEAR(full["AP@0.1"].get<double>(), expected["by_iou"]["0.1"]["voc11"]["AP"].get<double>(),
              1e-9);
  EXPECT_FALSE(full.contains("AP@0.2"));
  EXPECT_NEAR(full["CD"].get<double>(), expected["cd"]["min_score_0"]["CD"].get<double>(), 1e-6);
}

TEST(ScoreCommand, VocGroundTruthDirectory) {
  const json expected = ReadJson(Case("expected.json"));
  std::string out;
  ASSERT_EQ(RunAvdet("score --gt " + Quote(Case("voc")) + " --pred " + Quote(Case("pred_keys.json")) +
                      " --format json --protocol voc",
                  &out),
            0)
      << out;
  const json report = json::parse(out);
  EXPECT_NEAR(report["splits"]["full"]["AP@0.1"].get<double>(),
              expected["by_iou"]["0.1"]["voc"]["AP"].get<double>(), 1e-9);
}

TEST(ScoreCommand, OutWritesTheFile) {
  const ScratchDir dir;
  const std::string path = (dir.path() / "report.json").string();
  std::string out;
  ASSERT_EQ(RunAvdet(Case01() + " --format json --out " + Quote(path), &out), 0) << out;
  EXPECT_THAT(out, Not(HasSubstr("AP@0.1")));  // the report went to the file
  ASSERT_TRUE(fs::exists(path));
  json report;
  ASSERT_NO_THROW(report = ReadJson(path));
  EXPECT_TRUE(report["splits"].contains("full"));

  // Replaces an existing file, and only it.
  const std::string csv = dir.Write("report.csv", "old content\n");
  ASSERT_EQ(RunAvdet(Case01() + " --format csv --out " + Quote(csv), &out), 0) << out;
  EXPECT_THAT(ReadFile(csv), ::testing::StartsWith("protocol,split,"));
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 2u);
}

TEST(ScoreCommand, BadInputFailsAndWritesNothing) {
  const ScratchDir dir;
  const std::string pred = dir.Write("broken_pred.json",
                                     "[{\"image_id\": 1, \"bbox\": [1, 2, 3, 4], \"score\": 0.5},\n"
                                     " {\"image_id\": 1, \"bbox\": [1, 2, 3, 4]\n");
  const std::string report = (dir.path() / "report.json").string();
  const std::string args = "score --gt " + Quote(Case("gt_coco.json")) + " --pred " +
                           Quote(pred) + " --out " + Quote(report);
  std::string out;
  EXPECT_NE(RunAvdet(args, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("broken_pred.json"));
  EXPECT_THAT(out, HasSubstr("line"));
  EXPECT_FALSE(fs::exists(report));

  // An existing report stays as it was.
  dir.Write("report.json", "previous report\n");
  EXPECT_NE(RunAvdet(args, &out), 0) << out;
  EXPECT_EQ(ReadFile(report), "previous report\n");
}

TEST(ScoreCommand, BadValueNamesTheJsonPath) {
  const ScratchDir dir;
  const std::string pred =
      dir.Write("pred.json", R"([{"image_id": 1, "bbox": [1, 2, 3, 4], "score": "high"}])");
  std::string out;
  EXPECT_NE(RunAvdet("score --gt " + Quote(Case("gt_coco.json")) + " --pred " + Quote(pred), &out), 0);
  EXPECT_THAT(out, HasSubstr(pred));
  EXPECT_THAT(out, HasSubstr("[0].score"));
}

TEST(ScoreCommand, UnknownImageFailsUnlessDropped) {
  const ScratchDir dir;
  // case_01 has image ids 1, 2, 3.
  const std::string pred = dir.Write("pred.json", R"([
    {"image_id": 1, "bbox": [199, 24, 93, 76], "score": 0.9},
    {"image_id": 99, "bbox": [0, 0, 10, 10], "score": 0.8}
  ])");
  const std::string args =
      "score --gt " + Quote(Case("gt_coco.json")) + " --pred " + Quote(pred);
  std::string out;
  EXPECT_NE(RunAvdet(args, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("image id 99"));
  EXPECT_THAT(out, HasSubstr("pred.json"));

  ASSERT_EQ(RunAvdet(args + " --drop-unknown", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("warning"));
  EXPECT_THAT(out, HasSubstr("dropped 1 of 2"));
  EXPECT_THAT(out, HasSubstr("AP@0.1"));
}

TEST(ScoreCommand, BogusProtocolFails) {
  std::string out;
  EXPECT_NE(RunAvdet(Case01() + " --protocol bogus", &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("bogus"));
  EXPECT_THAT(out, Not(HasSubstr("AP@0.1")));
}

TEST(ScoreCommand, MissingInputsFail) {
  std::string out;
  EXPECT_NE(RunAvdet("score --pred " + Quote(Case("pred.json")), &out), 0) << out;
  const ScratchDir dir;
  const std::string absent = (dir.path() / "absent_gt.json").string();
  EXPECT_NE(RunAvdet("score --gt " + Quote(absent) + " --pred " + Quote(Case("pred.json")), &out), 0);
  EXPECT_THAT(out, HasSubstr("absent_gt.json"));
  EXPECT_NE(RunAvdet(Case01() + " --splits " + Quote((dir.path() / "no_splits.json").string()), &out),
            0);
  EXPECT_THAT(out, HasSubstr("no_splits.json"));
}

// Two scenes, one handheld: image 1 (sceneA) has a perfect prediction,
// image 2 (sceneB_handheld) one that misses.
class ScoreSplits : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_ = dir_.Write("gt.json", R"({
      "images": [{"id": 1, "file_name": "sceneA/img_1.jpg"},
                 {"id": 2, "file_name": "sceneB_handheld/img_2.jpg"}],
      "annotations": [{"id": 1, "image_id": 1, "bbox": [0, 0, 10, 10]},
                      {"id": 2, "image_id": 2, "bbox": [100, 100, 20, 20]}]
    })");
    pred_ = dir_.Write("pred.json", R"([
      {"image_id": 1, "bbox": [0, 0, 10, 10], "score": 0.9},
      {"image_id": "sceneB_handheld/img_2.jpg", "bbox": [0, 0, 5, 5], "score": 0.8}
    ])");
    splits_ = dir_.Write("splits.json", R"({"splits": {
      "full": ["*"], "dynamic": ["*handheld*"], "static": ["sceneA"], "none": ["nothing*"]}})");
  }

  ScratchDir dir_;
  std::string gt_, pred_, splits_;
};

TEST_F(ScoreSplits, PatternsSelectScenes) {
  const std::string report = (dir_.path() / "report.json").string();
  std::string out;
  ASSERT_EQ(RunAvdet("score --gt " + Quote(gt_) + " --pred " + Quote(pred_) + " --splits " +
                      Quote(splits_) + " --format json --out " + Quote(report),
                  &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("warning"));
  EXPECT_THAT(out, HasSubstr("\"none\" matches no image"));
  const json j = ReadJson(report);
  EXPECT_EQ(j["inputs"]["splits"], splits_);

  std::vector<std::string> names;
  for (auto it = j["splits"].begin(); it != j["splits"].end(); ++it) names.push_back(it.key());
  EXPECT_EQ(names, (std::vector<std::string>{"full", "dynamic", "static", "none"}));
  const json& full = j["splits"]["full"];
  const json& dynamic = j["splits"]["dynamic"];
  const json& fixed = j["splits"]["static"];
  const json& none = j["splits"]["none"];
  EXPECT_EQ(full["images"], 2);
  EXPECT_EQ(dynamic["images"], 1);
  EXPECT_EQ(fixed["images"], 1);
  EXPECT_EQ(none["images"], 0);
  EXPECT_EQ(dynamic["gt_boxes"], 1);
  EXPECT_EQ(dynamic["predictions"], 1);

  // static: its one prediction is the ground-truth box: AP 1, CD 0.
  EXPECT_NEAR(fixed["AP@0.1"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(fixed["CD"].get<double>(), 0.0, 1e-9);
  // dynamic: [0, 0, 5, 5] does not overlap [100, 100, 20, 20]: AP 0; centres
  // (2.5, 2.5) and (110, 110) are 107.5 * sqrt(2) apart.
  EXPECT_NEAR(dynamic["AP@0.1"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(dynamic["CD"].get<double>(), 107.5 * std::sqrt(2.0), 1e-6);
  // full: CD is the mean of the two image CDs; AP has precision 1 up to
  // recall 0.5 and nothing beyond: 51 of the 101 recall points.
  EXPECT_NEAR(full["CD"].get<double>(), 107.5 * std::sqrt(2.0) / 2, 1e-6);
  EXPECT_NEAR(full["AP@0.1"].get<double>(), 51.0 / 101.0, 1e-9);
  // none: nothing to score.
  EXPECT_TRUE(none["AP@0.1"].is_null());
  EXPECT_TRUE(none["CD"].is_null());
}

TEST_F(ScoreSplits, TableListsEverySplit) {
  std::string out;
  ASSERT_EQ(RunAvdet("score --gt " + Quote(gt_) + " --pred " + Quote(pred_) + " --splits " +
                      Quote(splits_) + " --cd-min-score 0.85",
                  &out),
            0)
      << out;
  for (const char* name : {"full", "dynamic", "static", "none"}) {
    EXPECT_THAT(out, HasSubstr(name));
  }
  // With min score 0.85 the handheld prediction (0.8) leaves CD undefined there.
  EXPECT_THAT(out, HasSubstr("n/a"));
}

TEST_F(ScoreSplits, BadSplitsFileFails) {
  const std::string bad = dir_.Write("bad_splits.json", R"({"splits": {"dynamic": []}})");
  std::string out;
  EXPECT_NE(RunAvdet("score --gt " + Quote(gt_) + " --pred " + Quote(pred_) + " --splits " +
                      Quote(bad),
                  &out),
            0);
  EXPECT_THAT(out, HasSubstr("bad_splits.json"));
  EXPECT_THAT(out, HasSubstr("splits.dynamic"));
}

// --threads: the JSON report (every figure, curve and the pooled order
// behind them) is byte for byte the same for 1, 2 and 3 threads, on every
// conformance case and on the large case of the benchmarks' shape (50,000
// images, 100,000 boxes, 200,000 predictions, written with a space after
// each comma as Python's json writes them, so that the predictions are read
// in chunks on every thread and matching is split over three).
TEST(ScoreCommand, EveryThreadCountGivesTheSameReport) {
  ScratchDir dir;
  std::vector<std::pair<std::string, std::string>> cases;  // (gt, pred)
  for (const char* root : {"conformance", "multiclass"}) {
    for (const auto& e : fs::directory_iterator(testing::DataPath(root))) {
      if (fs::exists(e.path() / "gt_coco.json") && fs::exists(e.path() / "pred.json")) {
        cases.emplace_back((e.path() / "gt_coco.json").string(), (e.path() / "pred.json").string());
      }
    }
  }
  ASSERT_GE(cases.size(), 20u);
  // The large case: two boxes an image, four predictions scattered around them.
  json images = json::array(), annotations = json::array(), preds = json::array();
  uint64_t state = 12345;
  const auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  for (int i = 1; i <= 50000; ++i) {
    images.push_back({{"id", i}, {"file_name", "s" + std::to_string(i % 7) + "/img_" + std::to_string(i) + ".jpg"},
                      {"width", 1200}, {"height", 400}});
    for (int b = 0; b < 2; ++b) {
      const double x = 1100 * next(), y = 350 * next();
      annotations.push_back({{"id", 2 * i + b}, {"image_id", i}, {"category_id", 1}, {"bbox", {x, y, 60, 30}},
                             {"area", 1800}, {"iscrowd", 0}});
      for (int k = 0; k < 2; ++k) {
        // Scores on a coarse grid: ties across images, as real exports have.
        preds.push_back({{"image_id", i}, {"category_id", 1},
                         {"bbox", {x + 40 * (next() - 0.5), y + 20 * (next() - 0.5), 60, 30}},
                         {"score", std::round(next() * 20) / 20}});
      }
    }
  }
  const std::string gt = dir.Write("gt.json", json{{"images", images}, {"annotations", annotations},
                                                   {"categories", json::array({{{"id", 1}, {"name", "car"}}})}}.dump());
  // One element a line: whitespace after each comma lets the reader cut the file.
  cases.emplace_back(gt, dir.Write("pred.json", preds.dump(0)));
  int total_scored = 0;
  for (const auto& [gt_path, pred_path] : cases) {
    // A case that the default options refuse (a class rule to pass) must be
    // refused alike: the exit status, the message and the report compared.
    std::string reports[3];
    int scored = 0;
    for (int t = 1; t <= 3; ++t) {
      const std::string out = (dir.path() / ("report" + std::to_string(t) + ".json")).string();
      fs::remove(out);
      std::string output;
      const int status = RunAvdet("score --gt " + Quote(gt_path) + " --pred " + Quote(pred_path) +
                                      " --iou 0.1,0.2,0.3 --format json --full-curves --threads " + std::to_string(t) +
                                      " --out " + Quote(out),
                                  &output);
      reports[t - 1] = std::to_string(status) + "\n" + output + (fs::exists(out) ? ReadFile(out) : "");
      scored += status == 0;
    }
    EXPECT_EQ(reports[1], reports[0]) << pred_path;
    EXPECT_EQ(reports[2], reports[0]) << pred_path;
    total_scored += scored / 3;
  }
  EXPECT_GE(total_scored, 15);
}

}  // namespace
}  // namespace avdet
