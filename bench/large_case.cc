#include "large_case.h"

#include "avdet/io/coco_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

namespace avdet::bench {

std::filesystem::path BenchDataDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d(AVDET_BENCH_DATA_DIR);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

void WriteLargeCase(const std::string& dir, const LargeCaseOptions& o) {
  std::filesystem::create_directories(dir);
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<int> image_of(1, o.images);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  struct Gt { int image; double x, y, w, h; };
  std::vector<Gt> gts(static_cast<size_t>(o.gt_boxes));
  for (Gt& g : gts) {
    g.image = image_of(rng);
    g.w = std::round(20 + 300 * unit(rng));
    g.h = std::round(15 + 150 * unit(rng));
    g.x = std::round((1200 - g.w) * unit(rng));
    g.y = std::round((400 - g.h) * unit(rng));
  }
  // Classes from a generator of their own, so that one class keeps the
  // boxes and scores of the single-class case.
  std::mt19937 class_rng(o.seed + 1);
  std::uniform_int_distribution<int> any_class(1, std::max(1, o.classes));
  static const char* kNames[] = {"car", "bus", "truck", "motorcycle", "bicycle", "van", "trailer", "tram"};
  auto class_name = [&](int id) {
    return o.classes == 1 ? std::string("vehicle")
                          : id <= 8 ? std::string(kNames[id - 1]) : "class" + std::to_string(id);
  };
  FILE* f = std::fopen((dir + "/gt.json").c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + dir + "/gt.json");
  std::fprintf(f, "{\"images\": [");
  for (int i = 1; i <= o.images; ++i) {
    std::fprintf(f, "%s{\"id\": %d, \"file_name\": \"scene%d/img_%06d_%d.jpg\", \"width\": 1200, \"height\": 400}",
                 i > 1 ? ", " : "", i, i % 9, i, 1600000000 + i * 200);
  }
  std::fprintf(f, "], \"annotations\": [");
  for (size_t k = 0; k < gts.size(); ++k) {
    const Gt& g = gts[k];
    std::fprintf(f, "%s{\"id\": %zu, \"image_id\": %d, \"category_id\": %d, \"bbox\": [%.0f, %.0f, %.0f, %.0f], \"area\": %.0f, \"iscrowd\": 0}",
                 k ? ", " : "", k + 1, g.image, 1 + static_cast<int>(k % std::max(1, o.classes)), g.x, g.y, g.w, g.h,
                 g.w * g.h);
  }
  std::fprintf(f, "], \"categories\": [");
  for (int c = 1; c <= std::max(1, o.classes); ++c) {
    std::fprintf(f, "%s{\"id\": %d, \"name\": \"%s\", \"supercategory\": \"vehicle\"}", c > 1 ? ", " : "", c,
                 class_name(c).c_str());
  }
  std::fprintf(f, "]}");
  std::fclose(f);

  f = std::fopen((dir + "/pred.json").c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + dir + "/pred.json");
  std::fprintf(f, "[");
  std::normal_distribution<double> jitter(0.0, 6.0);
  for (int k = 0; k < o.predictions; ++k) {
    double x, y, w, h;
    int image;
    int category = any_class(class_rng);
    if (k % 2 == 0) {  // half near a ground truth, half clutter
      const size_t source = static_cast<size_t>(k / 2) % gts.size();
      const Gt& g = gts[source];
      if (class_rng() % 10 != 0) category = 1 + static_cast<int>(source % std::max(1, o.classes));
      image = g.image;
      x = g.x + jitter(rng);
      y = g.y + jitter(rng);
      w = std::max(1.0, g.w + jitter(rng));
      h = std::max(1.0, g.h + jitter(rng));
    } else {
      image = image_of(rng);
      w = 10 + 200 * unit(rng);
      h = 10 + 100 * unit(rng);
      x = (1200 - w) * unit(rng);
      y = (400 - h) * unit(rng);
    }
    std::fprintf(f, "%s{\"image_id\": %d, \"category_id\": %d, \"bbox\": [%.17g, %.17g, %.17g, %.17g], \"score\": %.17g}",
                 k ? ", " : "", image, o.classes == 1 ? 1 : category, x, y, w, h, unit(rng));
  }
  std::fprintf(f, "]");
  std::fclose(f);
}

const std::string& CachedLargeCase(int images, int classes) {
  static std::map<std::pair<int, int>, std::string> dirs;
  auto it = dirs.find({images, classes});
  if (it == dirs.end()) {
    namespace fs = std::filesystem;
    const fs::path dir = BenchDataDir() /
                         ("avdet_bench_case_" + std::to_string(images) +
                          (classes == 1 ? std::string() : "_classes" + std::to_string(classes)));
    // The marker is written last: a case cut short is written again.
    if (!fs::exists(dir / "complete")) {
      WriteLargeCase(dir.string(), LargeCaseOptions{images, 2 * images, 4 * images, 7, classes});
      std::ofstream(dir / "complete") << "seed 7\n";
    }
    it = dirs.emplace(std::pair(images, classes), dir.string()).first;
  }
  return it->second;
}

const LargeCaseSets& CachedLargeCaseSets(int images) {
  static std::map<int, LargeCaseSets> cases;
  auto it = cases.find(images);
  if (it == cases.end()) {
    LargeCaseSets sets;
    const std::string& dir = CachedLargeCase(images);
    sets.gt = ReadCocoGroundTruth(dir + "/gt.json");
    sets.preds = ReadCocoResults(dir + "/pred.json", sets.gt);
    it = cases.emplace(images, std::move(sets)).first;
  }
  return it->second;
}

}  // namespace avdet::bench
