#include "avdet/metrics/average_precision.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <random>
#include <numeric>
#include <cmath>
#include <algorithm>

#include "test_util.h"

namespace avdet {
namespace {

// One image's record at one threshold from a TP/FP/ignored string like "TFI".
struct Image {
  std::vector<double> scores;
  std::string outcomes;
  int positives;
  uint32_t first_file_index = 0;
};

std::vector<ApResult> Compute(const std::vector<Image>& images, Protocol p) {
  MatchTable table(1);
  for (const Image& image : images) {
    std::vector<uint32_t> file_order;
    std::vector<MatchOutcome> outcomes;
    for (size_t i = 0; i < image.scores.size(); ++i) {
      file_order.push_back(image.first_file_index + static_cast<uint32_t>(i));
      outcomes.push_back(image.outcomes[i] == 'T'   ? MatchOutcome::kTruePositive
                         : image.outcomes[i] == 'I' ? MatchOutcome::kIgnored
                                                    : MatchOutcome::kFalsePositive);
    }
    table.AddImage(image.scores, file_order, outcomes, image.positives);
  }
  const std::vector<double> thresholds = {0.5};
  const std::vector<uint32_t> pooled = PooledOrder(table, p);
  return ComputeAveragePrecision(table, pooled, {}, thresholds, AveragePrecisionOptions{p, true});
}

// review_object_detection_metrics' worked example (README): 12 positives,
// 12 detections; published AP in percent with two decimals.
TEST(Integration, PublishedToyTables) {
  std::ifstream in(testing::DataPath("published/toy_pr_tables.json"));
  const nlohmann::json toy = nlohmann::json::parse(in);
  const double npos = toy["npos"].get<double>();
  for (const std::string t : {"0.5", "0.75"}) {
    const std::vector<int> tp = toy["tp_at_" + t].get<std::vector<int>>();
    std::vector<double> recall, precision;
    double cum = 0;
    for (size_t k = 0; k < tp.size(); ++k) {
      cum += tp[k];
      recall.push_back(cum / npos);
      precision.push_back(cum / static_cast<double>(k + 1));
    }
    EXPECT_NEAR(VocAllPointAp(recall, precision), toy["expected"][t]["AP_all_point"], 5e-5) << t;
    EXPECT_NEAR(Voc11PointAp(recall, precision), toy["expected"][t]["AP_11_point"], 5e-5) << t;
  }
}

TEST(Integration, PerfectDetectorIsOne) {
  // Two positives found by the first two detections: recall 0.5, 1; precision 1, 1.
  const std::vector<double> r = {0.5, 1.0}, p = {1.0, 1.0};
  EXPECT_DOUBLE_EQ(VocAllPointAp(r, p), 1.0);
  EXPECT_DOUBLE_EQ(Voc11PointAp(r, p), 1.0);
  EXPECT_DOUBLE_EQ(CocoInterpolatedAp(r, p), 1.0);
}

TEST(Integration, HalfRecall) {
  // One of two positives at precision 1: all-point AP = 0.5 * 1;
  // 11-point: r = 0..0.5 (6 points) at 1 -> 6/11; 101-point: 51/101.
  const std::vector<double> r = {0.5}, p = {1.0};
  EXPECT_DOUBLE_EQ(VocAllPointAp(r, p), 0.5);
  EXPECT_DOUBLE_EQ(Voc11PointAp(r, p), 6.0 / 11.0);
  EXPECT_DOUBLE_EQ(CocoInterpolatedAp(r, p), 51.0 / 101.0);
}

TEST(AveragePrecision, CocoPrecisionCarriesEpsilon) {
  // A lone true positive: pycocotools' precision is 1 / (1 + eps)
  // = 0.9999999999999998, and the mean of 101 such values is
  // 0.9999999999999999, exactly as pycocotools prints it.
  const Image m{{0.9}, "T", 1};
  const auto r = Compute({m}, Protocol::kCoco);
  ASSERT_TRUE(r[0].ap);
  EXPECT_EQ(*r[0].ap, 0.9999999999999999);
  EXPECT_EQ(r[0].curve.precision[0], 0.9999999999999998);
  EXPECT_LT(*r[0].ap, 1.0);
  const auto v = Compute({m}, Protocol::kVoc);
  EXPECT_EQ(*v[0].ap, 1.0);
}

TEST(AveragePrecision, NoGroundTruthIsUndefined) {
  const Image m{{0.9, 0.8}, "FF", 0};
  for (Protocol p : {Protocol::kCoco, Protocol::kVoc, Protocol::kVoc11}) {
    const auto r = Compute({m}, p);
    EXPECT_FALSE(r[0].ap.has_value());
    EXPECT_FALSE(r[0].max_recall.has_value());
    EXPECT_EQ(r[0].undefined_reason, "no ground-truth boxes");
    EXPECT_EQ(r[0].fp, 2);
    EXPECT_EQ(r[0].tp, 0);
  }
}

TEST(AveragePrecision, NoPredictionsIsZero) {
  const Image m{{}, "", 3};
  for (Protocol p : {Protocol::kCoco, Protocol::kVoc, Protocol::kVoc11}) {
    const auto r = Compute({m}, p);
    ASSERT_TRUE(r[0].ap.has_value());
    EXPECT_EQ(*r[0].ap, 0.0);
    EXPECT_EQ(*r[0].max_recall, 0.0);
    EXPECT_EQ(r[0].fn, 3);
    EXPECT_FALSE(r[0].best_f1.has_value());
  }
}

TEST(AveragePrecision, IgnoredPredictionsNeitherCountNorPenalise) {
  // "TIT" with 2 positives equals "TT": AP 1 (voc).
  const Image m{{0.9, 0.8, 0.7}, "TIT", 2};
  const auto r = Compute({m}, Protocol::kVoc);
  EXPECT_EQ(*r[0].ap, 1.0);
  EXPECT_EQ(r[0].ignored, 1);
  EXPECT_EQ(r[0].curve.recall.size(), 2u);
}

TEST(AveragePrecision, TiesAcrossImagesFollowTheProtocolOrder) {
  // Image A (listed first) holds a FP at score 0.5, written second in the
  // results file; image B a TP at 0.5, written first. One positive.
  const Image a{{0.5}, "F", 0, /*file index*/ 1};
  const Image b{{0.5}, "T", 1, /*file index*/ 0};
  // coco pools in image order: F then T: precision 0, 0.5 -> AP = 0.5 (with eps).
  const auto coco = Compute({a, b}, Protocol::kCoco);
  EXPECT_NEAR(*coco[0].ap, 0.5, 1e-12);
  // voc keeps file order: T then F: AP = 1.
  const auto voc = Compute({a, b}, Protocol::kVoc);
  EXPECT_EQ(*voc[0].ap, 1.0);
}

TEST(AveragePrecision, BestF1WaitsForTheEndOfATie) {
  // Scores 0.9 (T), 0.8 (T), 0.8 (F), 0.1 (F); 2 positives.
  // Threshold 0.9: P 1, R 0.5, F1 2/3. Threshold 0.8: P 2/3, R 1, F1 0.8.
  // The point "after the first 0.8" (P 1, R 1) cannot be chosen by a threshold.
  const Image m{{0.9, 0.8, 0.8, 0.1}, "TTFF", 2};
  const auto r = Compute({m}, Protocol::kVoc);
  ASSERT_TRUE(r[0].best_f1);
  EXPECT_DOUBLE_EQ(r[0].best_f1->f1, 0.8);
  EXPECT_EQ(r[0].best_f1->score_threshold, 0.8);
  EXPECT_DOUBLE_EQ(r[0].best_f1->precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r[0].best_f1->recall, 1.0);
}

TEST(AveragePrecision, CountsAndCurve) {
  // T F T with 4 positives: TP 2, FP 1, FN 2, recall 0.25, 0.25, 0.5.
  const Image m{{0.9, 0.8, 0.7}, "TFT", 4};
  const auto r = Compute({m}, Protocol::kVoc);
  EXPECT_EQ(r[0].tp, 2);
  EXPECT_EQ(r[0].fp, 1);
  EXPECT_EQ(r[0].fn, 2);
  EXPECT_EQ(r[0].curve.recall, (std::vector<double>{0.25, 0.25, 0.5}));
  EXPECT_EQ(r[0].curve.score, (std::vector<double>{0.9, 0.8, 0.7}));
  EXPECT_DOUBLE_EQ(*r[0].max_recall, 0.5);
  // All-point: 0.25 * 1 + 0.25 * 2/3.
  EXPECT_DOUBLE_EQ(*r[0].ap, 0.25 + 0.25 * 2.0 / 3.0);
}

}  // namespace
}  // namespace avdet

namespace avdet {
namespace {

TEST(AveragePrecision, SplitsSelectImagesFromOneSort) {
  // Image 0: a TP at 0.9 (1 positive); image 1: a FP at 0.95 (1 positive, missed).
  MatchTable table(1);
  const std::vector<double> s0 = {0.9}, s1 = {0.95};
  const std::vector<uint32_t> f0 = {0}, f1 = {1};
  const std::vector<MatchOutcome> tp = {MatchOutcome::kTruePositive};
  const std::vector<MatchOutcome> fp = {MatchOutcome::kFalsePositive};
  table.AddImage(s0, f0, tp, 1);
  table.AddImage(s1, f1, fp, 1);
  const std::vector<uint32_t> pooled = PooledOrder(table, Protocol::kVoc);
  EXPECT_EQ(pooled, (std::vector<uint32_t>{1, 0}));
  const std::vector<double> thresholds = {0.5};
  const AveragePrecisionOptions options{Protocol::kVoc, true};
  // Both images: FP then TP, 2 positives: AP = 0.5 * 0.5.
  EXPECT_DOUBLE_EQ(*ComputeAveragePrecision(table, pooled, {}, thresholds, options)[0].ap, 0.25);
  // Image 0 alone: AP 1. Image 1 alone: AP 0.
  EXPECT_DOUBLE_EQ(
      *ComputeAveragePrecision(table, pooled, {true, false}, thresholds, options)[0].ap, 1.0);
  EXPECT_DOUBLE_EQ(
      *ComputeAveragePrecision(table, pooled, {false, true}, thresholds, options)[0].ap, 0.0);
}

// The pooled order is the stable sort by descending score that pycocotools
// (np.argsort(-scores, kind="mergesort")) and the VOC devkit give, whatever
// the scores (ties on a coarse grid, 0.0 and -0.0, negatives, huge and tiny
// magnitudes) and the threads: checked against std::stable_sort.
TEST(AveragePrecision, PooledOrderIsTheStableSortOfScoresOnAnyThreads) {
  std::mt19937 rng(11);
  for (const size_t images : {size_t{40}, size_t{30000}}) {  // the second sorts in halves on two threads
    MatchTable table(1);
    std::vector<double> all_scores;
    std::vector<uint32_t> all_file_order;
    uint32_t position = 0;
    std::vector<uint32_t> file_positions(images * 6);
    std::iota(file_positions.begin(), file_positions.end(), 0u);
    std::shuffle(file_positions.begin(), file_positions.end(), rng);
    for (size_t i = 0; i < images; ++i) {
      const size_t n = rng() % 7;
      std::vector<double> scores(n);
      std::vector<uint32_t> file_order(n);
      for (size_t k = 0; k < n; ++k) {
        switch (rng() % 6) {
          case 0: scores[k] = static_cast<double>(rng() % 5) / 4; break;  // ties
          case 1: scores[k] = rng() % 2 ? 0.0 : -0.0; break;
          case 2: scores[k] = -static_cast<double>(rng() % 1000) / 7; break;
          case 3: scores[k] = std::ldexp(1.0, static_cast<int>(rng() % 600) - 300); break;
          default: scores[k] = std::uniform_real_distribution<double>(0, 1)(rng); break;
        }
        file_order[k] = file_positions[position++];
      }
      // Within an image the table holds scores in evaluation order.
      std::stable_sort(scores.begin(), scores.end(), std::greater<double>());
      const std::vector<MatchOutcome> outcomes(n, MatchOutcome::kFalsePositive);
      table.AddImage(scores, file_order, outcomes, 0);
      all_scores.insert(all_scores.end(), scores.begin(), scores.end());
      all_file_order.insert(all_file_order.end(), file_order.begin(), file_order.end());
    }
    for (const Protocol protocol : {Protocol::kCoco, Protocol::kVoc}) {
      std::vector<uint32_t> expected(all_scores.size());
      std::iota(expected.begin(), expected.end(), 0u);
      if (protocol == Protocol::kVoc) {  // ties in results-file order
        std::sort(expected.begin(), expected.end(),
                  [&](uint32_t a, uint32_t b) { return all_file_order[a] < all_file_order[b]; });
      }
      std::stable_sort(expected.begin(), expected.end(),
                       [&](uint32_t a, uint32_t b) { return all_scores[a] > all_scores[b]; });
      for (const int threads : {1, 2, 3}) {
        EXPECT_EQ(PooledOrder(table, protocol, threads), expected)
            << images << " images, " << ProtocolName(protocol) << ", " << threads << " thread(s)";
      }
    }
  }
}

}  // namespace
}  // namespace avdet
