// Synthetic dataset benchmarks: one frame, one second of 7-channel audio,
// and the whole default demo dataset (3 scenes of 1 minute, one handheld).
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <filesystem>
#include <vector>

#include "avdet/synth/audio_synth.h"
#include "avdet/synth/dataset_writer.h"
#include "avdet/synth/render.h"
#include "avdet/synth/scene.h"
#include "large_case.h"

namespace avdet::synth {
namespace {

Scene BenchScene(bool dynamic, double duration_s = 60) {
  SceneOptions options;
  options.duration_s = duration_s;
  options.dynamic = dynamic;
  options.seed = 5;
  return GenerateScene(options);
}

// 30 frames spread over the scene, in turn, so that the figure does not
// depend on how many iterations the run takes.
void BM_RenderFrame(benchmark::State& state) {
  cv::setNumThreads(1);
  const Scene scene = BenchScene(state.range(0) != 0);
  const FrameRenderer renderer(scene);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.Render((k++ % 30) * (scene.NumFrames() / 30)));
}
BENCHMARK(BM_RenderFrame)->Arg(0)->Arg(1)->ArgName("handheld")->Iterations(30)->Unit(benchmark::kMillisecond);

void BM_RenderAudioSecond(benchmark::State& state) {
  const Scene scene = BenchScene(false, 3600);  // longer than any run of this loop
  AudioSynthesizer synth(scene);
  std::vector<float> out(44100 * 7);
  int64_t first = 0;
  for (auto _ : state) {
    synth.Render(first, 44100, out.data());
    first = (first + 44100) % scene.NumSamples();
    if (first == 0) state.SkipWithError("the benchmark scene is too short");
  }
  state.SetItemsProcessed(state.iterations() * 44100);
}
BENCHMARK(BM_RenderAudioSecond)->Iterations(30)->Unit(benchmark::kMillisecond);

void BM_WriteDemoDataset(benchmark::State& state) {
  const std::string dir = (::avdet::bench::BenchDataDir() / "avdet_bench_synth").string();
  for (auto _ : state) {
    DatasetOptions options;  // the defaults: the main job's demo dataset
    options.out_dir = dir;
    WriteSyntheticDataset(options);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteDemoDataset)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// One static scene of 10 seconds (150 frames, one WAV), on one thread.
void BM_WriteSmallDataset(benchmark::State& state) {
  const std::string dir = (::avdet::bench::BenchDataDir() / "avdet_bench_synth_small").string();
  for (auto _ : state) {
    DatasetOptions options;
    options.out_dir = dir;
    options.scenes = 1;
    options.dynamic_scenes = 0;
    options.minutes = 10.0 / 60;
    options.threads = 1;
    WriteSyntheticDataset(options);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteSmallDataset)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace avdet::synth

BENCHMARK_MAIN();
