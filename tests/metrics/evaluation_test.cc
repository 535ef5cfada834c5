// Evaluate (metrics/evaluation.h): the threaded per-image stage gives the
// figures of the single-threaded one, bit for bit.
#include "avdet/metrics/evaluation.h"

#include <gtest/gtest.h>

#include <random>

namespace avdet {
namespace {

// Random images: 0-3 ground-truth boxes and 0-5 predictions each, with
// distinct scores, so that no two predictions tie.
struct RandomCase {
  std::vector<ImageInfo> images;
  std::vector<std::vector<Detection>> gt, pred;
};

RandomCase MakeRandomCase(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  RandomCase c;
  for (size_t i = 0; i < n; ++i) {
    ImageInfo info;
    info.key = (i % 3 ? "static/img_" : "handheld/img_") + std::to_string(i);
    info.scene = SceneOfKey(info.key);
    info.width = 640;
    info.height = 480;
    c.images.push_back(info);
    std::vector<Detection> g, p;
    const int ng = static_cast<int>(rng() % 4), np = static_cast<int>(rng() % 6);
    for (int k = 0; k < ng; ++k) {
      g.push_back(Detection{Box{u(rng) * 500, u(rng) * 400, 20 + u(rng) * 100, 20 + u(rng) * 60}});
    }
    for (int k = 0; k < np; ++k) {
      Box b = !g.empty() && u(rng) < 0.6 ? g[rng() % g.size()].box : Box{u(rng) * 500, u(rng) * 400, 40, 30};
      b.x += (u(rng) - 0.5) * 20;
      b.y += (u(rng) - 0.5) * 20;
      p.push_back(Detection{b, u(rng)});
    }
    c.gt.push_back(g);
    c.pred.push_back(p);
  }
  return c;
}

PredictionSet Predictions(const std::vector<std::vector<Detection>>& per_image) {
  std::vector<Detection> boxes;
  std::vector<uint32_t> image_of;
  for (size_t i = 0; i < per_image.size(); ++i) {
    for (const Detection& d : per_image[i]) {
      boxes.push_back(d);
      image_of.push_back(static_cast<uint32_t>(i));
    }
  }
  PredictionSet p;
  p.Assign(per_image.size(), boxes, image_of);
  return p;
}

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
