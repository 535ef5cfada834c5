// The bootstrap behind `avdet tables`: 1,000 resamples over 300 images for
// 10 rows (AP at three thresholds and CD per resample), on one core. The
// per-image measurements are computed once per row; resamples only re-weight
// them.
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "avdet/report/paper_tables.h"
#include "large_case.h"

namespace avdet {
namespace {

std::string Case() {
  static const std::string dir = [] {
    const std::string d = (::avdet::bench::BenchDataDir() / "avdet_bench_tables").string();
    std::filesystem::create_directories(d);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    nlohmann::json images = nlohmann::json::array(), annotations = nlohmann::json::array(), rows = nlohmann::json::array();
    std::vector<std::array<double, 4>> boxes;
    std::vector<int> owner;
    for (int i = 1; i <= 300; ++i) {
      images.push_back({{"id", i}, {"file_name", (i % 5 ? "static/" : "scene_handheld/") + std::to_string(i) + ".jpg"}, {"width", 1200}, {"height", 400}});
      for (int k = 0; k < 1 + static_cast<int>(u(rng) * 2); ++k) {
        const std::array<double, 4> b = {u(rng) * 1000, 150 + u(rng) * 150, 60 + u(rng) * 120, 30 + u(rng) * 40};
        annotations.push_back({{"id", annotations.size() + 1}, {"image_id", i}, {"category_id", 1}, {"bbox", b}, {"iscrowd", 0}});
        boxes.push_back(b);
        owner.push_back(i);
      }
    }
    std::ofstream(d + "/gt.json") << nlohmann::json{{"images", images}, {"annotations", annotations},
                                                    {"categories", nlohmann::json::array({{{"id", 1}, {"name", "vehicle"}}})}};
    for (int r = 0; r < 10; ++r) {
      nlohmann::json p = nlohmann::json::array();
      std::normal_distribution<double> jitter(0, 5 + 3 * r);
      for (size_t k = 0; k < boxes.size(); ++k) {
        if (u(rng) < 0.15) continue;  // a miss
        const auto& b = boxes[k];
        p.push_back({{"image_id", owner[k]}, {"category_id", 1},
                     {"bbox", {b[0] + jitter(rng), b[1] + jitter(rng), b[2], b[3]}}, {"score", u(rng)}});
      }
      for (int i = 1; i <= 300; ++i) {
        if (u(rng) < 0.5) p.push_back({{"image_id", i}, {"category_id", 1}, {"bbox", {u(rng) * 1000, 100, 80, 40}}, {"score", u(rng)}});
      }
      std::ofstream(d + "/row" + std::to_string(r) + ".json") << p;
      rows.push_back({{"name", "row " + std::to_string(r)}, {"group", "self-supervised"}, {"predictions", "row" + std::to_string(r) + ".json"}});
    }
    std::ofstream(d + "/manifest.json") << nlohmann::json{{"ground_truth", "gt.json"}, {"rows", rows}};
    return d;
  }();
  return dir;
}

void BM_Bootstrap1000x300x10(benchmark::State& state) {
  const Manifest manifest = ReadManifest(Case() + "/manifest.json");
  TableOptions options;
  options.bootstrap.resamples = 1000;
  options.evaluation.num_threads = 1;
  for (auto _ : state) benchmark::DoNotOptimize(BuildPaperTable(manifest, options).rows.size());
}
BENCHMARK(BM_Bootstrap1000x300x10)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

}  // namespace
}  // namespace avdet

BENCHMARK_MAIN();
