// Average precision for one class at a list of IoU thresholds, the combine
// stage over per-image match records (matching.h).
//
// Definition, per threshold t, over the images of one split:
//   1. Pool the predictions of all images and sort them by descending score.
//      Ties: coco keeps image order (ascending image id) then each image's
//      own order, as pycocotools' two stable sorts do; voc and voc11 keep
//      results-file order, as the devkit's stable sort does.
//   2. Walk them, ignoring predictions whose outcome is kIgnored, and
//      accumulate TP(k), FP(k); recall R(k) = TP(k) / P with P the number of
//      non-ignored ground truths; precision
//        coco: TP / (TP + FP + 2.220446049250313e-16)   (pycocotools' eps)
//        voc:  TP / (TP + FP)
//   3. Integrate:
//        coco  make precision monotone from the right, read it at recall
//              r_k = k * 0.01, k = 0..100, at the first point with R >= r_k
//              (0 past the maximum recall), AP = mean of the 101 values;
//        voc   all-point: AP = sum over recall steps of dR * envelope(P);
//        voc11 AP = mean over r = i * 0.1, i = 0..10, of max P where R >= r.
// Edge cases:
//   - no ground truth in the split (P = 0): AP, recall and best F1 are
//     undefined (nullopt) with a reason; TP stays 0 and every prediction is
//     counted as FP. Never -1 or NaN.
//   - ground truth but no predictions: AP = 0, max recall = 0, FN = P.
//   - an image with predictions and no ground truth: all its predictions
//     are false positives.
//   - tied scores: the orders above; the best-F1 operating point is only
//     taken after the last prediction of a run of equal scores, since a
//     score threshold cannot separate them.
//   - zero-area predictions: IoU 0 under coco (false positives); one pixel
//     wide under voc's +1 convention.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "avdet/metrics/matching.h"
#include "avdet/metrics/protocol.h"

namespace avdet {

struct PrecisionRecallCurve {
  // One point per non-ignored prediction, in pooled score order.
  std::vector<double> recall;
  std::vector<double> precision;
  std::vector<double> score;
};

struct BestF1 {
  double f1 = 0.0;
  double score_threshold = 0.0;  // keep predictions with score >= this
  double precision = 0.0;
  double recall = 0.0;
};

struct ApResult {
  double iou_threshold = 0.0;
  std::optional<double> ap;         // nullopt when undefined
  std::string undefined_reason;     // why ap is nullopt
  int64_t num_positives = 0;        // non-ignored ground truths
  int64_t tp = 0;
  int64_t fp = 0;
  int64_t fn = 0;
  int64_t ignored = 0;              // predictions matched to ignored ground truth
  std::optional<double> max_recall;
  std::optional<BestF1> best_f1;
  PrecisionRecallCurve curve;
  // coco: the 101 interpolated precisions; voc11: the 11; voc: empty.
  std::vector<double> interpolated_precision;
  // Beside them, at the same recall points (np.linspace(0, 1, n)): the score
  // of the first prediction whose recall reaches the point, as pycocotools'
  // accumulate() records it; NaN past the maximum recall; empty when the
  // curve is (no prediction counts). Kept without the curve, so that a
  // report of the fixed points needs no curve.
  std::vector<double> interpolated_score;
};

struct AveragePrecisionOptions {
  Protocol protocol = Protocol::kCoco;  // decides tie order, precision and integration
  bool keep_curve = true;               // fill ApResult::curve
  int threads = 1;                      // thresholds computed at once (the figures do not depend on it)
};

// The pooled evaluation order of every prediction in `table`, as flat
// indices: descending score; ties by flat index (image order, then each
// image's order) for coco, by results-file order for voc and voc11. The
// order of any subset of images is the induced order, so one sort serves
// every split. With threads > 1 a large table is sorted in two halves at
// once and merged (the same order).
std::vector<uint32_t> PooledOrder(const MatchTable& table, Protocol protocol, int threads = 1);

// One ApResult per threshold of `table`, over the images with
// in_split[image] true (all images when in_split is empty); `pooled` is
// PooledOrder(table, options.protocol).
std::vector<ApResult> ComputeAveragePrecision(const MatchTable& table,
                                              std::span<const uint32_t> pooled,
                                              const std::vector<bool>& in_split,
                                              std::span<const double> thresholds,
                                              const AveragePrecisionOptions& options);

// Precision after `tp` true and `fp` false positives, as the protocol
// computes it: coco tp / (tp + fp + 2.220446049250313e-16), voc tp / (tp + fp).
double ProtocolPrecision(double tp, double fp, Protocol protocol);

// np.add.reduce on a contiguous float64 array (numpy's pairwise summation),
// so that np.mean as pycocotools calls it is reproduced bit for bit.
double NumpySum(std::span<const double> values);

// The integration steps alone, exposed for tests against published tables.
double CocoInterpolatedAp(std::span<const double> recall, std::span<const double> precision,
                          std::vector<double>* interpolated = nullptr);
double VocAllPointAp(std::span<const double> recall, std::span<const double> precision);
double Voc11PointAp(std::span<const double> recall, std::span<const double> precision,
                    std::vector<double>* interpolated = nullptr);

// The protocol's integration of a precision walk (one of the three above);
// `interpolated` receives coco's 101 and voc11's 11 points (untouched for voc).
// The one step ComputeAveragePrecision and the bootstrap's weighted walk share.
double IntegratePrecision(std::span<const double> recall, std::span<const double> precision, Protocol protocol,
                          std::vector<double>* interpolated = nullptr);

}  // namespace avdet
