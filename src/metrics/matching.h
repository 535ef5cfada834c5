// Per-image greedy matching of predictions to ground truth, the first of
// the two evaluation stages. Its records (ImageMatches) merge across
// images, splits and shards; average_precision.h combines them.
//
// Requires: predictions in evaluation order (descending score, ties in
// results-file order), `iou` computed for them (rows) against `gts`
// (columns, file order), thresholds in (0, 1].
//
//   MatchCoco: pycocotools COCOeval.evaluateImg. Ground truths are visited
//     non-ignored first; a match needs IoU >= min(t, 1 - 1e-10); among equal
//     IoUs the last visited wins; a non-crowd ground truth takes one match, a
//     crowd one any number; once a non-ignored match is held, ignored ground
//     truths are not considered. A prediction matched to an ignored ground
//     truth, or unmatched with an area outside [0, 1e10], is ignored.
//   MatchVoc: Pascal VOC devkit. The ground truth of highest IoU (the first
//     on ties, ignored ones included) is the candidate; with IoU >= t it is a
//     true positive if untaken, ignored if "difficult" (or crowd), and a
//     false positive if already taken; below t a false positive.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/matrix.h"

namespace avdet {

enum class MatchOutcome : uint8_t { kFalsePositive = 0, kTruePositive = 1, kIgnored = 2 };

struct ImageMatches {
  std::vector<double> scores;          // predictions in evaluation order
  std::vector<uint32_t> file_order;    // their positions in the results file
  std::vector<MatchOutcome> outcomes;  // thresholds x predictions, row-major
  int num_positives = 0;               // ground truths that are not ignored

  size_t num_predictions() const { return scores.size(); }
  MatchOutcome at(size_t threshold_index, size_t prediction) const {
    return outcomes[threshold_index * scores.size() + prediction];
  }
};

void MatchCoco(const Matrix& iou, std::span<const Detection> preds,
               std::span<const Detection> gts, std::span<const double> thresholds,
               ImageMatches* out);

void MatchVoc(const Matrix& iou, std::span<const Detection> gts,
              std::span<const double> thresholds, ImageMatches* out);

}  // namespace avdet
