#include "avdet/metrics/matching.h"

#include <gtest/gtest.h>

#include "avdet/metrics/iou.h"

namespace avdet {
namespace {

Detection Gt(Box b, bool ignore = false, bool crowd = false) { return Detection{b, 1.0, ignore, crowd}; }
Detection Pred(Box b, double score) { return Detection{b, score, false, false}; }

// Outcomes at one threshold, one per prediction.
struct Outcomes {
  std::vector<MatchOutcome> v;
  int num_positives;
  MatchOutcome at(size_t /*threshold 0*/, size_t d) const { return v[d]; }
};

Outcomes RunCoco(const std::vector<Detection>& preds, const std::vector<Detection>& gts,
                 double t) {
  Matrix iou;
  IouMatrix(preds, gts, IouConvention::kContinuous, &iou);
  Outcomes m{{}, CountPositives(gts)};
  const std::vector<double> thresholds = {t};
  MatchCoco(iou, preds, gts, thresholds, &m.v);
  return m;
}

Outcomes RunVoc(const std::vector<Detection>& preds, const std::vector<Detection>& gts,
                double t) {
  Matrix iou;
  IouMatrix(preds, gts, IouConvention::kPlusOne, &iou);
  Outcomes m{{}, CountPositives(gts)};
  const std::vector<double> thresholds = {t};
  MatchVoc(iou, gts, thresholds, &m.v);
  return m;
}

TEST(MatchCoco, DuplicateIsFalsePositive) {
  const std::vector<Detection> gts = {Gt({0, 0, 10, 10})};
  const auto m = RunCoco({Pred({0, 0, 10, 10}, 0.9), Pred({0, 0, 10, 10}, 0.8)}, gts, 0.5);
  EXPECT_EQ(m.at(0, 0), MatchOutcome::kTruePositive);
  EXPECT_EQ(m.at(0, 1), MatchOutcome::kFalsePositive);
  EXPECT_EQ(m.num_positives, 1);
}

TEST(MatchCoco, TakenBestFallsBackToNextAboveThreshold) {
  // gt0 and gt1 overlap the second prediction; gt0 is taken by the first,
  // so the second goes to gt1 (COCO), unlike VOC where it is a FP.
  const std::vector<Detection> gts = {Gt({0, 0, 10, 10}), Gt({4, 0, 10, 10})};
  const std::vector<Detection> preds = {Pred({0, 0, 10, 10}, 0.9), Pred({1, 0, 10, 10}, 0.8)};
  const auto coco = RunCoco(preds, gts, 0.3);
  EXPECT_EQ(coco.at(0, 1), MatchOutcome::kTruePositive);
  const auto voc = RunVoc(preds, gts, 0.3);
  EXPECT_EQ(voc.at(0, 1), MatchOutcome::kFalsePositive);
}

TEST(MatchCoco, EqualIouLastGroundTruthWinsVocFirst) {
  // A prediction straddling two ground truths symmetrically, followed by a
  // prediction that only overlaps the first one.
  const std::vector<Detection> gts = {Gt({0, 0, 10, 10}), Gt({10, 0, 10, 10})};
  const std::vector<Detection> preds = {Pred({5, 0, 10, 10}, 0.9), Pred({0, 0, 10, 10}, 0.8)};
  // COCO: the first prediction takes gt1 (last of equal IoU 1/3), the
  // second then takes gt0: two TPs.
  const auto coco = RunCoco(preds, gts, 0.3);
  EXPECT_EQ(coco.at(0, 0), MatchOutcome::kTruePositive);
  EXPECT_EQ(coco.at(0, 1), MatchOutcome::kTruePositive);
  // VOC (+1): the first takes gt0 (first of equal IoUs), the second's best is
  // gt0, taken: FP.
  const auto voc = RunVoc(preds, gts, 0.3);
  EXPECT_EQ(voc.at(0, 0), MatchOutcome::kTruePositive);
  EXPECT_EQ(voc.at(0, 1), MatchOutcome::kFalsePositive);
}

TEST(MatchCoco, CrowdAbsorbsSeveralPredictions) {
  const std::vector<Detection> gts = {Gt({0, 0, 100, 100}, true, true)};
  const auto m = RunCoco({Pred({0, 0, 10, 10}, 0.9), Pred({50, 50, 10, 10}, 0.8)}, gts, 0.5);
  EXPECT_EQ(m.at(0, 0), MatchOutcome::kIgnored);
  EXPECT_EQ(m.at(0, 1), MatchOutcome::kIgnored);
  EXPECT_EQ(m.num_positives, 0);
}

TEST(MatchCoco, RegularMatchPreferredOverIgnored) {
  // The ignored gt overlaps more, but non-ignored ground truths are visited
  // first and a regular match stops the search.
  const std::vector<Detection> gts = {Gt({0, 0, 10, 10}, true), Gt({2, 0, 10, 10})};
  const auto m = RunCoco({Pred({0, 0, 10, 10}, 0.9)}, gts, 0.5);
  EXPECT_EQ(m.at(0, 0), MatchOutcome::kTruePositive);
}

TEST(MatchCoco, ThresholdIsInclusive) {
  // IoU exactly 0.1 (10 / 100) matches at t = 0.1.
  const auto m = RunCoco({Pred({0, 0, 10, 1}, 0.9)}, {Gt({0, 0, 100, 1})}, 0.1);
  EXPECT_EQ(m.at(0, 0), MatchOutcome::kTruePositive);
}

TEST(MatchCoco, NoGroundTruthAllFalsePositives) {
  const auto m = RunCoco({Pred({0, 0, 10, 10}, 0.9), Pred({5, 5, 0, 0}, 0.1)}, {}, 0.1);
  EXPECT_EQ(m.at(0, 0), MatchOutcome::kFalsePositive);
  EXPECT_EQ(m.at(0, 1), MatchOutcome::kFalsePositive);
}

TEST(MatchCoco, SeveralThresholdsRowMajor) {
  // IoU 0.5 (5 x 10 of 10 x 10 overlap, union 150 -> 1/3)... use IoU = 1/3:
  // a TP at 0.3, a FP at 0.5.
  const std::vector<Detection> preds = {Pred({5, 0, 10, 10}, 0.9)};
  const std::vector<Detection> gts = {Gt({0, 0, 10, 10})};
  Matrix iou;
  IouMatrix(preds, gts, IouConvention::kContinuous, &iou);
  std::vector<MatchOutcome> outcomes;
  const std::vector<double> thresholds = {0.3, 0.5};
  MatchCoco(iou, preds, gts, thresholds, &outcomes);
  EXPECT_EQ(outcomes, (std::vector<MatchOutcome>{MatchOutcome::kTruePositive,
                                                 MatchOutcome::kFalsePositive}));
}

TEST(MatchTable, AppendKeepsImagesAndOffsets) {
  MatchTable a(2), b(2);
  const std::vector<double> s1 = {0.9, 0.5};
  const std::vector<uint32_t> f1 = {0, 1};
  const std::vector<MatchOutcome> o1 = {MatchOutcome::kTruePositive, MatchOutcome::kFalsePositive,
                                        MatchOutcome::kFalsePositive, MatchOutcome::kIgnored};
  a.AddImage(s1, f1, o1, 1);
  const std::vector<double> s2 = {0.7};
  const std::vector<uint32_t> f2 = {2};
  const std::vector<MatchOutcome> o2 = {MatchOutcome::kTruePositive, MatchOutcome::kTruePositive};
  b.AddImage(s2, f2, o2, 3);
  a.Append(b);
  ASSERT_EQ(a.NumImages(), 2u);
  EXPECT_EQ(a.NumPredictions(), 3u);
  EXPECT_EQ(a.Begin(1), 2u);
  EXPECT_EQ(a.End(1), 3u);
  EXPECT_EQ(a.ImageOf(2), 1u);
  EXPECT_EQ(a.NumPositives(1), 3);
  EXPECT_EQ(a.Outcome(1, 1), MatchOutcome::kIgnored);  // threshold 1, image 0's second
  EXPECT_EQ(a.Outcome(1, 2), MatchOutcome::kTruePositive);
  EXPECT_EQ(a.FileOrder(2), 2u);
}

TEST(MatchVoc, DifficultIsIgnoredRepeatedly) {
  const std::vector<Detection> gts = {Gt({0, 0, 10, 10}, true)};
  const auto m = RunVoc({Pred({0, 0, 10, 10}, 0.9), Pred({0, 0, 10, 10}, 0.8)}, gts, 0.5);
  EXPECT_EQ(m.at(0, 0), MatchOutcome::kIgnored);
  EXPECT_EQ(m.at(0, 1), MatchOutcome::kIgnored);
  EXPECT_EQ(m.num_positives, 0);
}

}  // namespace
}  // namespace avdet
