// Scoring benchmarks: reading ground truth and results, per-image matching,
// and the whole evaluation at three IoU thresholds, swept over case sizes
// (images, ground-truth boxes = 2 x images, predictions = 4 x images).
#include <benchmark/benchmark.h>

#include <simdjson.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"
#include "large_case.h"

namespace avdet::bench {
namespace {

const std::string& CaseDir(int images) { return CachedLargeCase(images); }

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

// The parser choice, measured on the results file: nlohmann-json's DOM,
// simdjson's DOM, and simdjson On Demand reading every number (what
// ReadCocoResults does, without building the prediction set).
std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void BM_ParseNlohmannDom(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/pred.json";
  const std::string text = Slurp(path);
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::parse(text));
  state.SetBytesProcessed(state.iterations() * text.size());
}

void BM_ParseSimdjsonDom(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/pred.json";
  const simdjson::padded_string text(Slurp(path));
  simdjson::dom::parser parser;
  for (auto _ : state) benchmark::DoNotOptimize(parser.parse(text).error());
  state.SetBytesProcessed(state.iterations() * text.size());
}

void BM_ParseSimdjsonOnDemand(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/pred.json";
  const simdjson::padded_string text(Slurp(path));
  simdjson::ondemand::parser parser;
  for (auto _ : state) {
    double sum = 0;
    auto doc = parser.iterate(text);
    for (auto element : doc.get_array()) {
      for (auto field : element.get_object()) {
        auto value = field.value();
        if (value.type().value() == simdjson::ondemand::json_type::array) {
          for (auto x : value.get_array()) sum += x.get_double().value();
        } else if (value.type().value() == simdjson::ondemand::json_type::number) {
          sum += value.get_double().value();
        }
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(state.iterations() * text.size());
}

BENCHMARK(BM_ParseNlohmannDom)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseSimdjsonDom)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParseSimdjsonOnDemand)->Arg(50000)->Unit(benchmark::kMillisecond);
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
