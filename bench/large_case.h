// A synthetic scoring case of any size, written as COCO ground truth and
// COCO results JSON the way Python's json module writes them (floats at
// full precision), for benchmarks of `avdet score`.
#pragma once

#include <filesystem>

#include <cstdint>
#include <string>

#include "avdet/core/dataset.h"

namespace avdet::bench {

// The folder where the benchmark programs keep the inputs they generate
// and reuse between runs: bench-data/ in the build tree (never /tmp), so
// that removing the build removes them; created on first use.
std::filesystem::path BenchDataDir();

struct LargeCaseOptions {
  int images = 50000;
  int gt_boxes = 100000;
  int predictions = 200000;
  uint32_t seed = 7;
  // Classes (car, bus, truck, motorcycle, ... on category ids 1..classes):
  // ground-truth box k has class k mod classes, a prediction near it the
  // same class nine times in ten; 1 writes the one class "vehicle".
  int classes = 1;
};

// Writes <dir>/gt.json and <dir>/pred.json.
void WriteLargeCase(const std::string& dir, const LargeCaseOptions& options);

// The case of `images` images read into memory once per process (the ground
// truth and the predictions as avdet reads them), for the benchmarks of the
// stages after the reading.
struct LargeCaseSets {
  GroundTruthSet gt;
  PredictionSet preds;
};
const LargeCaseSets& CachedLargeCaseSets(int images);

// The directory of the case of `images` images (2 ground-truth boxes and 4
// predictions per image, seed 7) in the system temp dir, written on first
// use in this process unless a complete one is there.
const std::string& CachedLargeCase(int images, int classes = 1);

}  // namespace avdet::bench
