// The conformance cases (tests/data/conformance, copied from the project's
// reference set): every figure must agree with pycocotools' COCOeval and a
// VOC devkit evaluator, AP to 1e-9 and CD to 1e-6, from COCO and from VOC
// ground truth alike.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "avdet/io/coco_reader.h"
#include "avdet/io/voc_reader.h"
#include "avdet/metrics/evaluation.h"
#include "test_util.h"

namespace avdet {
namespace {

using nlohmann::json;


struct Source {
  std::string name;
  GroundTruthSet gt;
  PredictionSet preds;
};

std::vector<Source> LoadSources(const std::string& dir) {
  std::vector<Source> out;
  {
    GroundTruthSet gt = ReadCocoGroundTruth(dir + "/gt_coco.json");
    PredictionSet p = ReadCocoResults(dir + "/pred.json", gt);
    out.push_back({"coco", std::move(gt), std::move(p)});
  }
  {
    GroundTruthSet gt = ReadVocDirectory(dir + "/voc");
    PredictionSet p = ReadCocoResults(dir + "/pred_keys.json", gt);
    out.push_back({"voc", std::move(gt), std::move(p)});
  }
  return out;
}

EvaluationResult Score(const Source& s, Protocol protocol, int max_dets, double min_score,
                     std::vector<double> thresholds) {
  EvaluationOptions options;
  options.protocol = protocol;
  options.max_dets = max_dets;
  options.iou_thresholds = std::move(thresholds);
  options.center_distance.min_score = min_score;
  return Evaluate(s.preds, s.gt, {FullSplit()}, options);
}

void ExpectAp(const json& expected, const std::optional<double>& actual, double tol,
              const std::string& what) {
  if (expected.is_null()) {
    EXPECT_FALSE(actual.has_value()) << what;
  } else {
    ASSERT_TRUE(actual.has_value()) << what;
    EXPECT_NEAR(*actual, expected.get<double>(), tol) << what;
  }
}

// Every folder of tests/data/conformance with an expected.json, by name.
std::vector<std::string> ConformanceCases() {
  std::vector<std::string> cases;
  for (const auto& entry : std::filesystem::directory_iterator(testing::DataPath("conformance"))) {
    if (entry.is_directory() && std::filesystem::exists(entry.path() / "expected.json")) {
      cases.push_back(entry.path().filename().string());
    }
  }
  std::sort(cases.begin(), cases.end());
  return cases;
}

class ConformanceCase : public ::testing::TestWithParam<std::string> {};

TEST_P(ConformanceCase, AgreesWithReferenceEvaluators) {
  const std::string dir = testing::DataPath("conformance/" + GetParam());
  const json expected = testing::ReadJsonFile(dir + "/expected.json");
  const std::vector<double> thresholds = {0.1, 0.2, 0.3};

  for (const Source& s : LoadSources(dir)) {
    SCOPED_TRACE("ground truth from " + s.name);
    EXPECT_EQ(s.gt.NumImages(), expected["n_images"].get<size_t>());
    EXPECT_EQ(s.gt.NumBoxes(), expected["n_gt"].get<size_t>());
    EXPECT_EQ(s.preds.NumBoxes(), expected["n_pred"].get<size_t>());

    const auto coco = Score(s, Protocol::kCoco, 100, 0.5, thresholds).splits.at(0);
    const auto coco_all = Score(s, Protocol::kCoco, 0, 0.5, thresholds).splits.at(0);
    const auto voc = Score(s, Protocol::kVoc, 100, 0.5, thresholds).splits.at(0);
    const auto voc11 = Score(s, Protocol::kVoc11, 100, 0.5, thresholds).splits.at(0);
    for (size_t t = 0; t < thresholds.size(); ++t) {
      const json& e = expected["by_iou"][std::array{"0.1", "0.2", "0.3"}[t]];
      const std::string at = " at IoU " + std::to_string(thresholds[t]);
      ExpectAp(e["coco"]["AP"], coco.ap[t].ap, 1e-9, "coco AP" + at);
      ExpectAp(e["coco"]["max_recall"], coco.ap[t].max_recall, 1e-12, "coco max recall" + at);
      ExpectAp(e["coco"]["AP_maxDets_unlimited"], coco_all.ap[t].ap, 1e-9,
               "coco AP, maxDets unlimited" + at);
      // The reference counts TP and FP over every prediction (no maxDets).
      EXPECT_EQ(coco_all.ap[t].tp, e["coco"]["TP"].get<int64_t>()) << "coco TP" << at;
      EXPECT_EQ(coco_all.ap[t].fp, e["coco"]["FP"].get<int64_t>()) << "coco FP" << at;
      ExpectAp(e["voc"]["AP"], voc.ap[t].ap, 1e-9, "voc AP" + at);
      ExpectAp(e["voc11"]["AP"], voc11.ap[t].ap, 1e-9, "voc11 AP" + at);
      if (!e["voc"]["TP"].is_null()) {
        EXPECT_EQ(voc.ap[t].tp, static_cast<int64_t>(e["voc"]["TP"].get<double>())) << at;
        EXPECT_EQ(voc.ap[t].fp, static_cast<int64_t>(e["voc"]["FP"].get<double>())) << at;
      }
      EXPECT_EQ(voc.ap[t].num_positives, e["voc"]["npos"].get<int64_t>()) << at;
    }
    for (const auto& [key, min_score] : {std::pair{"min_score_0", 0.0}, {"min_score_0.5", 0.5}}) {
      SCOPED_TRACE(key);
      const json& e = expected["cd"][key];
      const auto cd = Score(s, Protocol::kCoco, 100, min_score, thresholds).splits.at(0);
      ExpectAp(e["CD"], cd.center_distance.cd, 1e-6, "CD");
      ExpectAp(e["mean_over_pairs"], cd.center_distance.mean_over_pairs, 1e-6, "CD pairs");
      EXPECT_EQ(cd.center_distance.images_with_both, e["images"].get<int64_t>());
      EXPECT_EQ(cd.center_distance.pairs, e["pairs"].get<int64_t>());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, ConformanceCase, ::testing::ValuesIn(ConformanceCases()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// The 21 cases copied from ../shared/conformance, and any added since.
TEST(ConformanceCases, AllAreDiscovered) { EXPECT_GE(ConformanceCases().size(), 21u); }

// The published sample of review_object_detection_metrics: VOC semantics at
// four thresholds, and pycocotools on the same data.
TEST(PublishedSample, PadillaSampleAgrees) {
  const std::string dir = testing::DataPath("published/padilla_sample");
  const json expected = testing::ReadJsonFile(dir + "/expected.json");
  const std::vector<double> thresholds = {0.1, 0.3, 0.5, 0.75};
  const std::vector<std::string> names = {"0.1", "0.3", "0.5", "0.75"};
  for (const Source& s : LoadSources(dir)) {
    SCOPED_TRACE("ground truth from " + s.name);
    const auto voc = Score(s, Protocol::kVoc, 100, 0.5, thresholds).splits.at(0);
    const auto voc11 = Score(s, Protocol::kVoc11, 100, 0.5, thresholds).splits.at(0);
    const auto coco = Score(s, Protocol::kCoco, 100, 0.5, thresholds).splits.at(0);
    for (size_t t = 0; t < thresholds.size(); ++t) {
      const json& run = expected["voc_reference_run"][names[t]];
      const json& published = expected["voc_published"][names[t]];
      ExpectAp(run["AP"], voc.ap[t].ap, 1e-9, "voc AP at " + names[t]);
      ExpectAp(run["AP11"], voc11.ap[t].ap, 1e-9, "voc11 AP at " + names[t]);
      ExpectAp(published["AP"], voc.ap[t].ap, 1e-9, "published voc AP at " + names[t]);
      ExpectAp(published["AP11"], voc11.ap[t].ap, 1e-9, "published voc11 AP at " + names[t]);
      ExpectAp(expected["coco_pycocotools"][names[t]], coco.ap[t].ap, 1e-9,
               "coco AP at " + names[t]);
    }
  }
}

}  // namespace
}  // namespace avdet
