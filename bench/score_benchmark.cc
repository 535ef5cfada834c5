// Scoring benchmarks: reading ground truth and results, per-image matching,
// and the whole evaluation at three IoU thresholds, swept over case sizes
// (images, ground-truth boxes = 2 x images, predictions = 4 x images).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"
#include "large_case.h"

namespace avdet::bench {
namespace {

// Cases are written once per size into the system temp dir.
const std::string& CaseDir(int images) {
  static std::map<int, std::string> dirs;
  auto it = dirs.find(images);
  if (it == dirs.end()) {
    const std::string dir = (std::filesystem::temp_directory_path() /
                             ("avdet_bench_case_" + std::to_string(images))).string();
    WriteLargeCase(dir, LargeCaseOptions{images, 2 * images, 4 * images, 7});
    it = dirs.emplace(images, dir).first;
  }
  return it->second;
}

void BM_ReadCocoGroundTruth(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/gt.json";
  for (auto _ : state) benchmark::DoNotOptimize(ReadCocoGroundTruth(path));
  state.SetBytesProcessed(state.iterations() * std::filesystem::file_size(path));
}

void BM_ReadCocoResults(benchmark::State& state) {
  const std::string dir = CaseDir(static_cast<int>(state.range(0)));
  const GroundTruthSet gt = ReadCocoGroundTruth(dir + "/gt.json");
  for (auto _ : state) benchmark::DoNotOptimize(ReadCocoResults(dir + "/pred.json", gt));
  state.SetBytesProcessed(state.iterations() * std::filesystem::file_size(dir + "/pred.json"));
}

void BM_Evaluate(benchmark::State& state) {
  const std::string dir = CaseDir(static_cast<int>(state.range(0)));
  const GroundTruthSet gt = ReadCocoGroundTruth(dir + "/gt.json");
  const PredictionSet preds = ReadCocoResults(dir + "/pred.json", gt);
  EvaluationOptions options;
  options.protocol = static_cast<Protocol>(state.range(1));
  options.keep_curves = false;
  const std::vector<Split> splits = {FullSplit()};
  for (auto _ : state) benchmark::DoNotOptimize(Evaluate(preds, gt, splits, options));
  state.SetItemsProcessed(state.iterations() * preds.NumBoxes());
}

BENCHMARK(BM_ReadCocoGroundTruth)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadCocoResults)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Evaluate)
    ->ArgsProduct({{5000, 50000},
                   {static_cast<int>(Protocol::kCoco), static_cast<int>(Protocol::kVoc)}})
    ->ArgNames({"images", "protocol"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avdet::bench

BENCHMARK_MAIN();
