// Baseline benchmarks at 1200 x 400 on one core: the steps of framediff,
// framediff and flow per frame pair, JPEG decoding, and a whole framediff
// run over a JPEG sequence against decoding the same JPEGs.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/components.h"
#include "avdet/synth/render.h"
#include "avdet/synth/scene.h"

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
    f.dir = (std::filesystem::temp_directory_path() / "avdet_bench_frames").string();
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

}  // namespace
}  // namespace avdet::baselines

BENCHMARK_MAIN();
