// Evaluate (metrics/evaluation.h): the threaded per-image stage gives the
// figures of the single-threaded one, bit for bit.
#include "avdet/metrics/evaluation.h"
#include "metrics/random_case.h"

#include <gtest/gtest.h>


namespace avdet {
namespace {

using testing::MakeRandomCase;
using testing::Predictions;
using testing::RandomCase;

TEST(Evaluate, ThreadedPerImageStageEqualsSingleThreaded) {
  // 20,000 images: four threads of 5,000 (threads start from 8,192 images).
  const RandomCase c = MakeRandomCase(20000, 7);
  GroundTruthSet gt;
  gt.Assign(c.images, c.gt);
  const PredictionSet preds = Predictions(c.pred);
  const std::vector<Split> splits = {FullSplit(), Split{"handheld", {"handheld"}}};
  EvaluationOptions one;
  one.num_threads = 1;
  EvaluationOptions four = one;
  four.num_threads = 4;
  const EvaluationResult a = Evaluate(preds, gt, splits, one);
  const EvaluationResult b = Evaluate(preds, gt, splits, four);
  ASSERT_EQ(a.splits.size(), b.splits.size());
  for (size_t s = 0; s < a.splits.size(); ++s) {
    EXPECT_EQ(a.splits[s].num_gt, b.splits[s].num_gt);
    EXPECT_EQ(a.splits[s].num_predictions, b.splits[s].num_predictions);
    for (size_t t = 0; t < a.splits[s].ap.size(); ++t) {
      const ApResult& x = a.splits[s].ap[t];
      const ApResult& y = b.splits[s].ap[t];
      EXPECT_EQ(x.ap, y.ap);
      EXPECT_EQ(x.tp, y.tp);
      EXPECT_EQ(x.fp, y.fp);
      EXPECT_EQ(x.fn, y.fn);
      EXPECT_EQ(x.max_recall, y.max_recall);
      EXPECT_EQ(x.curve.recall, y.curve.recall);
      EXPECT_EQ(x.curve.precision, y.curve.precision);
      EXPECT_EQ(x.curve.score, y.curve.score);
    }
    EXPECT_EQ(a.splits[s].center_distance.cd, b.splits[s].center_distance.cd);
    EXPECT_EQ(a.splits[s].center_distance.pairs, b.splits[s].center_distance.pairs);
  }
  EXPECT_GT(a.splits[0].ap[0].tp, 1000);  // the case is not empty
}

}  // namespace
}  // namespace avdet
