// ScoreSets and IncrementalScore: scoring sets in memory, and image by image
// with the same figures as the whole set at once.
#include "avdet/pipelines/score.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/report/score_report.h"
#include "metrics/random_case.h"

namespace avdet {
namespace {

using ::testing::HasSubstr;

const std::vector<std::string> kNames = {"bus", "car", "truck"};

// The random case with scores rounded to two decimals (ties across images)
// and classes; "truck" appears only from image `truck_from` on.
testing::RandomCase LabelledCase(size_t n, uint64_t seed, size_t truck_from) {
  testing::RandomCase c = testing::MakeRandomCase(n, seed);
  std::mt19937_64 rng(seed + 1);
  for (size_t i = 0; i < n; ++i) {
    const int32_t classes = i < truck_from ? 2 : 3;
    for (Detection& d : c.gt[i]) d.label = static_cast<int32_t>(rng() % classes);
    for (Detection& d : c.pred[i]) {
      d.label = static_cast<int32_t>(rng() % classes);
      d.score = std::round(d.score * 100) / 100;
    }
  }
  return c;
}

std::string Report(const ScoreResult& run, const ScoreOptions& options) {
  return ScoreReportJson(run.result, InputsOf(run, options), {}, &run).dump();
}

ScoreResult Batch(const testing::RandomCase& c, const ScoreOptions& options, const std::vector<Split>& splits) {
  auto gt = std::make_shared<GroundTruthSet>();
  gt->Assign(c.images, c.gt);
  gt->class_names = kNames;
  PredictionSet preds = testing::Predictions(c.pred);
  preds.class_names = kNames;
  preds.num_read = preds.NumBoxes();
  return ScoreSets(gt, preds, splits, options);
}

ScoreResult Incremental(const testing::RandomCase& c, const ScoreOptions& options, const std::vector<Split>& splits) {
  IncrementalScore score(options, splits);
  for (size_t i = 0; i < c.images.size(); ++i) score.Add(c.images[i], c.gt[i], kNames, c.pred[i], kNames);
  EXPECT_EQ(score.NumImages(), c.images.size());
  return score.Result(kNames);
}

std::vector<Split> SceneSplits() {
  return {Split{"full", {"*"}}, Split{"dynamic", {"handheld*"}}};
}

class IncrementalScoreTest : public ::testing::TestWithParam<Protocol> {};

TEST_P(IncrementalScoreTest, EqualsTheWholeSetPooled) {
  const testing::RandomCase c = LabelledCase(1500, 11, 700);
  ScoreOptions options;
  options.evaluation.protocol = GetParam();
  const ScoreResult batch = Batch(c, options, SceneSplits());
  const ScoreResult incremental = Incremental(c, options, SceneSplits());
  ASSERT_TRUE(batch.result.splits[0].ap[0].ap.has_value());
  EXPECT_EQ(Report(incremental, options), Report(batch, options));
}

TEST_P(IncrementalScoreTest, EqualsTheWholeSetForSelectedAndPerClass) {
  const testing::RandomCase c = LabelledCase(1200, 12, 600);
  ScoreOptions selected;
  selected.evaluation.protocol = GetParam();
  selected.classes = {"car", "truck"};
  EXPECT_EQ(Report(Incremental(c, selected, SceneSplits()), selected),
            Report(Batch(c, selected, SceneSplits()), selected));
  ScoreOptions per_class = selected;
  per_class.classes.clear();
  per_class.per_class = true;
  const ScoreResult batch = Batch(c, per_class, SceneSplits());
  ASSERT_EQ(batch.classes.size(), 3u);  // "truck" first seen at image 600
  EXPECT_EQ(Report(Incremental(c, per_class, SceneSplits()), per_class), Report(batch, per_class));
}

INSTANTIATE_TEST_SUITE_P(Protocols, IncrementalScoreTest,
                         ::testing::Values(Protocol::kCoco, Protocol::kVoc, Protocol::kVoc11));

TEST(IncrementalScore, RefusesWhatItCannotDo) {
  ScoreOptions options;
  options.coco_summary = true;
  EXPECT_THROW(IncrementalScore(options, {}), std::invalid_argument);
  options.coco_summary = false;
  IncrementalScore score(options, {});
  ImageInfo image;
  image.key = "a/img_1";
  score.Add(image, {}, {}, {}, {});
  try {
    score.Add(image, {}, {}, {}, {});
    FAIL() << "an image added twice";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("a/img_1"));
  }
  Detection labelled;
  labelled.label = 3;
  image.key = "a/img_2";
  EXPECT_THROW(score.Add(image, {labelled}, {"car"}, {}, {}), std::invalid_argument);

  ScoreOptions selected;
  selected.classes = {"lorry"};
  IncrementalScore named(selected, {});
  labelled.label = 0;
  named.Add(image, {labelled}, {"car"}, {}, {});
  EXPECT_THROW(named.Result(), InputError);
  Detection unlabelled;
  image.key = "a/img_3";
  EXPECT_THROW(named.Add(image, {unlabelled}, {}, {}, {}), InputError);
}

TEST(ScoreSets, NamesTheInputsInItsMessages) {
  ScoreOptions options;
  options.gt_path = "gt";
  options.pred_path = "predictions";
  options.classes = {"lorry"};
  const testing::RandomCase c = LabelledCase(20, 3, 10);
  try {
    Batch(c, options, {FullSplit()});
    FAIL() << "a class neither side has";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("gt: --classes: no ground-truth box or prediction has the class \"lorry\""));
    EXPECT_THAT(e.what(), HasSubstr("the predictions (predictions, named by their class names)"));
  }
}

TEST(ScoreSets, BoundsTheBoxesOfOneImageBeforeMatching) {
  testing::RandomCase c = testing::MakeRandomCase(3, 4);
  c.pred[1].assign(kMaxBoxesPerImage + 1, Detection{Box{1, 2, 3, 4}, 0.5});
  ScoreOptions options;
  options.gt_path = "gt.json";
  options.pred_path = "pred.json";
  try {
    Batch(c, options, {FullSplit()});
    FAIL() << "10,001 predictions in one image were evaluated";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("pred.json: image \"" + c.images[1].key + "\": 10001 predictions in one image"));
  }
  GroundTruthSet gt;
  gt.Assign(c.images, c.gt);
  EXPECT_THROW(EvaluateImages(testing::Predictions(c.pred), gt, EvaluationOptions{}), std::length_error);
  c.pred[1].clear();
  c.gt[2].assign(kMaxBoxesPerImage, Detection{Box{1, 2, 3, 4}});  // at the bound: evaluated
  EXPECT_NO_THROW(Batch(c, options, {FullSplit()}));
  IncrementalScore score(options, {});
  ImageInfo image;
  image.key = "crowded";
  EXPECT_THROW(score.Add(image, std::vector<Detection>(kMaxBoxesPerImage + 1), {}, {}, {}), InputError);
}

}  // namespace
}  // namespace avdet
