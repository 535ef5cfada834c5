// The volume heuristic's cost against libsndfile's own reading cost, on a
// 7-channel 44.1 kHz 16-bit recording of 2 or 70 minutes written once by the
// benchmark (the 70-minute one is 2.6 GB, in the system temp dir, kept
// between runs).
//
//   BM_ReadOnly        sf_readf_float over the whole file, nothing else
//   BM_WindowVolumes   the heuristic's pass: 1 s windows at 5 Hz (21,000
//                      images in 70 minutes), RMS per channel, the
//                      recording's maximum
// The ratio of the two is the heuristic's overhead over reading.
//   BM_SrpPhatSnippet  the srp-phat baseline's steered power of one image's
//                      snippet (0.2 s of 7 channels, the defaults: 1024-
//                      sample frames, 16-times interpolated correlations of
//                      21 pairs, 1440 azimuths), in memory
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <map>
#include <random>
#include <vector>

#include "avdet/audio/srp_phat.h"
#include "avdet/audio/volume.h"
#include "avdet/io/audio_file.h"
#include "large_case.h"

namespace avdet {
namespace {

std::string Recording(int minutes) {
  static std::map<int, std::string> paths;
  if (auto it = paths.find(minutes); it != paths.end()) return it->second;
  const std::string path = [minutes] {
    const std::string p = (::avdet::bench::BenchDataDir() /
                           ("avdet_bench_" + std::to_string(minutes) + "min_7ch.wav")).string();
    const int64_t frames = int64_t{minutes} * 60 * 44100;
    std::error_code ec;
    if (std::filesystem::exists(p, ec)) {
      AudioReader r(p);
      if (r.frames() == frames && r.channels() == 7) return p;
    }
    AudioWriter w(p, AudioFormat{44100, 7, SampleEncoding::kPcm16}, frames);
    std::mt19937 rng(1);
    std::vector<float> block(44100 * 7);
    for (int64_t done = 0; done < frames; done += 44100) {
      const double level = 0.05 + 0.3 * std::fabs(std::sin(static_cast<double>(done) / 44100.0 / 20.0));
      for (float& x : block) x = static_cast<float>(level * (static_cast<double>(rng()) / rng.max() - 0.5));
      w.Write(block.data(), 44100);
    }
    w.Close();
    return p;
  }();
  paths[minutes] = path;
  return path;
}

void BM_ReadOnly(benchmark::State& state) {
  const std::string path = Recording(static_cast<int>(state.range(0)));
  std::vector<float> block((1 << 16) * 7);
  for (auto _ : state) {
    AudioReader reader(path);
    int64_t total = 0;
    for (int64_t n; (n = reader.Read(block.data(), 1 << 16)) > 0;) total += n;
    benchmark::DoNotOptimize(total);
  }
}
BENCHMARK(BM_ReadOnly)->Arg(2)->Arg(70)->ArgName("minutes")->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_WindowVolumes(benchmark::State& state) {
  const int minutes = static_cast<int>(state.range(0));
  const std::string path = Recording(minutes);
  std::vector<double> centres;
  for (int i = 0; i < minutes * 60 * 5; ++i) centres.push_back(i / 5.0);
  for (auto _ : state) {
    AudioReader reader(path);
    benchmark::DoNotOptimize(WindowVolumes(reader, centres, VolumeOptions{}).max_magnitude);
  }
}
BENCHMARK(BM_WindowVolumes)->Arg(2)->Arg(70)->ArgName("minutes")->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_SrpPhatSnippet(benchmark::State& state) {
  std::vector<cv::Vec3d> mics;
  for (int m = 0; m < 6; ++m) {
    const double a = m * std::numbers::pi / 3;
    mics.emplace_back(0.045 * std::cos(a), 0.07, 0.045 * std::sin(a));
  }
  mics.emplace_back(0, 0.07, 0);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0, 0.1f);
  std::vector<float> snippet(8820 * mics.size());
  for (float& s : snippet) s = noise(rng);
  const SteeredPowerOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(SrpPhat(snippet, 44100, mics, options));
}
BENCHMARK(BM_SrpPhatSnippet)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace avdet

BENCHMARK_MAIN();
