// The error breakdown (metrics/errors.h): tidecv's figures on the
// conformance cases (tests/data/tide, discovered from the folder), each
// type on a hand-made image, static vehicles, and TIDE's sum rules as
// properties of random cases.
#include "avdet/metrics/errors.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include "avdet/pipelines/score.h"
#include "random_case.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<std::string> TideCases() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(testing::DataPath("tide"))) {
    if (fs::exists(entry.path() / "expected.json")) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class TideConformance : public ::testing::TestWithParam<std::string> {};

// Every figure of tidecv's summary, as fractions: within 1e-6 for one
// class; several classes within 5e-4 (docs/metrics.md: TIDE's mean is over
// classes with ground truth or predictions, the case leaves out those with
// predictions only, and TIDE's IoU is pycocotools' in float32).
TEST_P(TideConformance, EveryFigureIsTidecvs) {
  const fs::path dir = fs::path(testing::DataPath("tide")) / GetParam();
  std::ifstream in(dir / "expected.json");
  const json expected = json::parse(in);
  ScoreOptions o;
  o.gt_path = (dir / "gt.json").string();
  o.pred_path = (dir / "pred.json").string();
  o.errors = true;
  o.errors_iou = expected["pos_threshold"].get<double>();
  o.background_iou = expected["background_threshold"].get<double>();
  o.evaluation.center_distance_enabled = false;
  const GroundTruthSet gt = ReadGroundTruth(o.gt_path);
  o.per_class = gt.class_names.size() > 1;
  const double tolerance = o.per_class ? 5e-4 : 1e-6;
  const ScoreResult run = RunScore(o);
  ASSERT_EQ(run.errors.size(), 1u);
  const ErrorSummary& e = run.errors[0].mean;
  ASSERT_TRUE(e.defined);
  EXPECT_NEAR(e.ap, expected["ap"].get<double>() / 100, tolerance);
  const std::vector<std::pair<std::string, size_t>> main = {{"Cls", 0}, {"Loc", 1}, {"Both", 2},
                                                            {"Dupe", 3}, {"Bkg", 4}, {"Miss", 5}};
  for (const auto& [name, slot] : main) {
    EXPECT_NEAR(e.dap[slot], expected["main"][name].get<double>() / 100, tolerance) << name;
  }
  EXPECT_NEAR(e.dap[7], expected["special"]["FalsePos"].get<double>() / 100, tolerance);
  EXPECT_NEAR(e.dap[8], expected["special"]["FalseNeg"].get<double>() / 100, tolerance);
  EXPECT_EQ(e.dap[6], 0.0);  // no static vehicles given
}

INSTANTIATE_TEST_SUITE_P(Cases, TideConformance, ::testing::ValuesIn(TideCases()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

GroundTruthSet OneImage(const std::vector<Detection>& boxes, int images = 1) {
  std::vector<ImageInfo> infos;
  std::vector<std::vector<Detection>> per_image;
  for (int i = 0; i < images; ++i) {
    ImageInfo info;
    info.key = "s/img_" + std::to_string(i);
    info.scene = "s";
    infos.push_back(info);
    per_image.push_back(i == 0 ? boxes : std::vector<Detection>{});
  }
  GroundTruthSet gt;
  gt.class_names = {"car", "truck"};
  gt.Assign(infos, per_image);
  return gt;
}

Detection Box4(double x, double y, double w, double h, double score = 1, int32_t label = 0) {
  Detection d{Box{x, y, w, h}, score};
  d.label = label;
  return d;
}

// One image, one of each type; the figures by hand where they are short.
TEST(ErrorBreakdown, EachFalsePositiveTakesTheFirstTypeThatFits) {
  const GroundTruthSet gt = OneImage({Box4(0, 0, 100, 100, 1, 0), Box4(300, 0, 100, 100, 1, 1), Box4(600, 0, 100, 100, 1, 0)});
  PredictionSet preds = testing::Predictions({{
      Box4(0, 0, 100, 100, 0.9, 0),     // true positive of the first car
      Box4(2, 0, 100, 100, 0.8, 0),     // the same car again: duplicate
      Box4(300, 0, 100, 100, 0.7, 0),   // the truck called a car: classification
      Box4(650, 0, 100, 100, 0.6, 0),   // half on the last car: IoU 1/3 at t_f 0.5, localisation
      Box4(1000, 0, 50, 50, 0.5, 0),    // nothing there: background
      Box4(300, 50, 100, 100, 0.4, 0),  // half on the truck, wrong class: both
  }});
  preds.class_names = gt.class_names;
  ErrorOptions o;
  o.foreground_iou = 0.5;
  o.background_iou = 0.1;
  o.gt_class = {0, 1};
  o.pred_class = {0, 1};
  ErrorTypes types;
  const std::vector<uint32_t> all = {0};
  const ErrorBreakdown b = BreakDownErrors(preds, gt, all, o, {}, &types);
  ASSERT_EQ(types.prediction_types.size(), 6u);
  EXPECT_EQ(types.prediction_types[0], ErrorType::kNone);
  EXPECT_EQ(types.prediction_types[1], ErrorType::kDuplicate);
  EXPECT_EQ(types.prediction_types[2], ErrorType::kClassification);
  EXPECT_EQ(types.prediction_types[3], ErrorType::kLocalisation);
  EXPECT_EQ(types.prediction_types[4], ErrorType::kBackground);
  EXPECT_EQ(types.prediction_types[5], ErrorType::kBoth);
  // The truck and the last car are unmatched, but a fix accounts for each.
  EXPECT_EQ(types.gt_types[0], ErrorType::kNone);
  EXPECT_EQ(types.gt_types[1], ErrorType::kFalseNegative);
  EXPECT_EQ(types.gt_types[2], ErrorType::kFalseNegative);
  EXPECT_EQ(b.mean.counts[0] + b.mean.counts[1] + b.mean.counts[2] + b.mean.counts[3] + b.mean.counts[4], 5);
  EXPECT_EQ(b.mean.counts[5], 0);  // none missed
  EXPECT_EQ(b.mean.counts[8], 2);  // two false negatives
  // Two classes: car (2 GT, 1 TP then 5 FP: AP = mean of 1 at recall 0..0.5 = 51/101),
  // truck (1 GT, no prediction: 0); TIDE's mean over both.
  EXPECT_NEAR(b.mean.ap, (51.0 / 101 + 0) / 2, 1e-12);
  // Fixing the localisation error makes the last car a true positive at 0.6, the
  // car's ranking TP FP FP TP: precision 1 to recall 0.5, then 2/4 to 1.
  EXPECT_NEAR(b.mean.dap[1], (1.0 * 51 / 101 + 0.5 * 50 / 101) / 2 - b.mean.ap, 1e-12);
  // Fixing the classification error moves the prediction to the truck: its AP 1.
  EXPECT_GT(b.mean.dap[0], 0.0);
  ASSERT_EQ(b.classes.size(), 2u);
  EXPECT_NEAR(b.classes[1].dap[0], 1.0, 1e-12);
}

TEST(ErrorBreakdown, AFalsePositiveOnAStaticVehicleIsStaticAndItsFixRemovesIt) {
  const GroundTruthSet gt = OneImage({Box4(0, 0, 100, 100)}, 2);
  const PredictionSet preds = testing::Predictions({{Box4(0, 0, 100, 100, 0.5), Box4(500, 0, 80, 60, 0.9)},
                                                    {Box4(500, 0, 80, 60, 0.8), Box4(900, 0, 10, 10, 0.3)}});
  StaticBoxes statics;
  statics.boxes = {Box{505, 0, 80, 60}, Box{500, 0, 80, 60}};
  statics.offsets = {0, 1, 2};
  ErrorOptions o;
  ErrorTypes types;
  const std::vector<uint32_t> all = {0, 1};
  const ErrorBreakdown b = BreakDownErrors(preds, gt, all, o, statics, &types);
  EXPECT_EQ(types.prediction_types[0], ErrorType::kNone);
  EXPECT_EQ(types.prediction_types[1], ErrorType::kStatic);
  EXPECT_EQ(types.prediction_types[2], ErrorType::kStatic);      // an image with no ground truth but a parked car
  EXPECT_EQ(types.prediction_types[3], ErrorType::kBackground);  // nothing there
  EXPECT_EQ(types.static_hit, (std::vector<uint8_t>{1, 1}));
  EXPECT_EQ(b.mean.counts[6], 2);
  // The TP ranks after both static errors and before the background one: fixing
  // the static ones puts it first (AP 1).
  EXPECT_NEAR(b.mean.ap + b.mean.dap[6], 1.0, 1e-12);
  // Without static boxes the same predictions are background errors.
  const ErrorBreakdown plain = BreakDownErrors(preds, gt, all, o, {}, &types);
  EXPECT_EQ(types.prediction_types[1], ErrorType::kBackground);
  EXPECT_EQ(plain.mean.dap[6], 0.0);
  EXPECT_EQ(plain.mean.counts[4], 3);
  EXPECT_DOUBLE_EQ(plain.mean.ap, b.mean.ap);  // AP itself never changes
}

// A static box where a moving vehicle is: the moving vehicle is still found
// and a badly placed box on it is still a localisation error.
TEST(ErrorBreakdown, AStaticBoxOverAMovingVehicleLeavesItsTypes) {
  const GroundTruthSet gt = OneImage({Box4(0, 0, 100, 100)});
  const PredictionSet preds = testing::Predictions({{Box4(0, 0, 100, 100, 0.9), Box4(50, 0, 100, 100, 0.5)}});
  StaticBoxes statics;
  statics.boxes = {Box{0, 0, 100, 100}};
  statics.offsets = {0, 1};
  ErrorOptions o;
  o.foreground_iou = 0.5;
  o.background_iou = 0.1;
  ErrorTypes types;
  const std::vector<uint32_t> all = {0};
  const ErrorBreakdown b = BreakDownErrors(preds, gt, all, o, statics, &types);
  EXPECT_EQ(types.prediction_types[0], ErrorType::kNone);
  EXPECT_EQ(types.prediction_types[1], ErrorType::kLocalisation);
  EXPECT_EQ(b.mean.true_positives, 1);
  EXPECT_EQ(b.mean.counts[6], 0);
}

TEST(ErrorBreakdown, NothingInTheSplitIsUndefinedAndNoPredictionsMissesEverything) {
  const GroundTruthSet gt = OneImage({Box4(0, 0, 10, 10)}, 2);
  const PredictionSet none = testing::Predictions({{}, {}});
  ErrorOptions o;
  const std::vector<uint32_t> empty_image = {1}, both = {0, 1};
  const ErrorBreakdown nothing = BreakDownErrors(none, gt, empty_image, o);
  EXPECT_FALSE(nothing.mean.defined);
  EXPECT_EQ(nothing.mean.ap, 0.0);
  const ErrorBreakdown missed = BreakDownErrors(none, gt, both, o);
  EXPECT_TRUE(missed.mean.defined);
  EXPECT_EQ(missed.mean.ap, 0.0);
  EXPECT_EQ(missed.mean.counts[5], 1);
  EXPECT_EQ(missed.mean.dap[5], 0.0);  // the class left empty drops out of the mean
  ErrorOptions bad;
  bad.background_iou = 0.5;
  bad.foreground_iou = 0.3;
  EXPECT_THROW(BreakDownErrors(none, gt, both, bad), std::invalid_argument);
}

// TIDE's rules on random cases: no fix lowers AP (the special fixes
// included: precision 1, or the misses gone, never cost a ranking
// anything), no single fix passes AP 1, the counts add up, and the figures
// are the same on any number of threads.
TEST(ErrorBreakdown, SumRulesHoldOnRandomCases) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const testing::RandomCase c = testing::MakeRandomCase(30, seed);
    GroundTruthSet gt;
    gt.Assign(c.images, c.gt);
    const PredictionSet preds = testing::Predictions(c.pred);
    std::vector<uint32_t> all(gt.NumImages());
    std::iota(all.begin(), all.end(), 0u);
    ErrorOptions o;
    o.foreground_iou = 0.3 + 0.4 * static_cast<double>(seed % 3) / 2;
    o.background_iou = o.foreground_iou / 3;
    const ErrorBreakdown b = BreakDownErrors(preds, gt, all, o);
    o.num_threads = 3;
    const ErrorBreakdown threaded = BreakDownErrors(preds, gt, all, o);
    if (!b.mean.defined) continue;
    for (size_t k = 0; k < 9; ++k) {
      EXPECT_GE(b.mean.dap[k], -1e-12) << "seed " << seed << ", " << kErrorSlotNames[k];
      EXPECT_LE(b.mean.ap + b.mean.dap[k], 1.0 + 1e-12) << "seed " << seed << ", " << kErrorSlotNames[k];
      EXPECT_EQ(b.mean.dap[k], threaded.mean.dap[k]);
    }
    int64_t fp = 0;
    for (size_t k = 0; k < 7; ++k) {
      if (k != 5) fp += b.mean.counts[k];
    }
    EXPECT_EQ(fp, b.mean.counts[7]);
    EXPECT_EQ(b.mean.true_positives + b.mean.counts[7], b.mean.predictions);
    EXPECT_EQ(b.mean.true_positives + b.mean.counts[8], b.mean.ground_truths);
    EXPECT_LE(b.mean.counts[5], b.mean.counts[8]);
    // The image that costs the most, fixed alone, gains no more than every error fixed.
    const std::vector<double> lost = ApLostPerImage(preds, gt, all, o);
    for (double l : lost) EXPECT_LE(b.mean.ap + l, 1.0 + 1e-12);
  }
}

}  // namespace
}  // namespace avdet
