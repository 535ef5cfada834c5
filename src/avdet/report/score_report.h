// Rendering scoring results: a readable table, JSON with every detail, CSV
// and Markdown. Every format names the protocol and the options used.
//
// JSON layout:
//   {"protocol": "coco", "options": {...}, "inputs": {...}, "classes": {...},
//    "splits": {"full": {"AP@0.1": 0.61, "AP@0.2": ..., "CD": 19.2,
//                        "images": ..., "details": {...},
//                        "coco_summary": {...},          (--coco-summary)
//                        "classes": {"car": {...}, ...}, (--per-class)
//                        "without_gt": [...]}, ...}}
// with null wherever a figure is undefined and a "reason" beside it. AP
// keys are written with %g ("AP@0.9" for 0.8999999999999999). Each PR
// curve is kept at the protocol's own points: coco the 101 recall points
// (interpolated precision, and the score where it is read), voc the points
// where recall changes (at most one per ground-truth box), voc11 the 11
// points; every point of every curve only with full_curves.
//
// Per-image output (RenderPerImage): one row per image (and class, in a
// per-class run): key, splits, ground truth, ignored ground truth,
// predictions, TP and FP at each threshold (after maxDets), the image's
// CD (mean distance of its pairs; empty when it has no pair) and pairs.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>

#include "avdet/core/dataset.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/pipelines/score.h"

namespace avdet {

enum class ReportFormat { kTable, kJson, kCsv, kMarkdown };

std::string_view ReportFormatName(ReportFormat format);
std::optional<ReportFormat> ReportFormatFromName(std::string_view name);

// What was scored, for the report's header.
struct ScoreInputs {
  std::string gt_path;
  std::string pred_path;
  std::string splits_path;  // empty: the default "full" split
  size_t num_images = 0;
  size_t num_gt_boxes = 0;
  size_t num_predictions = 0;
  size_t num_dropped_unknown = 0;
};

struct ScoreReportOptions {
  // JSON: PR curves at the protocol's points.
  bool curves = true;
  // JSON: every point of every PR curve (needs curves).
  bool full_curves = false;

  bool IsValid(std::string* error) const;  // full_curves only with curves
};

// The header facts of a score run.
ScoreInputs InputsOf(const ScoreResult& run, const ScoreOptions& options);

// "0.1" for 0.1: the shortest text that reads back as the same double.
std::string FormatThreshold(double threshold);
// "AP@0.1": the threshold written with %g ("AP@0.9" for 0.8999999999999999).
std::string ApKey(double threshold);
// The threshold as %g writes it: "0.9" for 0.8999999999999999.
std::string ThresholdKey(double threshold);

// The error breakdown of one split of `run` (ScoreOptions::errors), as
// splits.<split>.errors: foreground and background IoU, ap, dAP and counts
// by type, per class in a per-class run.
nlohmann::ordered_json ErrorBreakdownJson(const ErrorBreakdown& breakdown, const ScoreResult& run);
// The breakdowns of several runs (rows named by the first of each pair;
// one unnamed run: no row column) as one table block with its title line:
// AP, then each dAP with its count.
std::string ErrorBlock(const std::vector<std::pair<std::string, const ScoreResult*>>& rows, bool markdown);

// `run`, when given, adds its classes and COCO summary.
nlohmann::ordered_json ScoreReportJson(const EvaluationResult& result, const ScoreInputs& inputs,
                                       const ScoreReportOptions& report = {},
                                       const ScoreResult* run = nullptr);
std::string RenderScoreReport(const EvaluationResult& result, const ScoreInputs& inputs,
                              ReportFormat format, const ScoreReportOptions& report = {},
                              const ScoreResult* run = nullptr);
// A whole score run.
std::string RenderScore(const ScoreResult& run, const ScoreInputs& inputs, ReportFormat format,
                        const ScoreReportOptions& report = {});
// The per-image file: CSV, or JSON when `json`.
std::string RenderPerImage(const ScoreResult& run, bool json);

}  // namespace avdet
