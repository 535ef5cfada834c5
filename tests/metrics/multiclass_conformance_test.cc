// The multi-class conformance cases (tests/data/multiclass, copied from the
// project's reference set): pooled class selections, per-class figures,
// prediction category sources, COCO's twelve-figure summary, the
// 0.5:0.95:0.05 range, the image-key rules and YOLO labels, every figure
// held to pycocotools' to 1e-9 from every ground-truth form a case lists.
// Cases are discovered from the data folder, so a new one is tested as
// soon as it is copied in.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "avdet/pipelines/score.h"
#include "avdet/report/score_report.h"
#include "test_util.h"

namespace avdet {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;


std::vector<std::string> MulticlassCases() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(testing::DataPath("multiclass"))) {
    if (fs::exists(entry.path() / "expected.json")) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The command-line flags of an entry, as `avdet score` reads them.
ScoreOptions OptionsFor(const std::string& dir, const json& form, const json& args) {
  ScoreOptions o;
  o.gt_path = dir + "/" + form["gt"].get<std::string>();
  o.pred_path = dir + "/" + form["pred"].get<std::string>();
  std::vector<std::string> all;
  for (const auto& a : form["args"]) all.push_back(a.get<std::string>());
  for (const auto& a : args) all.push_back(a.get<std::string>());
  for (size_t k = 0; k < all.size(); ++k) {
    const std::string& flag = all[k];
    auto value = [&] { return all.at(++k); };
    if (flag == "--iou") {
      o.evaluation.iou_thresholds = ParseIouThresholds(value());
    } else if (flag == "--classes") {
      std::stringstream names(value());
      for (std::string name; std::getline(names, name, ',');) o.classes.push_back(name);
    } else if (flag == "--per-class") {
      o.per_class = true;
    } else if (flag == "--coco-summary") {
      o.coco_summary = true;
    } else if (flag == "--pred-categories") {
      const std::string v = value();
      const bool named = v == "gt" || v == "coco" || v == "coco80" || v == "ultralytics" || v == "yolov5";
      const size_t colon = v.find(':');
      if (named) {
        o.pred_categories = v;
      } else if (colon != std::string::npos && (v.substr(0, colon) == "ultralytics" || v.substr(0, colon) == "yolov5")) {
        o.pred_categories = v.substr(0, colon + 1) + dir + "/" + v.substr(colon + 1);
      } else {
        o.pred_categories = dir + "/" + v;
      }
    } else if (flag == "--yolo-names") {
      o.gt_read.yolo_names = dir + "/" + value();
    } else {
      ADD_FAILURE() << "unknown flag " << flag;
    }
  }
  return o;
}

void ExpectFigure(const json& expected, const json& actual, const std::string& what) {
  if (expected.is_null()) {
    EXPECT_TRUE(actual.is_null()) << what << ": expected null, got " << actual;
  } else {
    ASSERT_TRUE(actual.is_number()) << what << ": expected " << expected << ", got " << actual;
    EXPECT_NEAR(actual.get<double>(), expected.get<double>(), 1e-9) << what;
  }
}

// Every AP@ key, the counts and the summary of `expected` in `actual`.
void ExpectFigures(const json& expected, const json& actual, const std::string& what) {
  for (auto it = expected.begin(); it != expected.end(); ++it) {
    if (it.key().rfind("AP@", 0) == 0) ExpectFigure(it.value(), actual[it.key()], what + " " + it.key());
  }
  if (expected.contains("gt_boxes")) {
    EXPECT_EQ(actual["gt_boxes"], expected["gt_boxes"]) << what;
  }
  if (expected.contains("predictions")) {
    EXPECT_EQ(actual["predictions"], expected["predictions"]) << what;
  }
  if (expected.contains("coco_summary")) {
    ASSERT_TRUE(actual.contains("coco_summary")) << what;
    for (auto it = expected["coco_summary"].begin(); it != expected["coco_summary"].end(); ++it) {
      ExpectFigure(it.value(), actual["coco_summary"][it.key()], what + " summary " + it.key());
    }
  }
}

class MulticlassCase : public ::testing::TestWithParam<std::string> {};

TEST_P(MulticlassCase, AgreesWithPycocotools) {
  const std::string dir = testing::DataPath("multiclass/" + GetParam());
  const json expected = testing::ReadJsonFile(dir + "/expected.json");
  ASSERT_FALSE(expected["ground_truth_forms"].empty());
  for (const json& form : expected["ground_truth_forms"]) {
    for (auto entry = expected["results"].begin(); entry != expected["results"].end(); ++entry) {
      const std::string what = form["gt"].get<std::string>() + " + " + form["pred"].get<std::string>() + " " +
                               form["args"].dump() + ": " + entry.key();
      SCOPED_TRACE(what);
      const json& e = entry.value();
      const ScoreOptions options = OptionsFor(dir, form, e["args"]);
      const ScoreResult run = RunScore(options);
      // The thresholds are numpy's exact doubles.
      ASSERT_EQ(run.result.options.iou_thresholds.size(), e["iou_thresholds"].size());
      for (size_t t = 0; t < e["iou_thresholds"].size(); ++t) {
        EXPECT_EQ(run.result.options.iou_thresholds[t], e["iou_thresholds"][t].get<double>());
      }
      const json report = ScoreReportJson(run.result, InputsOf(run, options), {}, &run);
      const json& full = report["splits"]["full"];
      ExpectFigures(e, full, what);
      if (e.contains("details")) {
        for (auto d = e["details"].begin(); d != e["details"].end(); ++d) {
          const json& detail = full["details"]["ap"][d.key()];
          EXPECT_EQ(detail["TP"], d.value()["TP"]) << d.key();
          EXPECT_EQ(detail["FP"], d.value()["FP"]) << d.key();
          ExpectFigure(d.value()["max_recall"], detail["max_recall"], "max recall " + d.key());
        }
      }
      if (e.contains("classes")) {
        ASSERT_EQ(full["classes"].size(), e["classes"].size());
        for (auto c = e["classes"].begin(); c != e["classes"].end(); ++c) {
          ASSERT_TRUE(full["classes"].contains(c.key())) << c.key();
          ExpectFigures(c.value(), full["classes"][c.key()], what + " class " + c.key());
        }
        std::vector<std::string> want = e["without_gt"], got = full["without_gt"];
        std::sort(want.begin(), want.end());
        std::sort(got.begin(), got.end());
        EXPECT_EQ(got, want);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, MulticlassCase, ::testing::ValuesIn(MulticlassCases()),
                         [](const auto& info) { return info.param; });

TEST(MulticlassCases, AllAreDiscovered) { EXPECT_GE(MulticlassCases().size(), 14u); }

}  // namespace
}  // namespace avdet
