// Per-image greedy matching of predictions to ground truth, the first of
// the two evaluation stages, and the table its records are kept in.
//
// Requires: predictions in evaluation order (descending score, ties in
// results-file order), `iou` computed for them (rows) against `gts`
// (columns, file order), thresholds in (0, 1]. Both functions fill
// `outcomes` with thresholds x predictions, row-major.
//
//   MatchCoco: pycocotools COCOeval.evaluateImg. Ground truths are visited
//     non-ignored first; a match needs IoU >= min(t, 1 - 1e-10); among equal
//     IoUs the last visited wins; a non-crowd ground truth takes one match, a
//     crowd one any number; once a non-ignored match is held, ignored ground
//     truths are not considered. A prediction matched to an ignored ground
//     truth, or unmatched with an area outside the area range (default
//     pycocotools' "all", [0, 1e10], bounds inclusive), is ignored. Ground
//     truth outside the range must come in already marked ignored
//     (ApplyAreaRange).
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

// A COCO area range, bounds inclusive: pycocotools' "all", "small",
// "medium" and "large" are [0, 1e10], [0, 32^2], [32^2, 96^2], [96^2, 1e10].
struct AreaRange {
  double min = 0.0;
  double max = 1e10;
  bool Contains(double area) const { return area >= min && area <= max; }
  friend bool operator==(const AreaRange&, const AreaRange&) = default;
};

// pycocotools' four area ranges, in the order of its areaRngLbl.
inline constexpr AreaRange kAreaAll{0.0, 1e10};
inline constexpr AreaRange kAreaSmall{0.0, 32.0 * 32.0};
inline constexpr AreaRange kAreaMedium{32.0 * 32.0, 96.0 * 96.0};
inline constexpr AreaRange kAreaLarge{96.0 * 96.0, 1e10};

// True if some ground truth of `gts` that is not yet ignored lies outside
// `range` (by Detection::RangeArea()).
bool NeedsAreaRange(std::span<const Detection> gts, const AreaRange& range);
// `gts` copied into *out with those outside `range` marked ignored, as
// pycocotools' evaluateImg sets gt["_ignore"].
void ApplyAreaRange(std::span<const Detection> gts, const AreaRange& range,
                    std::vector<Detection>* out);

void MatchCoco(const Matrix& iou, std::span<const Detection> preds,
               std::span<const Detection> gts, std::span<const double> thresholds,
               std::vector<MatchOutcome>* outcomes, const AreaRange& range = kAreaAll);

void MatchVoc(const Matrix& iou, std::span<const Detection> gts,
              std::span<const double> thresholds, std::vector<MatchOutcome>* outcomes);

// Ground truths that count as positives (not ignored).
int CountPositives(std::span<const Detection> gts);

// Match records of many images, stored flat. Image i's predictions have
// the flat indices Begin(i) .. End(i) - 1, in evaluation order. Tables
// merge by appending (shards, threads); AP is computed from them.
class MatchTable {
 public:
  explicit MatchTable(size_t num_thresholds = 1) : outcomes_(num_thresholds) {}

  // A table laid out in advance for images with the given prediction
  // counts, filled in any order (from several threads) by SetImage.
  static MatchTable Sized(size_t num_thresholds, std::span<const uint32_t> counts);
  // Fills image `image` of a Sized table; scores.size() must be its count.
  void SetImage(size_t image, std::span<const double> scores,
                std::span<const uint32_t> file_order, std::span<const MatchOutcome> outcomes,
                int num_positives);

  // One image: scores and file positions in evaluation order, outcomes
  // thresholds x predictions row-major, and its number of positives.
  void AddImage(std::span<const double> scores, std::span<const uint32_t> file_order,
                std::span<const MatchOutcome> outcomes, int num_positives);
  // Appends every image of `other` (same number of thresholds).
  void Append(const MatchTable& other);

  size_t NumThresholds() const { return outcomes_.size(); }
  size_t NumImages() const { return positives_.size(); }
  size_t NumPredictions() const { return scores_.size(); }
  uint32_t Begin(size_t image) const { return offsets_[image]; }
  uint32_t End(size_t image) const { return offsets_[image + 1]; }
  int NumPositives(size_t image) const { return positives_[image]; }

  double Score(size_t k) const { return scores_[k]; }
  uint32_t FileOrder(size_t k) const { return file_order_[k]; }
  uint32_t ImageOf(size_t k) const { return image_of_[k]; }
  MatchOutcome Outcome(size_t threshold, size_t k) const { return outcomes_[threshold][k]; }

 private:
  std::vector<uint32_t> offsets_ = {0};
  std::vector<int32_t> positives_;
  std::vector<double> scores_;
  std::vector<uint32_t> file_order_;
  std::vector<uint32_t> image_of_;
  std::vector<std::vector<MatchOutcome>> outcomes_;  // [threshold][flat index]
};

}  // namespace avdet
