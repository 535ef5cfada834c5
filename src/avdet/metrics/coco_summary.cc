#include "avdet/metrics/coco_summary.h"

#include "avdet/metrics/average_precision.h"

namespace avdet {
namespace {

constexpr std::array<AreaRange, 4> kAreas = {kAreaAll, kAreaSmall, kAreaMedium, kAreaLarge};
constexpr std::array<int, 3> kMaxDets = {1, 10, 100};

// np.mean(s[s > -1]) over `values` in numpy's order; nullopt when none is defined.
std::optional<double> MeanDefined(const std::vector<double>& values) {
  std::vector<double> defined;
  defined.reserve(values.size());
  for (double v : values) {
    if (v > -1) defined.push_back(v);
  }
  if (defined.empty()) return std::nullopt;
  return NumpySum(defined) / static_cast<double>(defined.size());
}

}  // namespace

std::vector<double> NumpyLinspace(double start, double stop, size_t num) {
  std::vector<double> out(num);
  if (num == 0) return out;
  if (num == 1) {
    out[0] = start;
    return out;
  }
  const double step = (stop - start) / static_cast<double>(num - 1);
  for (size_t k = 0; k < num; ++k) out[k] = static_cast<double>(k) * step + start;
  out[num - 1] = stop;
  return out;
}

const std::vector<double>& CocoIouThresholds() {
  static const std::vector<double> thresholds = NumpyLinspace(0.5, 0.95, 10);
  return thresholds;
}

std::vector<CocoAccumulation> AccumulateCoco(const PredictionSet& preds, const GroundTruthSet& gt,
                                             const std::vector<Split>& splits,
                                             const LabelSelection& labels, int num_threads) {
  const std::vector<double>& thresholds = CocoIouThresholds();
  const size_t num_t = thresholds.size();
  std::vector<CocoAccumulation> out(splits.size());
  for (CocoAccumulation& acc : out) {
    acc.num_thresholds = num_t;
    acc.precision.assign(CocoAccumulation::kAreas * CocoAccumulation::kMaxDets * num_t *
                             CocoAccumulation::kRecallPoints,
                         0.0);
    acc.recall.assign(CocoAccumulation::kAreas * CocoAccumulation::kMaxDets * num_t, 0.0);
  }
  std::vector<std::vector<bool>> in_split(splits.size(), std::vector<bool>(gt.NumImages()));
  for (size_t s = 0; s < splits.size(); ++s) {
    for (size_t i = 0; i < gt.NumImages(); ++i) in_split[s][i] = splits[s].Contains(gt.images()[i]);
  }

  EvaluationOptions options;
  options.protocol = Protocol::kCoco;
  options.iou_thresholds = thresholds;
  options.max_dets = kMaxDets.back();
  options.keep_curves = false;
  options.num_threads = num_threads;
  options.labels = labels;
  options.center_distance_enabled = false;
  std::vector<double> recall, precision, q;
  for (size_t a = 0; a < kAreas.size(); ++a) {
    options.area_range = kAreas[a];
    const ImageEvaluations images = EvaluateImages(preds, gt, options);
    const MatchTable& table = images.matches;
    const std::vector<uint32_t> pooled = PooledOrder(table, Protocol::kCoco);
    for (size_t s = 0; s < splits.size(); ++s) {
      int64_t positives = 0;
      for (size_t i = 0; i < table.NumImages(); ++i) {
        if (in_split[s][i]) positives += table.NumPositives(i);
      }
      CocoAccumulation& acc = out[s];
      for (size_t m = 0; m < kMaxDets.size(); ++m) {
        for (size_t t = 0; t < num_t; ++t) {
          double* p = &acc.precision[((a * CocoAccumulation::kMaxDets + m) * num_t + t) *
                                     CocoAccumulation::kRecallPoints];
          double& r = acc.recall[(a * CocoAccumulation::kMaxDets + m) * num_t + t];
          if (positives == 0) {
            std::fill(p, p + CocoAccumulation::kRecallPoints, -1.0);
            r = -1.0;
            continue;
          }
          recall.clear();
          precision.clear();
          int64_t tp = 0, fp = 0;
          for (uint32_t k : pooled) {
            const uint32_t image = table.ImageOf(k);
            if (!in_split[s][image] || k - table.Begin(image) >= static_cast<uint32_t>(kMaxDets[m])) continue;
            const MatchOutcome outcome = table.Outcome(t, k);
            if (outcome == MatchOutcome::kIgnored) continue;
            outcome == MatchOutcome::kTruePositive ? ++tp : ++fp;
            recall.push_back(static_cast<double>(tp) / static_cast<double>(positives));
            precision.push_back(ProtocolPrecision(static_cast<double>(tp), static_cast<double>(fp), Protocol::kCoco));
          }
          r = recall.empty() ? 0.0 : recall.back();
          CocoInterpolatedAp(recall, precision, &q);
          std::copy(q.begin(), q.end(), p);
        }
      }
    }
  }
  return out;
}

CocoSummary SummarizeCoco(std::span<const CocoAccumulation* const> classes) {
  CocoSummary summary;
  if (classes.empty()) {
    summary.reasons.fill("no class to summarise");
    return summary;
  }
  const size_t num_t = classes.front()->num_thresholds;
  const std::vector<double>& thresholds = CocoIouThresholds();
  auto threshold_index = [&](double value) -> std::optional<size_t> {
    for (size_t t = 0; t < num_t; ++t) {
      if (thresholds[t] == value) return t;
    }
    return std::nullopt;
  };
  // Precision values in numpy's order of precision[t, r, k, a, m] with t
  // (all or one), r and k varying, then their defined mean.
  auto ap = [&](std::optional<size_t> only_t, size_t a, size_t m) {
    std::vector<double> values;
    for (size_t t = 0; t < num_t; ++t) {
      if (only_t && t != *only_t) continue;
      for (size_t r = 0; r < CocoAccumulation::kRecallPoints; ++r) {
        for (const CocoAccumulation* c : classes) values.push_back(c->Precision(a, m, t, r));
      }
    }
    return MeanDefined(values);
  };
  auto ar = [&](size_t a, size_t m) {
    std::vector<double> values;
    for (size_t t = 0; t < num_t; ++t) {
      for (const CocoAccumulation* c : classes) values.push_back(c->Recall(a, m, t));
    }
    return MeanDefined(values);
  };
  const std::optional<size_t> t50 = threshold_index(0.5), t75 = threshold_index(0.75);
  summary.stats[0] = ap(std::nullopt, 0, 2);
  summary.stats[1] = t50 ? ap(t50, 0, 2) : std::nullopt;
  summary.stats[2] = t75 ? ap(t75, 0, 2) : std::nullopt;
  summary.stats[3] = ap(std::nullopt, 1, 2);
  summary.stats[4] = ap(std::nullopt, 2, 2);
  summary.stats[5] = ap(std::nullopt, 3, 2);
  summary.stats[6] = ar(0, 0);
  summary.stats[7] = ar(0, 1);
  summary.stats[8] = ar(0, 2);
  summary.stats[9] = ar(1, 2);
  summary.stats[10] = ar(2, 2);
  summary.stats[11] = ar(3, 2);
  constexpr std::array<const char*, 12> kRange = {"", "", "", " in the small range", " in the medium range",
                                                  " in the large range", "", "", "", " in the small range",
                                                  " in the medium range", " in the large range"};
  for (size_t k = 0; k < 12; ++k) {
    if (!summary.stats[k]) summary.reasons[k] = std::string("no ground-truth boxes") + kRange[k];
  }
  return summary;
}

}  // namespace avdet
