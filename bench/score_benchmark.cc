// Scoring benchmarks: reading ground truth and results, per-image matching,
// and the whole evaluation at three IoU thresholds, swept over case sizes
// (images, ground-truth boxes = 2 x images, predictions = 4 x images).
#include <benchmark/benchmark.h>

#include <png.h>
#include <simdjson.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "avdet/core/parallel.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/yolo_reader.h"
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

// The reference reading in one pass, its parser's index the whole file's
// (BM_ReadCocoGroundTruth reads in parts, one after the other).
void BM_ReadCocoGroundTruthInOnePass(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/gt.json";
  for (auto _ : state) benchmark::DoNotOptimize(ReadCocoGroundTruthInOnePass(path));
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

// The stages of `avdet score` apart, on the 50,000-image case (left out of
// the quick pass; process_benchmark's BM_ScoreProcessStages has them from
// the whole process there), per thread count (the figures never depend on
// it): the results file parsed in chunks (ResultsParse) with no ground
// truth, its image keys and classes resolved, the per-image matching, CD's
// assignment, and the combine step.
void BM_StageParseResults(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/pred.json";
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    ResultsParse parse(path);
    ParallelFor(static_cast<size_t>(threads), threads, [&](size_t) {
      while (parse.ParseNext()) {
      }
    });
    benchmark::DoNotOptimize(parse.NumChunks());
  }
  state.SetBytesProcessed(state.iterations() * std::filesystem::file_size(path));
}

// The ground truth read in parts (CocoGroundTruthParse: its annotations in
// chunks, the members around them as objects) on `threads` threads, against
// BM_ReadCocoGroundTruth's one pass.
void BM_StageReadGroundTruth(benchmark::State& state) {
  const std::string path = CaseDir(static_cast<int>(state.range(0))) + "/gt.json";
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    CocoGroundTruthParse parse(path);
    ParallelFor(static_cast<size_t>(threads), threads, [&](size_t) {
      while (parse.ParseNext()) {
      }
    });
    benchmark::DoNotOptimize(parse.Take());
  }
  state.SetBytesProcessed(state.iterations() * std::filesystem::file_size(path));
}

void BM_StageResolveResults(benchmark::State& state) {
  const std::string dir = CaseDir(static_cast<int>(state.range(0)));
  const GroundTruthSet gt = ReadCocoGroundTruth(dir + "/gt.json");
  for (auto _ : state) {
    state.PauseTiming();
    ResultsParse parse(dir + "/pred.json");
    while (parse.ParseNext()) {
    }
    state.ResumeTiming();
    benchmark::DoNotOptimize(parse.Resolve(gt));
  }
}

const LargeCaseSets& Stages(int images) { return CachedLargeCaseSets(images); }

EvaluationOptions StageOptions(int threads) {
  EvaluationOptions options;
  options.keep_curves = false;
  options.num_threads = threads;
  return options;
}

void BM_StageMatching(benchmark::State& state) {
  const LargeCaseSets& c = Stages(static_cast<int>(state.range(0)));
  const EvaluationOptions options = StageOptions(static_cast<int>(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(MatchImages(c.preds, c.gt, options));
  state.SetItemsProcessed(state.iterations() * c.preds.NumBoxes());
}

void BM_StageCenterDistance(benchmark::State& state) {
  const LargeCaseSets& c = Stages(static_cast<int>(state.range(0)));
  const EvaluationOptions options = StageOptions(static_cast<int>(state.range(1)));
  ImageEvaluations images = MatchImages(c.preds, c.gt, options);
  for (auto _ : state) {
    MeasureCenterDistances(c.preds, c.gt, options, &images);
    benchmark::DoNotOptimize(images.center_distance.data());
  }
  state.SetItemsProcessed(state.iterations() * c.gt.NumImages());
}

void BM_StageCombine(benchmark::State& state) {
  const LargeCaseSets& c = Stages(static_cast<int>(state.range(0)));
  const EvaluationOptions options = StageOptions(static_cast<int>(state.range(1)));
  const ImageEvaluations images = EvaluateImages(c.preds, c.gt, options);
  const std::vector<Split> splits = {FullSplit()};
  for (auto _ : state) benchmark::DoNotOptimize(CombineSplits(images, c.gt, splits, options));
  state.SetItemsProcessed(state.iterations() * c.preds.NumBoxes());
}

#define AVDET_STAGE_ARGS ArgsProduct({{50000}, {1, 2}})->ArgNames({"images", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime()
BENCHMARK(BM_StageParseResults)->AVDET_STAGE_ARGS;
BENCHMARK(BM_StageReadGroundTruth)->AVDET_STAGE_ARGS;
BENCHMARK(BM_StageResolveResults)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StageMatching)->AVDET_STAGE_ARGS;
BENCHMARK(BM_StageCenterDistance)->AVDET_STAGE_ARGS;
BENCHMARK(BM_StageCombine)->AVDET_STAGE_ARGS;
#undef AVDET_STAGE_ARGS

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
BENCHMARK(BM_ReadCocoGroundTruthInOnePass)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadCocoResults)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Evaluate)
    ->ArgsProduct({{5000, 50000},
                   {static_cast<int>(Protocol::kCoco), static_cast<int>(Protocol::kVoc)}})
    ->ArgNames({"images", "protocol"})
    ->Unit(benchmark::kMillisecond);

// YOLO labels: the large case's ground truth written once as an Ultralytics
// dataset (labels/test/<stem>.txt, class 0, normalised at 17 digits, and
// images/test/<stem>.png, a real 1-bit PNG of the image's size written with
// libpng) in <case>/yolo, read with ReadYoloLabels: 2 x images files, a
// label file and an image header per image. Compare BM_ReadCocoGroundTruth
// on the same boxes.
std::string BlankPng(int width, int height) {
  std::string bytes;
  std::vector<png_byte> row(static_cast<size_t>(width + 7) / 8, 0);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) throw std::runtime_error("libpng cannot write the benchmark image");
  png_set_write_fn(
      png, &bytes,
      [](png_structp p, png_bytep data, size_t n) {
        static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(data), n);
      },
      [](png_structp) {});
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 1, PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, row.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return bytes;
}

const std::string& CachedYoloCase(int images) {
  static std::map<int, std::string> dirs;
  auto it = dirs.find(images);
  if (it == dirs.end()) {
    namespace fs = std::filesystem;
    const fs::path root = fs::path(CaseDir(images)) / "yolo";
    // The marker is written last: a dataset cut short is written again.
    if (!fs::exists(root / "complete")) {
      fs::remove_all(root);
      fs::create_directories(root / "labels/test");
      fs::create_directories(root / "images/test");
      const GroundTruthSet gt = ReadCocoGroundTruth(CaseDir(images) + "/gt.json");
      std::map<std::pair<int, int>, std::string> pngs;  // by size
      char line[160];
      for (size_t i = 0; i < gt.NumImages(); ++i) {
        const ImageInfo& info = gt.images()[i];
        const std::string stem = fs::path(info.key).filename().string();
        std::string text;
        for (const Detection& d : gt.BoxesOf(i)) {
          const double W = info.width, H = info.height;
          const int n = std::snprintf(line, sizeof line, "0 %.17g %.17g %.17g %.17g\n", d.box.CenterX() / W,
                                      d.box.CenterY() / H, d.box.w / W, d.box.h / H);
          text.append(line, static_cast<size_t>(n));
        }
        std::ofstream(root / "labels/test" / (stem + ".txt"), std::ios::binary) << text;
        std::string& png = pngs[{info.width, info.height}];
        if (png.empty()) png = BlankPng(info.width, info.height);
        std::ofstream(root / "images/test" / (stem + ".png"), std::ios::binary) << png;
      }
      std::ofstream(root / "complete") << "from gt.json\n";
    }
    it = dirs.emplace(images, root.string()).first;
  }
  return it->second;
}

void BM_ReadYoloLabels(benchmark::State& state) {
  const int images = static_cast<int>(state.range(0));
  const std::string labels = CachedYoloCase(images) + "/labels/test";
  size_t boxes = 0;
  for (auto _ : state) {
    const GroundTruthSet gt = ReadYoloLabels(labels);
    boxes = gt.NumBoxes();
    benchmark::DoNotOptimize(boxes);
  }
  state.counters["boxes"] = static_cast<double>(boxes);
  state.SetItemsProcessed(state.iterations() * images);
}

BENCHMARK(BM_ReadYoloLabels)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avdet::bench

BENCHMARK_MAIN();
