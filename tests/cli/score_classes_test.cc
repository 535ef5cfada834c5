// `avdet score` with classes, image keys and COCO's summary, end to end:
// the errors the conformance cases list (exit status, a one-line message
// naming the file or the names each side has, no output left), the
// pooling warning, the per-image file, threshold ranges and compact curves.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::ScratchDir;

using testing::Quote;

using testing::RunAvdet;

std::string Mc(const std::string& relative) { return Quote(testing::DataPath("multiclass/" + relative)); }

using testing::ReadFile;

TEST(ScoreClasses, ErrorsOfTheConformanceCases) {
  size_t checked = 0;
  for (const auto& entry : fs::directory_iterator(testing::DataPath("multiclass"))) {
    const fs::path expected_path = entry.path() / "expected.json";
    if (!fs::exists(expected_path)) continue;
    const json expected = json::parse(ReadFile(expected_path.string()));
    if (!expected.contains("errors") || expected["errors"].is_null()) continue;
    for (const json& e : expected["errors"]) {
      SCOPED_TRACE(entry.path().filename().string() + " " + e["args"].dump());
      const ScratchDir dir;
      const std::string out = (dir.path() / "report.json").string();
      std::string args = "score --gt " + Quote((entry.path() / e["gt"].get<std::string>()).string()) +
                         " --pred " + Quote((entry.path() / e["pred"].get<std::string>()).string()) +
                         " --out " + Quote(out);
      for (const auto& a : e["args"]) {  // a file argument is relative to the case
        const fs::path file = entry.path() / a.get<std::string>();
        args += " " + Quote(fs::exists(file) ? file.string() : a.get<std::string>());
      }
      std::string output;
      EXPECT_EQ(RunAvdet(args, &output), e["exit_code"].get<int>()) << output;
      EXPECT_THAT(output, ::testing::StartsWith("avdet: error: "));
      EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
      for (const auto& m : e["message_contains"]) EXPECT_THAT(output, HasSubstr(m.get<std::string>()));
      EXPECT_TRUE(fs::is_empty(dir.path())) << "output left behind";
      ++checked;
    }
  }
  EXPECT_GE(checked, 3u);
}

TEST(ScoreClasses, ClassErrorListsTheNamesOfEachSide) {
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_03_pred_only_class/gt_coco.json") + " --pred " +
                      Mc("mc_03_pred_only_class/pred.json") + " --classes Car",
                  &output),
            1);
  EXPECT_THAT(output, HasSubstr("\"Car\""));
  EXPECT_THAT(output, HasSubstr("the ground truth has: person, car, bus, truck"));
  EXPECT_THAT(output, HasSubstr("bicycle"));  // a prediction-side name
}

// COCO categories that share a name are two classes, as pycocotools scores
// them (per catId): one found (AP 1), one missed (AP 0), mean 0.5 (merged
// into one class they gave 51/101 = 0.5050).
TEST(ScoreClasses, CategoriesThatShareANameAreScoredPerId) {
  const ScratchDir dir;
  const std::string gt = dir.Write("gt.json", R"({"images": [{"id": 1, "file_name": "a.jpg", "width": 200, "height": 200}],
    "annotations": [{"id": 1, "image_id": 1, "category_id": 1, "bbox": [10, 10, 40, 40], "area": 1600, "iscrowd": 0},
                    {"id": 2, "image_id": 1, "category_id": 2, "bbox": [100, 100, 40, 40], "area": 1600, "iscrowd": 0}],
    "categories": [{"id": 1, "name": "car"}, {"id": 2, "name": "car"}]})");
  const std::string pred = dir.Write("pred.json", R"([
    {"image_id": 1, "category_id": 1, "bbox": [10, 10, 40, 40], "score": 0.9},
    {"image_id": 1, "category_id": 2, "bbox": [150, 10, 40, 40], "score": 0.8}])");
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Quote(gt) + " --pred " + Quote(pred) +
                         " --protocol coco --iou 0.5 --per-class --format json",
                     &output),
            0)
      << output;
  const json j = json::parse(output.substr(output.find('{')));
  EXPECT_NEAR(j["splits"]["full"]["AP@0.5"].get<double>(), 0.5, 1e-12) << output;
  EXPECT_THAT(output, HasSubstr("car (id 1)"));
  EXPECT_THAT(output, HasSubstr("car (id 2)"));
  // Named through another source, a prediction of "car" could be either.
  std::string refused;
  EXPECT_EQ(RunAvdet("score --gt " + Quote(gt) + " --pred " + Quote(pred) + " --pred-categories coco --per-class",
                     &refused),
            1);
  EXPECT_THAT(refused, HasSubstr("categories 1 and 2 share the name \"car\""));
}

TEST(ScoreClasses, WarnsWhenSeveralCategoryIdsArePooled) {
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_01_tiny/gt_coco.json") + " --pred " + Mc("mc_01_tiny/pred.json"), &output),
            0)
      << output;
  EXPECT_THAT(output, HasSubstr("avdet: warning: the predictions carry"));
  EXPECT_THAT(output, HasSubstr("--classes"));
  EXPECT_THAT(output, HasSubstr("--per-class"));
  output.clear();
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_01_tiny/gt_coco.json") + " --pred " + Mc("mc_01_tiny/pred.json") +
                      " --classes car,bus,truck",
                  &output),
            0);
  EXPECT_THAT(output, Not(HasSubstr("warning")));
  EXPECT_THAT(output, HasSubstr("classes: pooled into one, matched class-agnostically: car, bus, truck"));
}

TEST(ScoreClasses, GroundTruthCategoriesRefuseForeignIdsAndSuggestCoco) {
  const ScratchDir dir;
  const std::string out = (dir.path() / "r.txt").string();
  std::string output;
  // mc_08's ground truth numbers car, bus, truck 1, 2, 3; pred.json has COCO ids.
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_08_pred_categories/gt_coco.json") + " --pred " +
                      Mc("mc_08_pred_categories/pred.json") + " --classes car --out " + Quote(out),
                  &output),
            1);
  EXPECT_THAT(output, HasSubstr("pred.json: ["));
  EXPECT_THAT(output, HasSubstr("category_id: category id"));
  EXPECT_THAT(output, HasSubstr("--pred-categories coco"));
  EXPECT_FALSE(fs::exists(out));
}

// `avdet score` of mc_11's YOLO labels against `pred` with `args`: its output
// (stdout and stderr), asserting exit 0.
std::string ScoreMc11(const std::string& pred, const std::string& args) {
  std::string output;
  EXPECT_EQ(RunAvdet("score --gt " + Mc("mc_11_yolo_ids/yolo/labels/test") + " --yolo-names " +
                         Mc("mc_11_yolo_ids/yolo/data.yaml") + " --pred " + Mc("mc_11_yolo_ids/" + pred) + " " + args,
                     &output),
            0)
      << output;
  return output;
}

TEST(ScoreClasses, YoloIdsDefaultToUltralyticsWithANote) {
  // Against YOLO labels a results file's ids are 1-based class indices
  // (current Ultralytics); the run says which reading it took.
  const std::string output = ScoreMc11("pred_ultralytics.json", "--classes car --format json");
  EXPECT_THAT(output, HasSubstr("avdet: note: category ids read as the 1-based class indices (ultralytics)"));
  EXPECT_THAT(output, Not(HasSubstr("warning")));
}

TEST(ScoreClasses, WarnsWhenTheIdsGiveASelectedClassNoPrediction) {
  // COCO ids read as 0-based COCO indices: 3 becomes motorcycle, and car,
  // which the ground truth has 57 boxes of, gets no prediction.
  const std::string output = ScoreMc11("pred_keys.json", "--pred-categories coco80 --classes car,bus");
  EXPECT_THAT(output, HasSubstr("avdet: warning: no prediction is of class \"car\" as the contiguous COCO class "
                                "indices (0..79) name the ids, while the ground truth has 57 boxes of it"));
  EXPECT_THAT(output, HasSubstr("no prediction is of class \"bus\""));
  EXPECT_THAT(ScoreMc11("pred_keys.json", "--pred-categories coco --classes car,bus"), Not(HasSubstr("warning")));
}

TEST(ScoreClasses, DropUnknownThatDropsEveryPredictionFails) {
  std::string output;
  // key_02's predictions name images 1..15; mc_01's ground truth has ids 1..5 only: string
  // keys of another case match nothing.
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_01_tiny/gt_coco.json") + " --pred " + Mc("key_01_paths/pred_keys.json") +
                      " --drop-unknown",
                  &output),
            1);
  EXPECT_THAT(output, HasSubstr("dropped every prediction"));
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
}

TEST(ScoreClasses, RangeThresholdsAndTheirKeys) {
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_01_tiny/gt_coco.json") + " --pred " + Mc("mc_01_tiny/pred.json") +
                      " --classes car,bus,truck --iou 0.5:0.95:0.05 --format json",
                  &output),
            0);
  const json j = json::parse(output.substr(output.find('{')));
  const json& full = j["splits"]["full"];
  EXPECT_TRUE(full.contains("AP@0.9"));
  EXPECT_TRUE(full.contains("AP@0.95"));
  EXPECT_EQ(j["options"]["iou_thresholds"][8].get<double>(), 0.8999999999999999);
  std::string dup;
  EXPECT_EQ(RunAvdet("score --gt " + Mc("mc_01_tiny/gt_coco.json") + " --pred " + Mc("mc_01_tiny/pred.json") +
                      " --iou 0.5,0.5",
                  &dup),
            1);
  EXPECT_THAT(dup, HasSubstr("--iou"));
  EXPECT_EQ(RunAvdet("score --gt " + Mc("mc_01_tiny/gt_coco.json") + " --pred " + Mc("mc_01_tiny/pred.json") +
                      " --iou 0.5:abc:0.1",
                  &dup),
            1);
}

TEST(ScoreClasses, CurvesAtTheProtocolsPoints) {
  const std::string base = "score --gt " + Mc("mc_07_ties/gt_coco.json") + " --pred " + Mc("mc_07_ties/pred.json") +
                           " --classes car,bus,truck --format json";
  std::string output;
  ASSERT_EQ(RunAvdet(base, &output), 0);
  json j = json::parse(output);
  const json& curve = j["splits"]["full"]["details"]["ap"]["0.1"]["curve"];
  EXPECT_EQ(curve["recall"].size(), 101u);
  EXPECT_EQ(curve["precision"].size(), 101u);
  output.clear();
  ASSERT_EQ(RunAvdet(base + " --full-curves", &output), 0);
  j = json::parse(output);
  const json& detail = j["splits"]["full"]["details"]["ap"]["0.1"];
  EXPECT_EQ(detail["curve"]["recall"].size(), detail["TP"].get<size_t>() + detail["FP"].get<size_t>());
  output.clear();
  ASSERT_EQ(RunAvdet(base + " --protocol voc", &output), 0);
  j = json::parse(output);
  const json& voc = j["splits"]["full"]["details"]["ap"]["0.1"];
  EXPECT_EQ(voc["curve"]["recall"].size(), voc["TP"].get<size_t>());  // one point per true positive
}

TEST(ScoreClasses, PerImageFile) {
  const ScratchDir dir;
  const std::string csv = (dir.path() / "images.csv").string();
  const std::string report = (dir.path() / "report.json").string();
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_04_gt_only_class/gt_coco.json") + " --pred " +
                      Mc("mc_04_gt_only_class/pred.json") + " --classes car,bus,truck --format json --out " +
                      Quote(report) + " --per-image " + Quote(csv),
                  &output),
            0)
      << output;
  const json j = json::parse(ReadFile(report));
  std::istringstream lines(ReadFile(csv));
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, "image,splits,gt_boxes,gt_ignored,predictions,TP@0.1,FP@0.1,TP@0.2,FP@0.2,TP@0.3,FP@0.3,CD,CD_pairs");
  size_t rows = 0;
  int64_t tp = 0, fp = 0, gt = 0;
  for (std::string line; std::getline(lines, line); ++rows) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 11u);
    gt += std::stoll(f[2]);
    tp += std::stoll(f[5]);
    fp += std::stoll(f[6]);
  }
  EXPECT_EQ(rows, 80u);
  EXPECT_EQ(gt, j["splits"]["full"]["gt_boxes"].get<int64_t>());
  EXPECT_EQ(tp, j["splits"]["full"]["details"]["ap"]["0.1"]["TP"].get<int64_t>());
  EXPECT_EQ(fp, j["splits"]["full"]["details"]["ap"]["0.1"]["FP"].get<int64_t>());
  // JSON by extension, one entry per image and class in a per-class run.
  const std::string per_image_json = (dir.path() / "images.json").string();
  ASSERT_EQ(RunAvdet("score --gt " + Mc("mc_04_gt_only_class/gt_coco.json") + " --pred " +
                      Mc("mc_04_gt_only_class/pred.json") + " --per-class --classes car,bus --per-image " +
                      Quote(per_image_json),
                  &output),
            0);
  const json images = json::parse(ReadFile(per_image_json));
  EXPECT_EQ(images["images"].size(), 160u);
  EXPECT_EQ(images["images"][0]["class"], "car");
}

TEST(ScoreClasses, YoloPredictionDirectory) {
  // mc_01's predictions written as YOLO prediction files (class cx cy w h conf) against its
  // YOLO labels give the same figures as the COCO results.
  const ScratchDir dir;
  const std::string yolo = testing::DataPath("multiclass/mc_01_tiny/yolo");
  std::string output;
  ASSERT_EQ(RunAvdet("score --gt " + Quote(yolo + "/labels/test") + " --yolo-names " + Quote(yolo + "/classes.txt") +
                      " --pred " + Mc("mc_01_tiny/pred_keys.json") + " --pred-categories coco --classes car,bus,truck --format json",
                  &output),
            0)
      << output;
  const json coco = json::parse(output);
  // Names of classes.txt by index; sizes from the label directory's images.
  const std::vector<std::string> names = [&] {
    std::vector<std::string> n;
    std::istringstream in(ReadFile(yolo + "/classes.txt"));
    for (std::string line; std::getline(in, line);) n.push_back(line);
    return n;
  }();
  const json preds = json::parse(ReadFile(testing::DataPath("multiclass/mc_01_tiny/pred_keys.json")));
  const json gt = json::parse(ReadFile(testing::DataPath("multiclass/mc_01_tiny/gt_coco.json")));
  std::map<std::string, std::pair<double, double>> sizes;
  for (const auto& image : gt["images"]) {
    const std::string stem = fs::path(image["file_name"].get<std::string>()).stem().string();
    sizes[stem] = {image["width"].get<double>(), image["height"].get<double>()};
  }
  const std::map<int, std::string> coco_names = {{1, "person"}, {2, "bicycle"}, {3, "car"}, {4, "motorcycle"},
                                                 {6, "bus"},    {8, "truck"}};
  std::map<std::string, std::string> files;
  for (const auto& p : preds) {
    const std::string stem = p["image_id"].get<std::string>();
    const std::string name = coco_names.at(p["category_id"].get<int>());
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) continue;  // a class the names file lacks cannot be written
    const auto [w, h] = sizes.at(stem);
    const auto& b = p["bbox"];
    char row[256];
    std::snprintf(row, sizeof row, "%d %.17g %.17g %.17g %.17g %.17g\n", static_cast<int>(it - names.begin()),
                  (b[0].get<double>() + b[2].get<double>() / 2) / w, (b[1].get<double>() + b[3].get<double>() / 2) / h,
                  b[2].get<double>() / w, b[3].get<double>() / h, p["score"].get<double>());
    files[stem] += row;
  }
  fs::create_directories(dir.path() / "pred");
  for (const auto& [stem, text] : files) dir.Write("pred/" + stem + ".txt", text);
  output.clear();
  ASSERT_EQ(RunAvdet("score --gt " + Quote(yolo + "/labels/test") + " --yolo-names " + Quote(yolo + "/classes.txt") +
                      " --pred " + Quote((dir.path() / "pred").string()) + " --classes car,bus,truck --format json",
                  &output),
            0)
      << output;
  const json from_yolo = json::parse(output);
  for (const char* key : {"AP@0.1", "AP@0.2", "AP@0.3"}) {
    EXPECT_NEAR(from_yolo["splits"]["full"][key].get<double>(), coco["splits"]["full"][key].get<double>(), 1e-9)
        << key;
  }
}

TEST(ScoreClasses, HelpNamesTheNewOptions) {
  std::string output;
  ASSERT_EQ(RunAvdet("score --help", &output), 0);
  for (const char* option : {"--classes", "--per-class", "--pred-categories", "--coco-summary", "--per-image",
                             "--yolo-names", "--images", "--full-curves", "0.5:0.95:0.05"}) {
    EXPECT_THAT(output, HasSubstr(option));
  }
}

}  // namespace
}  // namespace avdet
