// The whole `avdet score` process (start-up, reading both files, scoring at
// IoU 0.1, 0.2, 0.3 under coco, the report), spawned as users run it, on
// the large case of 5,000 or 50,000 images (2 ground-truth boxes and 4
// predictions per image). Wall time per run; the counter max_rss_MB is the
// child's peak memory (the largest over the runs). The files are read once
// before timing: the figures are for inputs already in the page cache.
// pycocotools' time on the 50,000-image case is the peer (bench/peers.json).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "large_case.h"

extern char** environ;

namespace avdet::bench {
namespace {

void Warm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buffer(1 << 20);
  while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()))) {
  }
}

// Runs `avdet score` on the case `dir` with `extra` flags as the timed loop.
void RunScoreProcess(benchmark::State& state, const std::string& dir, const std::vector<std::string>& extra) {
  const std::string gt = dir + "/gt.json", pred = dir + "/pred.json";
  Warm(gt);
  Warm(pred);
  const std::string out = dir + "/report.out";
  std::vector<std::string> args = {AVDET_BINARY, "score", "--gt", gt, "--pred", pred, "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  double max_rss_mb = 0;
  for (auto _ : state) {
    pid_t pid = 0;
    if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
      state.SkipWithError("cannot start avdet");
      break;
    }
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("avdet score failed");
      break;
    }
    max_rss_mb = std::max(max_rss_mb, usage.ru_maxrss / 1024.0);
  }
  state.counters["max_rss_MB"] = max_rss_mb;
  std::error_code ec;
  state.counters["output_kB"] = static_cast<double>(std::filesystem::file_size(out, ec)) / 1024.0;
  std::filesystem::remove(out, ec);
}

// The same with --timing, stderr kept: each stage's median wall time over
// the runs as a counter "<stage>_ms" (spaces as underscores), and the peak
// memory by its end as "<stage>_peak_MiB".
void BM_ScoreProcessStages(benchmark::State& state) {
  const std::string dir = CachedLargeCase(static_cast<int>(state.range(0)));
  const std::string gt = dir + "/gt.json", pred = dir + "/pred.json";
  Warm(gt);
  Warm(pred);
  const std::string out = dir + "/report.out", err = dir + "/timing.err";
  std::vector<std::string> args = {AVDET_BINARY, "score", "--gt", gt, "--pred", pred, "--out", out,
                                   "--timing", "--threads", std::to_string(state.range(1))};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::map<std::string, std::vector<double>> ms, peak;
  for (auto _ : state) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int started = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (started != 0) {
      state.SkipWithError("cannot start avdet");
      break;
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("avdet score failed");
      break;
    }
    state.PauseTiming();
    std::ifstream in(err);
    for (std::string line; std::getline(in, line);) {
      // "avdet: <stage>   12.3 ms  peak   45.6 MiB"
      const size_t at = line.find(" ms");
      if (line.rfind("avdet: ", 0) != 0 || at == std::string::npos) continue;
      size_t number = line.find_last_of(' ', at - 1);
      std::string name = line.substr(7, number - 7);
      while (!name.empty() && name.back() == ' ') name.pop_back();
      for (char& c : name) c = c == ' ' || c == ',' || c == '(' || c == ')' ? '_' : c;
      ms[name].push_back(std::stod(line.substr(number + 1, at - number - 1)));
      const size_t p = line.find("peak ");
      if (p != std::string::npos) peak[name].push_back(std::stod(line.substr(p + 5)));
    }
    state.ResumeTiming();
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  for (const auto& [name, values] : ms) state.counters[name + "_ms"] = median(values);
  for (const auto& [name, values] : peak) state.counters[name + "_peak_MiB"] = median(values);
  std::error_code ec;
  std::filesystem::remove(out, ec);
  std::filesystem::remove(err, ec);
}

void BM_ScoreProcess(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0))), {});
}

// The JSON report (PR curves at the protocol's points) beside the table.
void BM_ScoreProcessJson(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0))), {"--format", "json"});
}

// The table with --threads N: 1 (everything on one core) and 2 (the
// predictions opened while the ground truth is read, matching split).
void BM_ScoreProcessThreads(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0))), {"--threads", std::to_string(state.range(1))});
}

// The error breakdown (--errors) beside the plain table: TIDE's fixes
// re-rank the per-image records, they never re-match.
void BM_ScoreProcessErrors(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0))), {"--errors"});
}

// Four classes: every box pooled (no class option), the four selected and
// pooled, and each of the four on its own (--per-class).
void BM_ScoreProcessFourClassesPooled(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0)), 4), {});
}
void BM_ScoreProcessFourClassesSelected(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0)), 4),
                  {"--classes", "car,bus,truck,motorcycle"});
}
void BM_ScoreProcessFourClassesPerClass(benchmark::State& state) {
  RunScoreProcess(state, CachedLargeCase(static_cast<int>(state.range(0)), 4), {"--per-class"});
}
BENCHMARK(BM_ScoreProcess)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessThreads)->Args({50000, 1})->Args({50000, 2})->ArgNames({"images", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessStages)->Args({50000, 1})->Args({50000, 2})->ArgNames({"images", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessErrors)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessJson)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessFourClassesPooled)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessFourClassesSelected)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScoreProcessFourClassesPerClass)->Arg(5000)->Arg(50000)->ArgName("images")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace avdet::bench

BENCHMARK_MAIN();
