// The bootstrap (metrics/bootstrap.h): a resample's weighted AP and CD equal
// the plain figures of a dataset whose images are physically repeated as
// often as the resample drew them.
#include "avdet/metrics/bootstrap.h"

#include <gtest/gtest.h>

#include <cmath>

#include "avdet/metrics/average_precision.h"
#include "avdet/metrics/evaluation.h"
#include "metrics/random_case.h"

namespace avdet {
namespace {

using testing::MakeRandomCase;
using testing::Predictions;
using testing::RandomCase;

TEST(Bootstrap, UnitWeightsGiveThePlainAp) {
  MatchTable table(1);
  const std::vector<double> s0 = {0.9, 0.5}, s1 = {0.7};
  const std::vector<uint32_t> f0 = {0, 1}, f1 = {2};
  const std::vector<MatchOutcome> o0 = {MatchOutcome::kTruePositive, MatchOutcome::kFalsePositive};
  const std::vector<MatchOutcome> o1 = {MatchOutcome::kTruePositive};
  table.AddImage(s0, f0, o0, 1);
  table.AddImage(s1, f1, o1, 2);
  const auto pooled = PooledOrder(table, Protocol::kCoco);
  const std::vector<double> thresholds = {0.5};
  const double plain = *ComputeAveragePrecision(table, pooled, {}, thresholds, AveragePrecisionOptions{})[0].ap;
  const std::vector<uint16_t> ones = {1, 1}, twos = {2, 2};
  EXPECT_EQ(*WeightedAveragePrecision(table, pooled, ones, 0, Protocol::kCoco), plain);
  // Doubling every image leaves precision and recall where they were.
  EXPECT_NEAR(*WeightedAveragePrecision(table, pooled, twos, 0, Protocol::kCoco), plain, 1e-12);
  const std::vector<uint16_t> none = {0, 0};
  EXPECT_FALSE(WeightedAveragePrecision(table, pooled, none, 0, Protocol::kCoco));
  // Image 0 alone (weight 3): TP then FP, one positive each time: AP 1 (up to eps).
  const std::vector<uint16_t> first = {3, 0};
  EXPECT_NEAR(*WeightedAveragePrecision(table, pooled, first, 0, Protocol::kVoc), 1.0, 1e-12);
}

TEST(Bootstrap, PercentileInterval) {
  std::vector<double> v;
  for (int i = 0; i <= 100; ++i) v.push_back(i);
  v.push_back(std::nan(""));
  const auto ci = PercentileInterval(v, 0.9);
  ASSERT_TRUE(ci);
  EXPECT_DOUBLE_EQ(ci->low, 5.0);
  EXPECT_DOUBLE_EQ(ci->high, 95.0);
  EXPECT_FALSE(PercentileInterval({std::nan("")}, 0.95));
}

TEST(Bootstrap, WeightsEqualImagesRepeatedAsOftenAsDrawn) {
  const RandomCase c = MakeRandomCase(80, 11);
  GroundTruthSet gt;
  gt.Assign(c.images, c.gt);
  const PredictionSet preds = Predictions(c.pred);
  for (const Protocol protocol : {Protocol::kCoco, Protocol::kVoc, Protocol::kVoc11}) {
    EvaluationOptions options;
    options.protocol = protocol;
    options.keep_curves = false;
    const ImageEvaluations images = EvaluateImages(preds, gt, options);
    const std::vector<uint32_t> pooled = PooledOrder(images.matches, protocol);
    BootstrapOptions b;
    b.resamples = 5;
    b.seed = 3;
    for (const std::vector<uint16_t>& weights : DrawResamples(c.images.size(), b)) {
      // The same images, image i written weights[i] times.
      RandomCase repeated;
      for (size_t i = 0; i < c.images.size(); ++i) {
        for (uint16_t copy = 0; copy < weights[i]; ++copy) {
          ImageInfo info = c.images[i];
          info.key += "_copy" + std::to_string(copy);
          repeated.images.push_back(info);
          repeated.gt.push_back(c.gt[i]);
          repeated.pred.push_back(c.pred[i]);
        }
      }
      GroundTruthSet repeated_gt;
      repeated_gt.Assign(repeated.images, repeated.gt);
      const EvaluationResult plain = Evaluate(Predictions(repeated.pred), repeated_gt, {FullSplit()}, options);
      for (size_t t = 0; t < options.iou_thresholds.size(); ++t) {
        const std::optional<double> weighted = WeightedAveragePrecision(images.matches, pooled, weights, t, protocol);
        ASSERT_EQ(weighted.has_value(), plain.splits[0].ap[t].ap.has_value());
        if (weighted) {
          EXPECT_NEAR(*weighted, *plain.splits[0].ap[t].ap, 1e-12) << ProtocolName(protocol) << " " << t;
        }
      }
      const std::optional<double> cd = WeightedCenterDistance(images.center_distance, weights);
      ASSERT_EQ(cd.has_value(), plain.splits[0].center_distance.cd.has_value());
      if (cd) {
        EXPECT_NEAR(*cd, *plain.splits[0].center_distance.cd, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace avdet
