// Rendering scoring results: a readable table, JSON with every detail, CSV
// and Markdown. Every format names the protocol and the options used.
//
// JSON layout:
//   {"protocol": "coco", "options": {...}, "inputs": {...},
//    "splits": {"full": {"AP@0.1": 0.61, "AP@0.2": ..., "CD": 19.2,
//                        "images": ..., "details": {...}}, ...}}
// with null wherever a figure is undefined and a "reason" beside it.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>

#include "avdet/core/dataset.h"
#include "avdet/metrics/evaluation.h"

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

// "0.1" for 0.1: the shortest text that reads back as the same double.
std::string FormatThreshold(double threshold);
// "AP@0.1"
std::string ApKey(double threshold);

nlohmann::ordered_json ScoreReportJson(const EvaluationResult& result, const ScoreInputs& inputs);
std::string RenderScoreReport(const EvaluationResult& result, const ScoreInputs& inputs,
                              ReportFormat format);

}  // namespace avdet
