#include "avdet/metrics/bootstrap.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "avdet/metrics/average_precision.h"

namespace avdet {

bool BootstrapOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (resamples < 1 || resamples > kMaxResamples) {
    return fail("resamples must lie in [1, " + std::to_string(kMaxResamples) + "]");
  }
  if (!(confidence > 0 && confidence < 1)) return fail("confidence must lie in (0, 1)");
  return true;
}

std::vector<std::vector<uint16_t>> DrawResamples(size_t num_images, const BootstrapOptions& options) {
  std::mt19937_64 rng(options.seed);
  std::vector<std::vector<uint16_t>> weights(static_cast<size_t>(options.resamples),
                                             std::vector<uint16_t>(num_images, 0));
  for (auto& w : weights) {
    for (size_t k = 0; k < num_images; ++k) ++w[static_cast<size_t>(rng() % num_images)];
  }
  return weights;
}

std::optional<double> WeightedAveragePrecision(const MatchTable& table, std::span<const uint32_t> pooled,
                                               std::span<const uint16_t> weight_of, size_t t, Protocol protocol) {
  double positives = 0;
  for (size_t i = 0; i < table.NumImages(); ++i) positives += static_cast<double>(weight_of[i]) * table.NumPositives(i);
  if (positives == 0) return std::nullopt;
  std::vector<double> recall, precision;
  recall.reserve(pooled.size());
  precision.reserve(pooled.size());
  double tp = 0, fp = 0;
  for (uint32_t k : pooled) {
    const uint16_t w = weight_of[table.ImageOf(k)];
    if (w == 0) continue;
    const MatchOutcome o = table.Outcome(t, k);
    if (o == MatchOutcome::kIgnored) continue;
    (o == MatchOutcome::kTruePositive ? tp : fp) += w;
    recall.push_back(tp / positives);
    precision.push_back(ProtocolPrecision(tp, fp, protocol));
  }
  return IntegratePrecision(recall, precision, protocol);
}

std::optional<double> WeightedCenterDistance(std::span<const CenterDistanceImage> images,
                                             std::span<const uint16_t> weight_of) {
  double sum = 0, count = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    const CenterDistanceImage& m = images[i];
    if (weight_of[i] == 0 || m.num_gt == 0 || m.num_pred == 0) continue;
    sum += weight_of[i] * (m.distance_sum / m.num_pairs);
    count += weight_of[i];
  }
  return count > 0 ? std::optional<double>(sum / count) : std::nullopt;
}

std::optional<Interval> PercentileInterval(std::vector<double> values, double confidence) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {  // linear interpolation between order statistics
    const double pos = q * static_cast<double>(values.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(values.size() - 1, lo + 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  const double tail = (1 - confidence) / 2;
  return Interval{at(tail), at(1 - tail)};
}

}  // namespace avdet
