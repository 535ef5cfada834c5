// Bootstrap confidence intervals over images, from the per-image
// measurements (match records and CD measurements): a resample draws the
// split's images with replacement, and each image's predictions and ground
// truths count as many times as it was drawn. Boxes are never re-matched.
//
// With multiplicities, the copies of a prediction are taken as adjacent in
// the pooled order; each run of copies adds its TPs or FPs at once, which
// leaves the interpolated AP exactly as if the copies were listed one by
// one (the envelope reads the end of a run of TPs, and FPs only lower
// precision at an unchanged recall). Among tied scores from different
// images, copies keep the pooled order of their originals.
//
// Resamples are drawn once per split from the seed and shared by every row,
// so the same resamples compare rows (a paired bootstrap).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "avdet/metrics/center_distance.h"
#include "avdet/metrics/matching.h"
#include "avdet/metrics/protocol.h"

namespace avdet {

// The most resamples a bootstrap draws (each holds a weight per image).
inline constexpr int kMaxResamples = 100000;

struct BootstrapOptions {
  int resamples = 1000;
  uint64_t seed = 1;
  double confidence = 0.95;  // the interval's coverage
  bool IsValid(std::string* error) const;
};

// weights[r][i]: how often image images[i] was drawn in resample r.
std::vector<std::vector<uint16_t>> DrawResamples(size_t num_images, const BootstrapOptions& options);

// AP at `threshold_index` with each image weighted (weight_of[image], global
// image index); nullopt when the weighted number of positives is 0.
std::optional<double> WeightedAveragePrecision(const MatchTable& table, std::span<const uint32_t> pooled,
                                               std::span<const uint16_t> weight_of, size_t threshold_index,
                                               Protocol protocol);

// CD with each image weighted; nullopt when no weighted image has both sides.
std::optional<double> WeightedCenterDistance(std::span<const CenterDistanceImage> images,
                                             std::span<const uint16_t> weight_of);

struct Interval {
  double low = 0, high = 0;
};
// The central `confidence` interval of the defined values; nullopt if none.
std::optional<Interval> PercentileInterval(std::vector<double> values, double confidence);

}  // namespace avdet
