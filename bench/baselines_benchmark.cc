// Baseline benchmarks at 1200 x 400 on one core: the steps of framediff,
// framediff and flow per frame pair, JPEG decoding, a whole framediff run
// over a JPEG sequence against decoding the same JPEGs, every baseline run
// over 20 frames, YOLO decoding, heatmaps to boxes, and OpenCV's own
// background subtractors (MOG2, KNN) beside framediff on the same frames.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>
#include <random>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/bgsub.h"
#include "avdet/baselines/components.h"
#include "avdet/baselines/heatmap.h"
#include "avdet/synth/render.h"
#include "avdet/synth/scene.h"
#include "large_case.h"

namespace avdet::baselines {
namespace {

struct Frames {
  cv::Mat a, b;
  std::string dir;  // 100 JPEG frames of a synthetic scene
};

const Frames& Data() {
  static const Frames f = [] {
    cv::setNumThreads(1);
    synth::SceneOptions o;
    o.duration_s = 20;
    o.seed = 4;
    const synth::Scene scene = synth::GenerateScene(o);
    const synth::FrameRenderer r(scene);
    Frames f;
    f.a = r.Render(50);
    f.b = r.Render(51);
    f.dir = (::avdet::bench::BenchDataDir() / "avdet_bench_frames").string();
    std::filesystem::create_directories(f.dir);
    for (int n = 0; n < 100; ++n) {
      cv::imwrite(f.dir + "/" + scene.FrameName(n) + ".jpg", r.Render(n), {cv::IMWRITE_JPEG_QUALITY, 95});
    }
    return f;
  }();
  return f;
}

void BM_FrameDiffPair(benchmark::State& state) {
  const Frames& f = Data();
  FrameDiffOptions o;
  o.scale = state.range(0) / 100.0;
  for (auto _ : state) benchmark::DoNotOptimize(FrameDiffBoxes(f.a, f.b, o));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FrameDiffPair)->Arg(100)->Arg(50)->Arg(25)->ArgName("scale_percent")->Unit(benchmark::kMillisecond);

void BM_FrameDiffSteps(benchmark::State& state) {
  const Frames& f = Data();
  cv::Mat ga, gb, diff, mask;
  const int step = static_cast<int>(state.range(0));
  for (auto _ : state) {
    cv::cvtColor(f.a, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(f.b, gb, cv::COLOR_BGR2GRAY);
    if (step >= 1) {
      cv::GaussianBlur(ga, ga, cv::Size(5, 5), 0);
      cv::GaussianBlur(gb, gb, cv::Size(5, 5), 0);
    }
    cv::absdiff(ga, gb, diff);
    cv::threshold(diff, mask, 25, 255, cv::THRESH_BINARY);
    if (step >= 2) cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(25, 25)));
    if (step >= 3) benchmark::DoNotOptimize(ComponentsToBoxes(mask, diff, 150));
  }
}
BENCHMARK(BM_FrameDiffSteps)->DenseRange(0, 3)->ArgName("steps: gray+diff+thr, +blur, +close, +components")->Unit(benchmark::kMillisecond);

void BM_FlowPair(benchmark::State& state) {
  const Frames& f = Data();
  FlowOptions o;
  o.backend = static_cast<FlowBackend>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(FlowBoxes(FlowMagnitude(ComputeFlow(f.a, f.b, o), o), o));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FlowPair)
    ->Arg(static_cast<int>(FlowBackend::kDisUltrafast))
    ->Arg(static_cast<int>(FlowBackend::kDisFast))
    ->Arg(static_cast<int>(FlowBackend::kDisMedium))
    ->ArgName("backend")
    ->Unit(benchmark::kMillisecond);

void BM_DecodeJpegSequence(benchmark::State& state) {
  const Frames& f = Data();
  const FramePlan plan = PlanDirectory(f.dir);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ReadFrame(plan.pairs[0].previous_ref));
    for (const FramePair& p : plan.pairs) benchmark::DoNotOptimize(ReadFrame(p.current_ref));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(plan.pairs.size() + 1));
}
BENCHMARK(BM_DecodeJpegSequence)->Unit(benchmark::kMillisecond);

void BM_FrameDiffRun(benchmark::State& state) {
  const Frames& f = Data();
  const FramePlan plan = PlanDirectory(f.dir);
  BaselineOptions o;
  o.framediff.scale = state.range(0) / 100.0;
  for (auto _ : state) benchmark::DoNotOptimize(RunBaseline(plan, o));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(plan.pairs.size() + 1));
}
BENCHMARK(BM_FrameDiffRun)->Arg(100)->Arg(25)->ArgName("scale_percent")->Unit(benchmark::kMillisecond);

// The first 20 frames of the sequence (the directory holds 100).
FramePlan FirstFrames(int n) {
  FramePlan plan = PlanDirectory(Data().dir);
  plan.pairs.resize(static_cast<size_t>(n - 1));
  return plan;
}

// Exported detections for the detector baselines: a box on every frame's
// moving vehicles and a parked one, as a detector would report them.
const std::string& ExportedDetections() {
  static const std::string path = [] {
    const FramePlan plan = PlanDirectory(Data().dir);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0, 1);
    std::string json = "[";
    for (const FramePair& p : plan.pairs) {
      for (int k = 0; k < 4; ++k) {
        if (json.size() > 1) json += ",";
        json += "{\"image_id\": \"" + p.key + "\", \"category_id\": 3, \"bbox\": [" + std::to_string(u(rng) * 1000) +
                ", " + std::to_string(150 + u(rng) * 100) + ", 120, 60], \"score\": " + std::to_string(u(rng)) + "}";
      }
    }
    json += "]";
    const std::string file = (::avdet::bench::BenchDataDir() / "avdet_bench_detections.json").string();
    std::ofstream(file) << json;
    return file;
  }();
  return path;
}

// Each baseline over 20 JPEG frames (19 pairs), decoding included.
void BM_BaselineRun(benchmark::State& state) {
  const FramePlan plan = FirstFrames(20);
  BaselineOptions o;
  o.kind = static_cast<BaselineKind>(state.range(0));
  o.detector.detections = ExportedDetections();
  for (auto _ : state) benchmark::DoNotOptimize(RunBaseline(plan, o));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(plan.pairs.size()));
  state.SetLabel(std::string(BaselineName(o.kind)));
}
BENCHMARK(BM_BaselineRun)
    ->Arg(static_cast<int>(BaselineKind::kFrameDiff))
    ->Arg(static_cast<int>(BaselineKind::kFlow))
    ->Arg(static_cast<int>(BaselineKind::kDetector))
    ->Arg(static_cast<int>(BaselineKind::kDetectorFlow))
    ->Arg(static_cast<int>(BaselineKind::kBgSub))
    ->ArgName("baseline")
    ->Unit(benchmark::kMillisecond);

// framediff, flow and bgsub over 20 or 100 JPEG frames of the benchmark
// sequence resized to 640 x 480 or 1200 x 720, decoding included, one core:
// with their defaults (sizes that follow the footage, measured on up to 24
// of the sequence's pairs first, where the baseline's blob > 0) and with
// blob 0 (the sizes of the frame height alone, the defaults before). Over
// 20 frames the measurement decodes every frame a second time; over 100 it
// is spread over more pairs.
const std::string& FramesAtSize(int width, int height, int frames) {
  static std::map<std::tuple<int, int, int>, std::string> dirs;
  std::string& dir = dirs[{width, height, frames}];
  if (dir.empty()) {
    const FramePlan plan = FirstFrames(frames);
    dir = (::avdet::bench::BenchDataDir() / ("avdet_bench_frames_" + std::to_string(width) + "x" + std::to_string(height) +
                                             "_" + std::to_string(frames)))
              .string();
    std::filesystem::create_directories(dir);
    std::vector<std::string> refs = {plan.pairs[0].previous_ref};
    for (const FramePair& p : plan.pairs) refs.push_back(p.current_ref);
    for (const std::string& ref : refs) {
      cv::Mat f = ReadFrame(ref), g;
      cv::resize(f, g, cv::Size(width, height), 0, 0, cv::INTER_AREA);
      cv::imwrite(dir + "/" + std::filesystem::path(ref).filename().string(), g, {cv::IMWRITE_JPEG_QUALITY, 95});
    }
  }
  return dir;
}

void BM_BaselineRunAtSize(benchmark::State& state) {
  const int width = static_cast<int>(state.range(1));
  const FramePlan plan = PlanDirectory(FramesAtSize(width, width == 640 ? 480 : 720, static_cast<int>(state.range(3))));
  BaselineOptions o;
  o.kind = static_cast<BaselineKind>(state.range(0));
  const bool footage = state.range(2) == 1;
  if (!footage) o.framediff.blob = o.flow.blob = o.bgsub.blob = 0;
  for (auto _ : state) benchmark::DoNotOptimize(RunBaseline(plan, o));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(plan.pairs.size()));
  state.SetLabel(std::string(BaselineName(o.kind)) + (footage ? ", defaults" : ", blob 0"));
}
BENCHMARK(BM_BaselineRunAtSize)
    ->ArgsProduct({{static_cast<int>(BaselineKind::kFrameDiff), static_cast<int>(BaselineKind::kFlow),
                    static_cast<int>(BaselineKind::kBgSub)},
                   {640, 1200},
                   {1, 0},
                   {20, 100}})
    ->ArgNames({"baseline", "width", "footage_sizes", "frames"})
    ->Unit(benchmark::kMillisecond);

// What `--camera-motion auto` costs a run on still footage (the benchmark
// sequence is a fixed camera): framediff and flow over 100 pairs at 640 x 480
// and 1200 x 720 with the motion measured (auto) or not (off); and the meter
// alone on the 12 pairs a run measures.
void BM_CameraMotionAuto(benchmark::State& state) {
  const int width = static_cast<int>(state.range(1));
  const FramePlan plan = PlanDirectory(FramesAtSize(width, width == 640 ? 480 : 720, 100));
  BaselineOptions o;
  o.kind = static_cast<BaselineKind>(state.range(0));
  o.camera_motion = state.range(2) == 1 ? CameraMotionMode::kAuto : CameraMotionMode::kOff;
  for (auto _ : state) benchmark::DoNotOptimize(RunBaseline(plan, o));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(plan.pairs.size()));
  state.SetLabel(std::string(BaselineName(o.kind)) + (state.range(2) == 1 ? ", auto" : ", off"));
}
BENCHMARK(BM_CameraMotionAuto)
    ->ArgsProduct({{static_cast<int>(BaselineKind::kFrameDiff), static_cast<int>(BaselineKind::kFlow)}, {640, 1200}, {0, 1}})
    ->ArgNames({"baseline", "width", "auto"})
    ->Unit(benchmark::kMillisecond);

void BM_CameraMotionMeter(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const FramePlan plan = PlanDirectory(FramesAtSize(width, width == 640 ? 480 : 720, 100));
  std::vector<std::pair<cv::Mat, cv::Mat>> pairs;
  for (size_t k = 0; k < 12; ++k) {
    const FramePair& p = plan.pairs[k * (plan.pairs.size() - 1) / 11];
    pairs.emplace_back(ReadFrame(p.previous_ref), ReadFrame(p.current_ref));
  }
  for (auto _ : state) {
    CameraMotionMeter meter;
    for (const auto& [a, b] : pairs) meter.Add(a, b);
    benchmark::DoNotOptimize(meter.Result());
  }
  state.SetItemsProcessed(state.iterations() * 12);
}
BENCHMARK(BM_CameraMotionMeter)->Arg(640)->Arg(1200)->ArgName("width")->Unit(benchmark::kMillisecond);

// The first n + 1 frames of the benchmark sequence, decoded.
std::vector<cv::Mat> DecodedFrames(int n) {
  const FramePlan plan = FirstFrames(n);
  std::vector<cv::Mat> frames = {ReadFrame(plan.pairs[0].previous_ref)};
  for (const FramePair& p : plan.pairs) frames.push_back(ReadFrame(p.current_ref));
  return frames;
}

// Moving regions over the same 20 decoded frames at full resolution:
// framediff on each pair (its working scale set to 1), against OpenCV's
// background subtractors fed frame by frame, their masks boxed by the same
// connected components (method 0: framediff, 1: MOG2, 2: KNN). The peers of
// framediff (bench/peers.json).
void BM_ForegroundSequence(benchmark::State& state) {
  std::vector<cv::Mat> frames = DecodedFrames(20);
  const int method = static_cast<int>(state.range(0));
  FrameDiffOptions o;
  o.scale = 1.0;
  for (auto _ : state) {
    size_t boxes = 0;
    if (method == 0) {
      for (size_t i = 1; i < frames.size(); ++i) boxes += FrameDiffBoxes(frames[i - 1], frames[i], o).size();
    } else {
      cv::Ptr<cv::BackgroundSubtractor> subtractor =
          method == 1 ? cv::Ptr<cv::BackgroundSubtractor>(cv::createBackgroundSubtractorMOG2(500, 16, false))
                      : cv::Ptr<cv::BackgroundSubtractor>(cv::createBackgroundSubtractorKNN(500, 400, false));
      cv::Mat mask;
      for (const cv::Mat& frame : frames) {
        subtractor->apply(frame, mask);
        boxes += ComponentsToBoxes(mask, mask, o.min_area).size();
      }
    }
    benchmark::DoNotOptimize(boxes);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(frames.size()));
  state.SetLabel(method == 0 ? "framediff" : method == 1 ? "opencv MOG2" : "opencv KNN");
}
BENCHMARK(BM_ForegroundSequence)->DenseRange(0, 2)->ArgName("method")->Unit(benchmark::kMillisecond);

// bgsub over the same 20 decoded frames, at 1200 x 400 and resized to
// 320 x 240, one core: avdet's whole step (model, morphology, components,
// scores; method 0: MOG2, 1: KNN) against OpenCV's subtractor with the
// same connected components and no morphology (2: MOG2, 3: KNN), history
// 200 for all. The peers of bgsub (bench/peers.json).
void BM_BgSubSequence(benchmark::State& state) {
  std::vector<cv::Mat> frames = DecodedFrames(20);
  if (state.range(1) == 320) {
    for (cv::Mat& f : frames) cv::resize(f, f, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
  }
  const int method = static_cast<int>(state.range(0));
  BgSubOptions o;
  o.knn = method % 2 == 1;
  o.warmup = 0;
  for (auto _ : state) {
    size_t boxes = 0;
    if (method < 2) {
      BackgroundSubtraction model(o);
      for (const cv::Mat& frame : frames) boxes += model.Apply(frame).size();
    } else {
      cv::Ptr<cv::BackgroundSubtractor> subtractor =
          o.knn ? cv::Ptr<cv::BackgroundSubtractor>(cv::createBackgroundSubtractorKNN(200, 400, false))
                : cv::Ptr<cv::BackgroundSubtractor>(cv::createBackgroundSubtractorMOG2(200, 16, false));
      cv::Mat mask;
      for (const cv::Mat& frame : frames) {
        subtractor->apply(frame, mask);
        boxes += ComponentsToBoxes(mask, mask, o.min_area).size();
      }
    }
    benchmark::DoNotOptimize(boxes);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(frames.size()));
  state.SetLabel(std::string(method < 2 ? "avdet bgsub " : "opencv ") + (o.knn ? "KNN" : "MOG2"));
}
BENCHMARK(BM_BgSubSequence)
    ->ArgsProduct({{0, 1, 2, 3}, {320, 1200}})
    ->ArgNames({"method", "width"})
    ->Unit(benchmark::kMillisecond);

// A YOLOv5 output at 640 x 640 (25,200 candidates x 85), 40 of them cars
// above the thresholds: the detector's decoding and non-maximum suppression
// (the network itself is the user's model).
void BM_DecodeYoloV5(benchmark::State& state) {
  const int rows = 25200, cols = 85;
  std::vector<float> values(static_cast<size_t>(rows) * cols, 0.0f);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  for (int r = 0; r < rows; ++r) {
    float* row = &values[static_cast<size_t>(r) * cols];
    row[0] = u(rng) * 640, row[1] = u(rng) * 640, row[2] = 20 + u(rng) * 100, row[3] = 20 + u(rng) * 60;
    row[4] = r % 630 == 0 ? 0.9f : u(rng) * 0.05f;
    row[5 + 2] = r % 630 == 0 ? 0.9f : u(rng) * 0.1f;
  }
  const int sizes[3] = {1, rows, cols};
  const cv::Mat output(3, sizes, CV_32F, values.data());
  DetectorOptions o;
  o.model = "bench.onnx";
  for (auto _ : state) benchmark::DoNotOptimize(DecodeYolo(output, 0.5, 0, 220, o, o.model));
}
BENCHMARK(BM_DecodeYoloV5)->Unit(benchmark::kMillisecond);

// AV-Det's post-processing: a 300 x 100 heatmap with three blobs, scaled to
// 1200 x 400, thresholded at 0.5 and boxed.
void BM_HeatmapBoxes(benchmark::State& state) {
  cv::Mat heatmap(100, 300, CV_32F, cv::Scalar(0));
  for (const cv::Point c : {cv::Point(40, 50), cv::Point(150, 60), cv::Point(260, 40)}) {
    cv::circle(heatmap, c, 15, cv::Scalar(0.9), cv::FILLED);
  }
  cv::GaussianBlur(heatmap, heatmap, cv::Size(15, 15), 0);
  HeatmapOptions o;
  o.dir = ".";
  for (auto _ : state) benchmark::DoNotOptimize(HeatmapBoxes(heatmap, cv::Size(1200, 400), o));
}
BENCHMARK(BM_HeatmapBoxes)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avdet::baselines

BENCHMARK_MAIN();
