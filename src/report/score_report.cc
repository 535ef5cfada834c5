#include "avdet/report/score_report.h"

#include <charconv>
#include <cstdio>
#include <sstream>

namespace avdet {
namespace {

using Json = nlohmann::ordered_json;

Json OrNull(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

std::string Fixed(const std::optional<double>& v, int digits) {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, *v);
  return buf;
}

std::string Full(const std::optional<double>& v) {
  if (!v) return "";
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), *v);
  return std::string(buf, end);
}

Json OptionsJson(const EvaluationOptions& o) {
  Json thresholds = Json::array();
  for (double t : o.iou_thresholds) thresholds.push_back(t);
  Json j;
  j["iou_thresholds"] = thresholds;
  j["max_dets"] = o.protocol == Protocol::kCoco ? Json(o.max_dets) : Json(nullptr);
  j["cd_min_score"] = o.center_distance.min_score;
  j["iou_convention"] = IsVocFamily(o.protocol) ? "voc +1 pixel" : "continuous (no +1)";
  j["interpolation"] = o.protocol == Protocol::kCoco  ? "101-point (pycocotools)"
                       : o.protocol == Protocol::kVoc ? "all-point (VOC 2010+)"
                                                      : "11-point (VOC 2007)";
  return j;
}

Json ApDetailJson(const ApResult& ap) {
  Json j;
  j["AP"] = OrNull(ap.ap);
  if (!ap.ap) j["reason"] = ap.undefined_reason;
  j["positives"] = ap.num_positives;
  j["TP"] = ap.tp;
  j["FP"] = ap.fp;
  j["FN"] = ap.fn;
  j["ignored_predictions"] = ap.ignored;
  j["max_recall"] = OrNull(ap.max_recall);
  if (ap.best_f1) {
    j["best_f1"] = {{"f1", ap.best_f1->f1},
                    {"score_threshold", ap.best_f1->score_threshold},
                    {"precision", ap.best_f1->precision},
                    {"recall", ap.best_f1->recall}};
  } else {
    j["best_f1"] = nullptr;
  }
  if (!ap.interpolated_precision.empty()) j["interpolated_precision"] = ap.interpolated_precision;
  j["curve"] = {{"recall", ap.curve.recall},
                {"precision", ap.curve.precision},
                {"score", ap.curve.score}};
  return j;
}

Json CdJson(const CenterDistanceResult& cd) {
  Json j;
  j["CD"] = OrNull(cd.cd);
  if (!cd.cd) j["reason"] = cd.undefined_reason;
  j["mean_over_pairs"] = OrNull(cd.mean_over_pairs);
  j["min_score"] = cd.min_score;
  j["images_with_both"] = cd.images_with_both;
  j["images_gt_only"] = cd.images_gt_only;
  j["images_pred_only"] = cd.images_pred_only;
  j["pairs"] = cd.pairs;
  return j;
}

std::string Table(const EvaluationResult& result, const ScoreInputs& inputs, bool markdown) {
  const EvaluationOptions& o = result.options;
  std::ostringstream out;
  std::vector<std::string> header = {"split", "images", "gt", "pred"};
  for (double t : o.iou_thresholds) header.push_back(ApKey(t));
  header.push_back("CD");
  std::vector<std::vector<std::string>> rows;
  for (const SplitResult& s : result.splits) {
    std::vector<std::string> row = {s.name, std::to_string(s.num_images),
                                    std::to_string(s.num_gt), std::to_string(s.num_predictions)};
    for (const ApResult& ap : s.ap) row.push_back(Fixed(ap.ap, 4));
    row.push_back(Fixed(s.center_distance.cd, 2));
    rows.push_back(std::move(row));
  }
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& row : rows) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s = markdown ? "|" : "";
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      const std::string cell = c == 0 ? cells[c] + pad : pad + cells[c];
      s += markdown ? " " + cell + " |" : (c ? "  " : "") + cell;
    }
    return s + "\n";
  };
  if (markdown) {
    out << "Protocol `" << ProtocolName(o.protocol) << "`";
  } else {
    out << "protocol " << ProtocolName(o.protocol);
  }
  if (o.protocol == Protocol::kCoco) out << ", maxDets " << o.max_dets;
  out << ", CD over predictions with score >= " << FormatThreshold(o.center_distance.min_score)
      << "\n";
  out << "ground truth: " << inputs.gt_path << " (" << inputs.num_images << " images, "
      << inputs.num_gt_boxes << " boxes)\n";
  out << "predictions:  " << inputs.pred_path << " (" << inputs.num_predictions << ")";
  if (inputs.num_dropped_unknown) {
    out << ", " << inputs.num_dropped_unknown << " dropped for unknown images";
  }
  out << "\n";
  if (markdown) out << "\n";
  out << line(header);
  if (markdown) {
    std::string sep = "|";
    for (size_t c = 0; c < header.size(); ++c) {
      sep += (c == 0 ? " " : " ") + std::string(width[c] - (c ? 1 : 0), '-') + (c ? ":" : "") + " |";
    }
    out << sep << "\n";
  }
  for (const auto& row : rows) out << line(row);
  // Undefined figures and CD coverage, once per split.
  for (const SplitResult& s : result.splits) {
    std::string notes;
    if (!s.ap.empty() && !s.ap.front().ap) notes += " AP: " + s.ap.front().undefined_reason + ";";
    if (!s.center_distance.cd) notes += " CD: " + s.center_distance.undefined_reason + ";";
    const auto& cd = s.center_distance;
    if (cd.images_gt_only || cd.images_pred_only) {
      notes += " CD left out " + std::to_string(cd.images_gt_only) +
               " image(s) with ground truth but no prediction at score >= " +
               FormatThreshold(cd.min_score) + " and " + std::to_string(cd.images_pred_only) +
               " with such predictions but no ground truth;";
    }
    if (!notes.empty()) {
      notes.pop_back();
      out << (markdown ? "\n- " : "") << s.name << ":" << notes << "\n";
    }
  }
  return out.str();
}

std::string Csv(const EvaluationResult& result) {
  std::ostringstream out;
  out << "protocol,split,images,gt_boxes,predictions";
  for (double t : result.options.iou_thresholds) {
    const std::string k = ApKey(t);
    out << "," << k << ",TP@" << FormatThreshold(t) << ",FP@" << FormatThreshold(t) << ",FN@"
        << FormatThreshold(t) << ",max_recall@" << FormatThreshold(t);
  }
  out << ",CD,CD_mean_over_pairs,CD_min_score,CD_images,CD_pairs\n";
  for (const SplitResult& s : result.splits) {
    out << ProtocolName(result.options.protocol) << "," << s.name << "," << s.num_images << ","
        << s.num_gt << "," << s.num_predictions;
    for (const ApResult& ap : s.ap) {
      out << "," << Full(ap.ap) << "," << ap.tp << "," << ap.fp << "," << ap.fn << ","
          << Full(ap.max_recall);
    }
    const auto& cd = s.center_distance;
    out << "," << Full(cd.cd) << "," << Full(cd.mean_over_pairs) << "," << Full(cd.min_score)
        << "," << cd.images_with_both << "," << cd.pairs << "\n";
  }
  return out.str();
}

}  // namespace

std::string_view ReportFormatName(ReportFormat format) {
  switch (format) {
    case ReportFormat::kTable: return "table";
    case ReportFormat::kJson: return "json";
    case ReportFormat::kCsv: return "csv";
    case ReportFormat::kMarkdown: return "markdown";
  }
  return "unknown";
}

std::optional<ReportFormat> ReportFormatFromName(std::string_view name) {
  for (ReportFormat f :
       {ReportFormat::kTable, ReportFormat::kJson, ReportFormat::kCsv, ReportFormat::kMarkdown}) {
    if (ReportFormatName(f) == name) return f;
  }
  return std::nullopt;
}

std::string FormatThreshold(double threshold) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), threshold);
  return std::string(buf, end);
}

std::string ApKey(double threshold) { return "AP@" + FormatThreshold(threshold); }

Json ScoreReportJson(const EvaluationResult& result, const ScoreInputs& inputs) {
  Json j;
  j["protocol"] = ProtocolName(result.options.protocol);
  j["options"] = OptionsJson(result.options);
  j["inputs"] = {{"ground_truth", inputs.gt_path},
                 {"predictions", inputs.pred_path},
                 {"splits", inputs.splits_path.empty() ? Json(nullptr) : Json(inputs.splits_path)},
                 {"images", inputs.num_images},
                 {"gt_boxes", inputs.num_gt_boxes},
                 {"predictions_read", inputs.num_predictions},
                 {"predictions_dropped_unknown_image", inputs.num_dropped_unknown}};
  Json splits = Json::object();
  for (const SplitResult& s : result.splits) {
    Json split;
    for (const ApResult& ap : s.ap) split[ApKey(ap.iou_threshold)] = OrNull(ap.ap);
    split["CD"] = OrNull(s.center_distance.cd);
    split["scene_patterns"] = s.scene_patterns;
    split["images"] = s.num_images;
    split["gt_boxes"] = s.num_gt;
    split["gt_ignored"] = s.num_gt_ignored;
    split["predictions"] = s.num_predictions;
    Json ap_details = Json::object();
    for (const ApResult& ap : s.ap) ap_details[FormatThreshold(ap.iou_threshold)] = ApDetailJson(ap);
    split["details"] = {{"ap", ap_details}, {"cd", CdJson(s.center_distance)}};
    splits[s.name] = split;
  }
  j["splits"] = splits;
  return j;
}

std::string RenderScoreReport(const EvaluationResult& result, const ScoreInputs& inputs,
                              ReportFormat format) {
  switch (format) {
    case ReportFormat::kJson: return ScoreReportJson(result, inputs).dump(1) + "\n";
    case ReportFormat::kCsv: return Csv(result);
    case ReportFormat::kMarkdown: return Table(result, inputs, true);
    case ReportFormat::kTable: break;
  }
  return Table(result, inputs, false);
}

}  // namespace avdet
