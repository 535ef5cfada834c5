// The reference models' speed (models/teacher.h, models/student.h) at the
// default input sizes (image 150 x 50, six 64 x 32 spectrograms): training
// pairs or frames per second and predicted images per second, on one and
// two libtorch threads (OpenBLAS's own threads off, as the program runs it:
// scripts/bench.sh sets OPENBLAS_NUM_THREADS=1).
#include <benchmark/benchmark.h>

#include <random>

#include "avdet/models/student.h"
#include "avdet/models/teacher.h"

namespace avdet::models {
namespace {

PairSet RandomSet(int n) {
  PairSet set;
  std::mt19937 random(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  set.images.resize(static_cast<size_t>(n) * set.image_floats());
  set.spectra.resize(static_cast<size_t>(n) * set.spec_floats());
  for (float& v : set.images) v = u(random) * 4 - 2;
  for (float& v : set.spectra) v = u(random);
  for (int i = 0; i < n; ++i) {
    set.keys.push_back("s/img_" + std::to_string(i));
    set.labels.push_back(i % 2);
    set.widths.push_back(1200);
    set.heights.push_back(400);
  }
  return set;
}

void BM_TeacherTrain(benchmark::State& state) {
  const PairSet pairs = RandomSet(128);
  Teacher teacher(pairs.input, 64, 1);
  TrainOptions train;
  train.epochs = 1;
  train.threads = static_cast<int>(state.range(0));
  double samples = 0;
  for (auto _ : state) {
    teacher.Train(pairs, train, [&](const EpochProgress&) {});
    samples += pairs.size() * 1.5;  // with the cross Negatives (half the pairs are Positive)
  }
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TeacherTrain)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TeacherPredict(benchmark::State& state) {
  const PairSet pairs = RandomSet(128);
  const Teacher teacher(pairs.input, 64, 1);
  for (auto _ : state) benchmark::DoNotOptimize(teacher.Heatmaps(pairs, static_cast<int>(state.range(0))));
  state.counters["images_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * pairs.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TeacherPredict)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StudentTrain(benchmark::State& state) {
  const PairSet frames = RandomSet(128);
  StudentOptions options;
  options.input = state.range(1) ? StudentInput::kImage : StudentInput::kAudio;
  Student student(frames.input, options, 1);
  std::vector<std::vector<Box>> boxes(frames.size(), std::vector<Box>{Box{500, 150, 90, 40}});
  TrainOptions train;
  train.epochs = 1;
  train.batch_size = 32;
  train.threads = static_cast<int>(state.range(0));
  for (auto _ : state) student.Train(frames, boxes, train);
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * frames.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudentTrain)
    ->ArgNames({"threads", "image"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_StudentPredict(benchmark::State& state) {
  const PairSet frames = RandomSet(128);
  const Student student(frames.input, StudentOptions{}, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(student.Predict(frames, StudentPredictOptions{}, static_cast<int>(state.range(0))));
  }
  state.counters["images_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * frames.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StudentPredict)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace avdet::models

BENCHMARK_MAIN();
