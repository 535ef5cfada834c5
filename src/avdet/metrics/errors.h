// The error breakdown: why AP is what it is, as TIDE (Bolya et al., "TIDE: A
// General Toolbox for Identifying Object Detection Errors", ECCV 2020;
// tidecv's box mode) splits it, with one error type of the paper's beside
// its six: a false positive on a vehicle that stands still.
//
// Definition, over the images of one split, each image on its own:
//   Matching. The image's predictions of the selected classes, highest
//     score first (ties in results-file order), the first `max_dets` kept.
//     Each takes the unmatched ground truth of its class with the highest
//     IoU (the first on ties) when that IoU >= the foreground IoU t_f
//     (a true positive). An unmatched prediction whose crowd IoU (the
//     intersection over the prediction's own area) with an ignored ground
//     truth of its class (crowd or difficult) is > t_f is ignored: it is
//     neither true nor false, as COCO's crowd regions. Static boxes (below)
//     never match.
//   Each other prediction is a false positive of the first type that fits,
//     with IoU_c its highest IoU with ground truth of its class, IoU_o with
//     ground truth of another class, IoU_u with ground truth of its class
//     that some prediction matched, IoU_a with any ground truth, IoU_s with
//     a static box:
//       static          IoU_s >= t_b, IoU_s > 0 and IoU_s > IoU_a (IoU_a = 0
//                       in an image without ground truth; a tie goes to the
//                       moving vehicle's types below; only with static boxes:
//                       the paper's error of a moving-vehicle detector that
//                       fires on a parked one);
//       background      the image has no ground truth (ignored boxes aside);
//       localisation    t_b <= IoU_c <= t_f;
//       classification  IoU_o >= t_f;
//       duplicate       IoU_u >= t_f;
//       background      IoU_a <= t_b;
//       both            otherwise (wrong class and badly placed).
//   A ground truth no prediction matched is a false negative; it is missed
//     when no localisation or classification error points at it (their
//     highest-IoU ground truth, unmatched), else the fix of that error
//     accounts for it.
// AP is COCO's 101-point AP, as tidecv computes it: precision TP / (TP +
// FP), made monotone from the right, read at recall k / 100 at the first
// point with recall >= k / 100 (0 past the highest recall), the mean of the
// 101 values; 0 for a class with no ground truth. Class-aware, the AP is the
// mean over the classes with ground truth or predictions in the split
// (TIDE's base; COCOeval averages over the classes with ground truth).
// The fixes, each applied alone to the split's records (TIDE's oracle):
//   classification  the prediction becomes a true positive of its ground
//                   truth's class, when that ground truth is unmatched and the
//                   prediction is its highest-scored such error; else removed;
//   localisation    the same, in the prediction's own class;
//   both, duplicate, background, static
//                   the prediction is removed;
//   missed          the ground truth is removed (one positive fewer);
//   false_positives every false positive scored 0 and every true positive 1
//                   (TIDE's "FalsePos": precision 1 up to the recall held);
//   false_negatives every false negative removed (TIDE's "FalseNeg").
//   dAP(type) = AP(fixed) - AP, clamped at 0 for the seven error types as
//   TIDE clamps its six (a negative value comes from the 101-point binning);
//   the two special ones are not clamped. Ties between equal scores after a
//   fix follow tidecv's order: the fixed errors (image order, then score
//   order within an image, then the ground truth of missed ones) before the
//   true positives.
// Edge cases:
//   - no ground truth and no predictions in the split: AP and every dAP are
//     0 (TIDE's mean over no class is undefined; `defined` is false).
//   - ground truth but no predictions: AP 0, every ground truth missed,
//     dAP missed = AP with none left = 0 (a class with nothing is left out
//     of the mean, so fixing every miss of a class removes it).
//   - degenerate (zero-area) boxes: IoU 0 with everything (pycocotools'
//     bbIou), so they are background errors.
//   - predictions of an image without any ground truth or static box:
//     background errors.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

// What a prediction or a ground-truth box is to the breakdown.
enum class ErrorType : uint8_t {
  kNone = 0,        // a true positive, an ignored prediction, a matched ground truth
  kClassification,  // the six of TIDE, in its order
  kLocalisation,
  kBoth,
  kDuplicate,
  kBackground,
  kMissed,          // ground truth only
  kStatic,          // a false positive on a static vehicle
  kFalseNegative,   // ground truth only: unmatched, but a fix accounts for it
};
inline constexpr size_t kNumErrorTypes = 9;

// "classification", "localisation", "both", "duplicate", "background",
// "missed", "static", "false_negative"; "" for kNone.
const char* ErrorTypeName(ErrorType type);

struct ErrorOptions {
  double foreground_iou = 0.1;  // t_f, in (0, 1]
  double background_iou = 0.05; // t_b, in [0, t_f]
  int max_dets = 100;           // predictions kept per image, highest first; 0 keeps all
  // Classes: each label of the ground truth (gt_class[label]) and of the
  // predictions (pred_class[label]) mapped to a class id >= 0, -1 leaving
  // the box out; boxes without a label (kNoLabel) take `unlabelled_class`.
  // Empty vectors: every label is class 0 (one class, class-agnostic).
  std::vector<int32_t> gt_class, pred_class;
  int32_t unlabelled_class = 0;
  // Threads for the per-image stage; the figures never depend on the count.
  int num_threads = 1;

  bool IsValid(std::string* error) const;
};

// The breakdown of one class, or the mean over classes.
struct ErrorSummary {
  bool defined = false;  // some ground truth or prediction took part
  double ap = 0.0;       // fraction, as every AP of avdet
  // dAP by type, fractions: classification, localisation, both, duplicate,
  // background, missed, static (0 without static boxes), then the special
  // false_positives and false_negatives.
  std::array<double, 9> dap{};
  // Predictions of each false-positive type and ground truths missed, in
  // the same order (static included); the last two: all false positives,
  // all false negatives.
  std::array<int64_t, 9> counts{};
  int64_t true_positives = 0, ground_truths = 0, predictions = 0;
};

// The names of ErrorSummary's nine slots, for the JSON and tables.
inline constexpr std::array<const char*, 9> kErrorSlotNames = {
    "classification", "localisation", "both", "duplicate", "background", "missed",
    "static", "false_positives", "false_negatives"};

struct ErrorBreakdown {
  ErrorOptions options;
  ErrorSummary mean;                  // over classes with ground truth or predictions (TIDE's figure)
  std::vector<int32_t> class_ids;     // the classes that took part, ascending
  std::vector<ErrorSummary> classes;  // parallel to class_ids
};

// What each box is, whatever the split (an image's types depend on it
// alone): per prediction of the set (its flat index, PredictionSet order:
// image after image, file order within each) and per ground-truth box
// (flat, GroundTruthSet order). Boxes of images in no list, left out by
// class, true positives, ignored predictions and matched ground truth are
// kNone.
struct ErrorTypes {
  std::vector<ErrorType> prediction_types;
  std::vector<ErrorType> gt_types;
  // Per static box (flat, StaticBoxes order): whether a static error points at it.
  std::vector<uint8_t> static_hit;
};

// Boxes of vehicles that stand still, per ground-truth image (parallel to
// gt.images()): never true positives nor missed, only the static error's
// reference. Empty: none given.
struct StaticBoxes {
  std::vector<Box> boxes;          // flat, image after image
  std::vector<uint32_t> offsets;   // num_images + 1; empty when no static boxes were given
  bool empty() const { return offsets.empty(); }
  std::span<const Box> Of(size_t image) const {
    if (offsets.empty()) return {};
    return {boxes.data() + offsets[image], offsets[image + 1] - offsets[image]};
  }
};

// The breakdown over each list of images (indices into gt.images(), any
// order; the figures follow gt.images() order), each image evaluated once
// however many lists hold it; *types (when not null) filled for every
// image of any list. Requires options.IsValid() (std::invalid_argument
// otherwise) and the sets built against `gt`.
std::vector<ErrorBreakdown> BreakDownErrors(const PredictionSet& preds, const GroundTruthSet& gt,
                                            std::span<const std::vector<uint32_t>> image_lists,
                                            const ErrorOptions& options, const StaticBoxes& statics = {},
                                            ErrorTypes* types = nullptr);
// One list.
ErrorBreakdown BreakDownErrors(const PredictionSet& preds, const GroundTruthSet& gt, std::span<const uint32_t> images,
                               const ErrorOptions& options, const StaticBoxes& statics = {},
                               ErrorTypes* types = nullptr);

// Per image of `images`: the AP (the breakdown's mean) gained when that
// image's errors alone are fixed (its false positives removed, its
// unmatched ground truth removed), the images whose errors cost the most,
// for drawing failure cases; 0 for an image without errors. One pass over
// the split's predictions per image with errors. Same requirements as
// BreakDownErrors.
std::vector<double> ApLostPerImage(const PredictionSet& preds, const GroundTruthSet& gt,
                                   std::span<const uint32_t> images, const ErrorOptions& options,
                                   const StaticBoxes& statics = {});

}  // namespace avdet
