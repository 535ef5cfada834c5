#include "avdet/metrics/matching.h"

#include <algorithm>
#include <numeric>

namespace avdet {
bool NeedsAreaRange(std::span<const Detection> gts, const AreaRange& range) {
  for (const Detection& g : gts) {
    if (!g.ignore && !range.Contains(g.RangeArea())) return true;
  }
  return false;
}

void ApplyAreaRange(std::span<const Detection> gts, const AreaRange& range,
                    std::vector<Detection>* out) {
  out->assign(gts.begin(), gts.end());
  for (Detection& g : *out) g.ignore = g.ignore || !range.Contains(g.RangeArea());
}

int CountPositives(std::span<const Detection> gts) {
  return static_cast<int>(
      std::count_if(gts.begin(), gts.end(), [](const Detection& g) { return !g.ignore; }));
}

void MatchTable::AddImage(std::span<const double> scores, std::span<const uint32_t> file_order,
                          std::span<const MatchOutcome> outcomes, int num_positives) {
  const size_t n = scores.size();
  const uint32_t image = static_cast<uint32_t>(positives_.size());
  scores_.insert(scores_.end(), scores.begin(), scores.end());
  file_order_.insert(file_order_.end(), file_order.begin(), file_order.end());
  image_of_.insert(image_of_.end(), n, image);
  for (size_t t = 0; t < outcomes_.size(); ++t) {
    outcomes_[t].insert(outcomes_[t].end(), outcomes.begin() + t * n, outcomes.begin() + (t + 1) * n);
  }
  positives_.push_back(num_positives);
  offsets_.push_back(static_cast<uint32_t>(scores_.size()));
}

MatchTable MatchTable::Sized(size_t num_thresholds, std::span<const uint32_t> counts) {
  MatchTable table(num_thresholds);
  table.offsets_.resize(counts.size() + 1);
  for (size_t i = 0; i < counts.size(); ++i) table.offsets_[i + 1] = table.offsets_[i] + counts[i];
  const size_t total = table.offsets_.back();
  table.positives_.assign(counts.size(), 0);
  table.scores_.resize(total);
  table.file_order_.resize(total);
  table.image_of_.resize(total);
  for (size_t i = 0; i < counts.size(); ++i) {
    std::fill(table.image_of_.begin() + table.offsets_[i], table.image_of_.begin() + table.offsets_[i + 1],
              static_cast<uint32_t>(i));
  }
  for (auto& row : table.outcomes_) row.resize(total);
  return table;
}

void MatchTable::SetImage(size_t image, std::span<const double> scores,
                          std::span<const uint32_t> file_order,
                          std::span<const MatchOutcome> outcomes, int num_positives) {
  const size_t begin = offsets_[image];
  const size_t n = scores.size();
  std::copy(scores.begin(), scores.end(), scores_.begin() + begin);
  std::copy(file_order.begin(), file_order.end(), file_order_.begin() + begin);
  for (size_t t = 0; t < outcomes_.size(); ++t) {
    std::copy(outcomes.begin() + t * n, outcomes.begin() + (t + 1) * n, outcomes_[t].begin() + begin);
  }
  positives_[image] = num_positives;
}

void MatchTable::Append(const MatchTable& other) {
  const uint32_t base = static_cast<uint32_t>(scores_.size());
  const uint32_t image_base = static_cast<uint32_t>(positives_.size());
  scores_.insert(scores_.end(), other.scores_.begin(), other.scores_.end());
  file_order_.insert(file_order_.end(), other.file_order_.begin(), other.file_order_.end());
  for (uint32_t image : other.image_of_) image_of_.push_back(image_base + image);
  for (size_t t = 0; t < outcomes_.size(); ++t) {
    outcomes_[t].insert(outcomes_[t].end(), other.outcomes_[t].begin(), other.outcomes_[t].end());
  }
  positives_.insert(positives_.end(), other.positives_.begin(), other.positives_.end());
  for (size_t i = 1; i < other.offsets_.size(); ++i) offsets_.push_back(base + other.offsets_[i]);
}

void MatchCoco(const Matrix& iou, std::span<const Detection> preds,
               std::span<const Detection> gts, std::span<const double> thresholds,
               std::vector<MatchOutcome>* outcomes, const AreaRange& range) {
  const size_t num_preds = iou.rows();
  const size_t num_gts = gts.size();
  outcomes->assign(thresholds.size() * num_preds, MatchOutcome::kFalsePositive);

  // Visit ground truths non-ignored first, keeping file order within each
  // group (a stable partition), in arrays each thread keeps from image to
  // image.
  thread_local std::vector<size_t> gt_order;
  thread_local std::vector<char> gt_taken;
  gt_order.clear();
  for (size_t g = 0; g < num_gts; ++g) {
    if (!gts[g].ignore) gt_order.push_back(g);
  }
  for (size_t g = 0; g < num_gts; ++g) {
    if (gts[g].ignore) gt_order.push_back(g);
  }
  gt_taken.resize(num_gts);
  for (size_t t = 0; t < thresholds.size(); ++t) {
    std::fill(gt_taken.begin(), gt_taken.end(), char{0});
    for (size_t d = 0; d < num_preds; ++d) {
      double best = std::min(thresholds[t], 1.0 - 1e-10);
      long match = -1;  // position in gt_order
      for (size_t k = 0; k < num_gts; ++k) {
        const size_t g = gt_order[k];
        if (gt_taken[g] && !gts[g].crowd) continue;
        if (match > -1 && !gts[gt_order[match]].ignore && gts[g].ignore) break;
        if (iou(d, g) < best) continue;
        best = iou(d, g);
        match = static_cast<long>(k);
      }
      MatchOutcome& outcome = (*outcomes)[t * num_preds + d];
      if (match > -1) {
        const size_t g = gt_order[match];
        gt_taken[g] = 1;
        outcome = gts[g].ignore ? MatchOutcome::kIgnored : MatchOutcome::kTruePositive;
      } else {
        const double area = preds[d].box.Area();
        outcome = range.Contains(area) ? MatchOutcome::kFalsePositive : MatchOutcome::kIgnored;
      }
    }
  }
}

void MatchVoc(const Matrix& iou, std::span<const Detection> gts,
              std::span<const double> thresholds, std::vector<MatchOutcome>* outcomes) {
  const size_t num_preds = iou.rows();
  const size_t num_gts = gts.size();
  outcomes->assign(thresholds.size() * num_preds, MatchOutcome::kFalsePositive);

  // The candidate ground truth does not depend on the threshold.
  std::vector<long> best_gt(num_preds, -1);
  std::vector<double> best_iou(num_preds, -1.0);
  for (size_t d = 0; d < num_preds; ++d) {
    for (size_t g = 0; g < num_gts; ++g) {
      if (iou(d, g) > best_iou[d]) {  // strict: the first of equal IoUs wins
        best_iou[d] = iou(d, g);
        best_gt[d] = static_cast<long>(g);
      }
    }
  }
  std::vector<bool> gt_taken(num_gts);
  for (size_t t = 0; t < thresholds.size(); ++t) {
    std::fill(gt_taken.begin(), gt_taken.end(), false);
    for (size_t d = 0; d < num_preds; ++d) {
      MatchOutcome& outcome = (*outcomes)[t * num_preds + d];
      if (best_gt[d] < 0 || best_iou[d] < thresholds[t]) continue;  // false positive
      const size_t g = static_cast<size_t>(best_gt[d]);
      if (gts[g].ignore) {
        outcome = MatchOutcome::kIgnored;
      } else if (!gt_taken[g]) {
        gt_taken[g] = true;
        outcome = MatchOutcome::kTruePositive;
      }
    }
  }
}

}  // namespace avdet
