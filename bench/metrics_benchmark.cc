// The metrics' building blocks on one core: IoU and centre-distance
// matrices, greedy matching (coco, voc), the Hungarian assignment behind CD
// (dlib), the pooled sort and AP integration over a whole evaluation, and
// CD's per-image measurement, swept over sizes.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "avdet/core/split.h"
#include "avdet/io/coco_reader.h"
#include "avdet/metrics/assignment.h"
#include "avdet/metrics/average_precision.h"
#include "avdet/metrics/center_distance.h"
#include "avdet/metrics/center_distance_matrix.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/metrics/iou.h"
#include "avdet/metrics/matching.h"
#include "large_case.h"

namespace avdet {
namespace {

// n boxes of vehicles on a 1200 x 400 image, sorted by descending score.
std::vector<Detection> Boxes(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Detection> boxes;
  for (int i = 0; i < n; ++i) {
    boxes.push_back(Detection{Box{u(rng) * 1100, 100 + u(rng) * 200, 40 + u(rng) * 120, 20 + u(rng) * 60}, u(rng)});
  }
  std::sort(boxes.begin(), boxes.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return boxes;
}

const std::vector<double> kThresholds = {0.1, 0.2, 0.3};

void BM_IouMatrix(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto preds = Boxes(2 * n, 1), gts = Boxes(n, 2);
  Matrix iou;
  for (auto _ : state) {
    IouMatrix(preds, gts, IouConvention::kContinuous, &iou);
    benchmark::DoNotOptimize(iou(0, 0));
  }
  state.SetItemsProcessed(state.iterations() * 2 * n * n);
}
BENCHMARK(BM_IouMatrix)->Arg(2)->Arg(8)->Arg(32)->ArgName("gt");

void BM_Match(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool coco = state.range(1) == 0;
  const auto preds = Boxes(2 * n, 1), gts = Boxes(n, 2);
  Matrix iou;
  IouMatrix(preds, gts, coco ? IouConvention::kContinuous : IouConvention::kPlusOne, &iou);
  std::vector<MatchOutcome> outcomes;
  for (auto _ : state) {
    if (coco) MatchCoco(iou, preds, gts, kThresholds, &outcomes);
    else MatchVoc(iou, gts, kThresholds, &outcomes);
    benchmark::DoNotOptimize(outcomes.data());
  }
  state.SetItemsProcessed(state.iterations() * 2 * n);
}
BENCHMARK(BM_Match)->ArgsProduct({{2, 8, 32}, {0, 1}})->ArgNames({"gt", "voc"});

void BM_MinCostAssignment(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto preds = Boxes(n, 3), gts = Boxes(n, 4);
  Matrix cost;
  CenterDistanceMatrix(preds, gts, &cost);
  for (auto _ : state) benchmark::DoNotOptimize(MinCostAssignment(cost));
}
BENCHMARK(BM_MinCostAssignment)->Arg(2)->Arg(8)->Arg(32)->Arg(128)->ArgName("n");

void BM_MeasureCenterDistance(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto preds = Boxes(2 * n, 5), gts = Boxes(n, 6);
  CenterDistanceScratch scratch;
  for (auto _ : state) benchmark::DoNotOptimize(MeasureCenterDistance(preds, gts, CenterDistanceOptions{}, &scratch));
}
BENCHMARK(BM_MeasureCenterDistance)->Arg(2)->Arg(8)->Arg(32)->ArgName("gt");

// The combine stage over the large case's per-image matches: one pooled
// sort, then AP at three thresholds.
struct Evaluated {
  const GroundTruthSet& gt;
  const PredictionSet& preds;
  ImageEvaluations images;
};

const Evaluated& Case(int images) {
  static std::map<int, Evaluated> cases;
  auto it = cases.find(images);
  if (it == cases.end()) {
    const bench::LargeCaseSets& sets = bench::CachedLargeCaseSets(images);
    EvaluationOptions options;
    options.num_threads = 1;
    it = cases.emplace(images, Evaluated{sets.gt, sets.preds, EvaluateImages(sets.preds, sets.gt, options)}).first;
  }
  return it->second;
}

void BM_PooledOrder(benchmark::State& state) {
  const Evaluated& e = Case(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(PooledOrder(e.images.matches, Protocol::kCoco));
  state.SetItemsProcessed(state.iterations() * e.preds.NumBoxes());
}
BENCHMARK(BM_PooledOrder)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond);

void BM_AveragePrecision(benchmark::State& state) {
  const Evaluated& e = Case(static_cast<int>(state.range(0)));
  const std::vector<uint32_t> pooled = PooledOrder(e.images.matches, Protocol::kCoco);
  AveragePrecisionOptions options;
  options.keep_curve = false;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeAveragePrecision(e.images.matches, pooled, {}, kThresholds, options));
  }
  state.SetItemsProcessed(state.iterations() * e.preds.NumBoxes());
}
BENCHMARK(BM_AveragePrecision)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond);

void BM_EvaluateImages(benchmark::State& state) {
  const Evaluated& e = Case(static_cast<int>(state.range(0)));
  EvaluationOptions options;
  options.num_threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(EvaluateImages(e.preds, e.gt, options));
  state.SetItemsProcessed(state.iterations() * e.preds.NumBoxes());
}
BENCHMARK(BM_EvaluateImages)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avdet

BENCHMARK_MAIN();
