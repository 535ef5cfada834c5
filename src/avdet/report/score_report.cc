#include "avdet/report/score_report.h"

#include <algorithm>
#include <cmath>
#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "avdet/core/enum_names.h"
#include "avdet/core/error.h"
#include "avdet/io/json_text.h"
#include "avdet/metrics/coco_summary.h"
#include "avdet/metrics/errors.h"
#include "avdet/report/csv.h"
#include "avdet/report/markup.h"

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

// The curve at the protocol's own points (see the header), or every point.
Json CurveJson(const ApResult& ap, Protocol protocol, const ScoreReportOptions& report) {
  const PrecisionRecallCurve& c = ap.curve;
  const bool fixed_points = protocol != Protocol::kVoc && !ap.interpolated_score.empty();
  if (report.full_curves || (c.recall.empty() && !fixed_points)) {
    return {{"points", "every prediction"}, {"recall", c.recall}, {"precision", c.precision}, {"score", c.score}};
  }
  std::vector<double> recall, precision, score;
  if (protocol == Protocol::kVoc) {
    // The points where recall rises: one per true positive.
    for (size_t k = 0; k < c.recall.size(); ++k) {
      if (k == 0 ? c.recall[k] > 0.0 : c.recall[k] > c.recall[k - 1]) {
        recall.push_back(c.recall[k]);
        precision.push_back(c.precision[k]);
        score.push_back(c.score[k]);
      }
    }
    return {{"points", "where recall changes"}, {"recall", recall}, {"precision", precision}, {"score", score}};
  }
  // coco and voc11: the interpolated precision at the fixed recall points,
  // and (coco) the score of the prediction where each is read, as
  // pycocotools' accumulate() records it; null past the maximum recall.
  // The recall points as the integration read them: np.linspace(0, 1, n).
  recall = NumpyLinspace(0.0, 1.0, ap.interpolated_precision.size());
  Json scores = Json::array();
  for (const double s : ap.interpolated_score) scores.push_back(std::isnan(s) ? Json(nullptr) : Json(s));
  return {{"points", protocol == Protocol::kCoco ? "101 recall points" : "11 recall points"},
          {"recall", recall},
          {"precision", ap.interpolated_precision},
          {"score", scores}};
}

Json ApDetailJson(const ApResult& ap, Protocol protocol, const ScoreReportOptions& report) {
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
  if (report.curves && ap.ap) j["curve"] = CurveJson(ap, protocol, report);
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

// A table cell: Markdown's (markup.h); plain text keeps no line break.
std::string Cell(const std::string& text, bool markdown) {
  if (markdown) return MarkdownCell(text);
  std::string out = text;
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

// Rows under a header, columns aligned (left for the first columns, right
// for the rest), as plain text or a Markdown table.
std::string Grid(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                 size_t left_columns, bool markdown) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& row : rows) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s = markdown ? "|" : "";
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      const std::string cell = c < left_columns ? cells[c] + pad : pad + cells[c];
      s += markdown ? " " + cell + " |" : (c ? "  " : "") + cell;
    }
    return s + "\n";
  };
  std::string out = line(header);
  if (markdown) {
    std::string sep = "|";
    for (size_t c = 0; c < header.size(); ++c) {
      const bool right = c >= left_columns;
      sep += " " + std::string(width[c] - (right ? 1 : 0), '-') + (right ? ":" : "") + " |";
    }
    out += sep + "\n";
  }
  for (const auto& row : rows) out += line(row);
  return out;
}

std::string ErrorBlockText(const std::vector<std::pair<std::string, const ScoreResult*>>& rows, bool markdown) {
  if (rows.empty() || !rows.front().second || rows.front().second->errors.empty()) return "";
  const ScoreResult& first = *rows.front().second;
  const bool named = !rows.front().first.empty();
  bool statics = false, per_class = false;
  for (const auto& [name, run] : rows) {
    statics = statics || !run->static_boxes.empty();
    per_class = per_class || run->per_class;
  }
  const ErrorOptions& eo = first.errors.front().options;
  std::vector<std::string> header;
  if (named) header.push_back("row");
  header.push_back("split");
  if (per_class) header.push_back("class");
  header.push_back("AP");
  const std::array<const char*, 9> short_names = {"cls", "loc", "both", "dupe", "bkg", "miss", "static", "FP", "FN"};
  for (size_t k = 0; k < short_names.size(); ++k) {
    if (k != 6 || statics) header.emplace_back(short_names[k]);
  }
  std::vector<std::vector<std::string>> table;
  for (const auto& entry : rows) {
    const std::string& row_name = entry.first;
    const ScoreResult* run = entry.second;
    for (size_t k = 0; k < run->errors.size() && k < run->result.splits.size(); ++k) {
      const ErrorBreakdown& b = run->errors[k];
      auto add = [&](const std::string& class_name, const ErrorSummary& e) {
        std::vector<std::string> row;
        if (named) row.push_back(Cell(row_name, markdown));
        row.push_back(Cell(run->result.splits[k].name, markdown));
        if (per_class) row.push_back(Cell(class_name, markdown));
        const auto figure = [&](double v) { return e.defined ? Fixed(std::optional<double>(v), 4) : Fixed(std::nullopt, 4); };
        row.push_back(figure(e.ap));
        for (size_t s = 0; s < e.dap.size(); ++s) {
          if (s != 6 || statics) row.push_back(figure(e.dap[s]) + " (" + std::to_string(e.counts[s]) + ")");
        }
        table.push_back(std::move(row));
      };
      add("mean", b.mean);
      if (run->per_class) {
        for (size_t c = 0; c < b.class_ids.size(); ++c) {
          const size_t id = static_cast<size_t>(b.class_ids[c]);
          add(id < run->error_classes.size() ? run->error_classes[id] : std::to_string(id), b.classes[c]);
        }
      }
    }
  }
  const std::string title = "rror breakdown (TIDE) at IoU " + FormatThreshold(eo.foreground_iou) + ", background " +
                            FormatThreshold(eo.background_iou) +
                            ": dAP, the AP gained when that error alone is fixed (count)";
  const size_t left = (named ? 1 : 0) + 1 + (per_class ? 1 : 0);
  return (markdown ? "E" + title + ":\n\n" : "e" + title + ":\n") + Grid(header, table, left, markdown);
}

std::string Table(const EvaluationResult& result, const ScoreInputs& inputs, bool markdown,
                  const ScoreResult* run) {
  const EvaluationOptions& o = result.options;
  std::ostringstream out;
  std::vector<std::string> header = {"split", "images", "gt", "pred"};
  for (double t : o.iou_thresholds) header.push_back(ApKey(t));
  header.push_back("CD");
  std::vector<std::vector<std::string>> rows;
  for (const SplitResult& s : result.splits) {
    std::vector<std::string> row = {Cell(s.name, markdown), std::to_string(s.num_images),
                                    std::to_string(s.num_gt), std::to_string(s.num_predictions)};
    for (const ApResult& ap : s.ap) row.push_back(Fixed(ap.ap, 4));
    row.push_back(Fixed(s.center_distance.cd, 2));
    rows.push_back(std::move(row));
  }
  if (markdown) {
    out << "Protocol `" << ProtocolName(o.protocol) << "`";
  } else {
    out << "protocol " << ProtocolName(o.protocol);
  }
  if (o.protocol == Protocol::kCoco) out << ", maxDets " << o.max_dets;
  out << ", CD over predictions with score >= " << FormatThreshold(o.center_distance.min_score)
      << "\n";
  if (run) {
    if (run->per_class) {
      out << "classes: each evaluated on its own (per class), split figures are the means: ";
    } else if (!run->selection.empty()) {
      out << "classes: pooled into one, matched class-agnostically: ";
    } else {
      out << "classes: every box pooled into one class\n";
    }
    for (size_t k = 0; k < run->selection.size(); ++k) out << (k ? ", " : "") << Cell(run->selection[k], false);
    if (!run->selection.empty()) out << "\n";
  }
  out << "ground truth: " << inputs.gt_path << " (" << inputs.num_images << " images, "
      << inputs.num_gt_boxes << " boxes)\n";
  out << "predictions:  " << inputs.pred_path << " (" << inputs.num_predictions << ")";
  if (inputs.num_dropped_unknown) {
    out << ", " << inputs.num_dropped_unknown << " dropped for unknown images";
  }
  out << "\n";
  if (markdown) out << "\n";
  out << Grid(header, rows, 1, markdown);
  // Undefined figures and CD coverage, once per split.
  for (size_t k = 0; k < result.splits.size(); ++k) {
    const SplitResult& s = result.splits[k];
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
    if (run && run->per_class && !run->without_gt[k].empty()) {
      notes += " left out of the means, without ground truth:";
      for (const std::string& name : run->without_gt[k]) notes += " " + Cell(name, markdown);
      notes += ";";
    }
    if (!notes.empty()) {
      notes.pop_back();
      out << (markdown ? "\n- " : "") << Cell(s.name, markdown) << ":" << notes << "\n";
    }
  }
  if (run && run->per_class) {
    std::vector<std::string> class_header = {"split", "class", "gt", "pred"};
    for (double t : o.iou_thresholds) class_header.push_back(ApKey(t));
    class_header.push_back("CD");
    std::vector<std::vector<std::string>> class_rows;
    for (size_t k = 0; k < result.splits.size(); ++k) {
      for (const ClassScore& c : run->classes) {
        const SplitResult& s = c.result.splits[k];
        std::vector<std::string> row = {Cell(s.name, markdown), Cell(c.name, markdown), std::to_string(s.num_gt),
                                        std::to_string(s.num_predictions)};
        for (const ApResult& ap : s.ap) row.push_back(Fixed(ap.ap, 4));
        row.push_back(Fixed(s.center_distance.cd, 2));
        class_rows.push_back(std::move(row));
      }
    }
    out << "\n" << (markdown ? "Per class:\n\n" : "per class:\n") << Grid(class_header, class_rows, 2, markdown);
  }
  if (run && !run->coco_summary.empty()) {
    std::vector<std::string> summary_header = {"split"};
    if (run->per_class) summary_header.push_back("class");
    for (std::string_view name : kCocoSummaryNames) summary_header.emplace_back(name);
    std::vector<std::vector<std::string>> summary_rows;
    for (size_t k = 0; k < run->coco_summary.size(); ++k) {
      auto add = [&](const std::string& class_name, const CocoSummary& summary) {
        std::vector<std::string> row = {Cell(result.splits[k].name, markdown)};
        if (run->per_class) row.push_back(Cell(class_name, markdown));
        for (const auto& v : summary.stats) row.push_back(Fixed(v, 4));
        summary_rows.push_back(std::move(row));
      };
      add("mean", run->coco_summary[k]);
      if (run->per_class) {
        for (const ClassScore& c : run->classes) add(c.name, c.summary[k]);
      }
    }
    out << "\n"
        << (markdown ? "COCO summary (COCOeval.summarize: IoU 0.5:0.95, maxDets 1/10/100, areas "
                       "small/medium/large; n/a where pycocotools gives -1):\n\n"
                     : "COCO summary (COCOeval.summarize: IoU 0.5:0.95, maxDets 1/10/100, areas "
                       "small/medium/large; n/a where pycocotools gives -1):\n")
        << Grid(summary_header, summary_rows, run->per_class ? 2 : 1, markdown);
  }
  if (run && !run->errors.empty()) out << "\n" << ErrorBlockText({{std::string(), run}}, markdown);
  return out.str();
}

std::string Csv(const EvaluationResult& result, const ScoreResult* run) {
  std::ostringstream out;
  const bool per_class = run && run->per_class;
  out << "protocol,split" << (per_class ? ",class" : "") << ",images,gt_boxes,predictions";
  for (double t : result.options.iou_thresholds) {
    const std::string k = ThresholdKey(t);
    out << ",AP@" << k << ",TP@" << k << ",FP@" << k << ",FN@" << k << ",max_recall@" << k;
  }
  out << ",CD,CD_mean_over_pairs,CD_min_score,CD_images,CD_pairs";
  const bool summary = run && !run->coco_summary.empty();
  if (summary) {
    for (std::string_view name : kCocoSummaryNames) out << ",coco_" << name;
  }
  out << "\n";
  auto row = [&](const SplitResult& s, const std::string* class_name, const CocoSummary* cs) {
    out << ProtocolName(result.options.protocol) << "," << CsvField(s.name);
    if (per_class) out << "," << (class_name ? CsvField(*class_name) : std::string("mean"));
    out << "," << s.num_images << "," << s.num_gt << "," << s.num_predictions;
    for (const ApResult& ap : s.ap) {
      out << "," << Full(ap.ap) << "," << ap.tp << "," << ap.fp << "," << ap.fn << "," << Full(ap.max_recall);
    }
    const auto& cd = s.center_distance;
    out << "," << Full(cd.cd) << "," << Full(cd.mean_over_pairs) << "," << Full(cd.min_score) << ","
        << cd.images_with_both << "," << cd.pairs;
    if (summary) {
      for (size_t k = 0; k < 12; ++k) out << "," << (cs ? Full(cs->stats[k]) : std::string());
    }
    out << "\n";
  };
  for (size_t k = 0; k < result.splits.size(); ++k) {
    const CocoSummary* cs = summary ? &run->coco_summary[k] : nullptr;
    row(result.splits[k], nullptr, cs);
    if (per_class) {
      for (const ClassScore& c : run->classes) {
        row(c.result.splits[k], &c.name, summary ? &c.summary[k] : nullptr);
      }
    }
  }
  return out.str();
}

}  // namespace

namespace {

constexpr EnumName<ReportFormat> kReportFormatNames[] = {{ReportFormat::kTable, "table"},
                                                         {ReportFormat::kJson, "json"},
                                                         {ReportFormat::kCsv, "csv"},
                                                         {ReportFormat::kMarkdown, "markdown"}};

}  // namespace

std::string_view ReportFormatName(ReportFormat format) { return NameOf(kReportFormatNames, format); }

bool ScoreReportOptions::IsValid(std::string* error) const {
  if (full_curves && !curves) return Invalid(error, "every point of the curves (--full-curves) needs the curves");
  return true;
}

std::optional<ReportFormat> ReportFormatFromName(std::string_view name) { return ValueOf(kReportFormatNames, name); }

std::string FormatThreshold(double threshold) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), threshold);
  return std::string(buf, end);
}

std::string ThresholdKey(double threshold) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", threshold);
  return buf;
}

std::string ApKey(double threshold) { return "AP@" + ThresholdKey(threshold); }

namespace {

Json SummaryJson(const CocoSummary& summary) {
  Json j;
  Json reasons = Json::object();
  for (size_t k = 0; k < kCocoSummaryNames.size(); ++k) {
    const std::string name(kCocoSummaryNames[k]);
    j[name] = OrNull(summary.stats[k]);
    if (!summary.stats[k]) reasons[name] = summary.reasons[k];
  }
  if (!reasons.empty()) j["reasons"] = reasons;
  return j;
}

// A split's figures: AP keys, CD, counts, details.
Json SplitJson(const SplitResult& s, const EvaluationOptions& o, const ScoreReportOptions& report,
               bool with_details) {
  Json split;
  for (const ApResult& ap : s.ap) split[ApKey(ap.iou_threshold)] = OrNull(ap.ap);
  split["CD"] = OrNull(s.center_distance.cd);
  split["scene_patterns"] = s.scene_patterns;
  split["images"] = s.num_images;
  split["gt_boxes"] = s.num_gt;
  split["gt_ignored"] = s.num_gt_ignored;
  split["predictions"] = s.num_predictions;
  if (with_details) {
    Json ap_details = Json::object();
    for (const ApResult& ap : s.ap) ap_details[ThresholdKey(ap.iou_threshold)] = ApDetailJson(ap, o.protocol, report);
    split["details"] = {{"ap", ap_details}, {"cd", CdJson(s.center_distance)}};
  }
  return split;
}

}  // namespace

namespace {

// One breakdown summary: AP, dAP and counts by type (ErrorSummary's slots).
Json ErrorSummaryJson(const ErrorSummary& e, bool statics) {
  Json dap = Json::object(), counts = Json::object();
  for (size_t k = 0; k < kErrorSlotNames.size(); ++k) {
    if (!statics && k == 6) continue;  // static: only with static vehicles
    dap[kErrorSlotNames[k]] = e.defined ? Json(e.dap[k]) : Json(nullptr);
    counts[kErrorSlotNames[k]] = e.counts[k];
  }
  counts["true_positives"] = e.true_positives;
  counts["ground_truths"] = e.ground_truths;
  counts["predictions"] = e.predictions;
  Json j;
  j["ap"] = e.defined ? Json(e.ap) : Json(nullptr);
  if (!e.defined) j["reason"] = "no ground truth and no prediction in the split";
  j["dAP"] = dap;
  j["counts"] = counts;
  return j;
}

}  // namespace

std::string ErrorBlock(const std::vector<std::pair<std::string, const ScoreResult*>>& rows, bool markdown) {
  return ErrorBlockText(rows, markdown);
}

Json ErrorBreakdownJson(const ErrorBreakdown& b, const ScoreResult& run) {
  const bool statics = !run.static_boxes.empty();
  Json j;
  j["definition"] = "TIDE (tidecv) error types; dAP: the AP gained when that error alone is fixed by TIDE's oracle";
  j["foreground_iou"] = b.options.foreground_iou;
  j["background_iou"] = b.options.background_iou;
  Json summary = ErrorSummaryJson(b.mean, statics);
  for (auto it = summary.begin(); it != summary.end(); ++it) j[it.key()] = it.value();
  if (run.per_class) {
    j["mean_over"] = "classes with ground truth or predictions in the split (TIDE's)";
    Json classes = Json::object();
    for (size_t c = 0; c < b.class_ids.size(); ++c) {
      const size_t id = static_cast<size_t>(b.class_ids[c]);
      classes[id < run.error_classes.size() ? run.error_classes[id] : std::to_string(id)] =
          ErrorSummaryJson(b.classes[c], statics);
    }
    j["classes"] = classes;
  }
  return j;
}

Json ScoreReportJson(const EvaluationResult& result, const ScoreInputs& inputs,
                     const ScoreReportOptions& report, const ScoreResult* run) {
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
  if (run) {
    Json classes;
    classes["mode"] = run->per_class ? "per-class" : run->selection.empty() ? "all pooled" : "pooled";
    classes["selection"] = run->selection.empty() ? Json("all") : Json(run->selection);
    j["classes"] = classes;
  }
  Json splits = Json::object();
  for (size_t k = 0; k < result.splits.size(); ++k) {
    const SplitResult& s = result.splits[k];
    const bool per_class = run && run->per_class;
    Json split = SplitJson(s, result.options, report, !per_class);
    if (run && k < run->coco_summary.size()) split["coco_summary"] = SummaryJson(run->coco_summary[k]);
    if (per_class) {
      split["mean_over"] = "classes with ground truth in the split (AP), classes with a defined CD (CD)";
      split["without_gt"] = run->without_gt[k];
      Json classes = Json::object();
      for (const ClassScore& c : run->classes) {
        Json cj = SplitJson(c.result.splits[k], result.options, report, true);
        if (k < c.summary.size()) cj["coco_summary"] = SummaryJson(c.summary[k]);
        classes[c.name] = cj;
      }
      split["classes"] = classes;
    }
    if (run && k < run->errors.size()) split["errors"] = ErrorBreakdownJson(run->errors[k], *run);
    splits[s.name] = split;
  }
  j["splits"] = splits;
  return j;
}

std::string RenderScoreReport(const EvaluationResult& result, const ScoreInputs& inputs,
                              ReportFormat format, const ScoreReportOptions& report,
                              const ScoreResult* run) {
  if (std::string error; !report.IsValid(&error)) throw std::invalid_argument(error);
  switch (format) {
    case ReportFormat::kJson: return JsonText(ScoreReportJson(result, inputs, report, run), 1) + "\n";
    case ReportFormat::kCsv: return Csv(result, run);
    case ReportFormat::kMarkdown: return Table(result, inputs, true, run);
    case ReportFormat::kTable: break;
  }
  return Table(result, inputs, false, run);
}

std::string RenderScore(const ScoreResult& run, const ScoreInputs& inputs, ReportFormat format,
                        const ScoreReportOptions& report) {
  return RenderScoreReport(run.result, inputs, format, report, &run);
}

ScoreInputs InputsOf(const ScoreResult& run, const ScoreOptions& options) {
  size_t boxes = run.num_gt_boxes;
  return ScoreInputs{options.gt_path,           options.pred_path, options.splits_path, run.gt->NumImages(),
                     boxes,                     run.num_predictions_read, run.num_predictions_dropped};
}

namespace {

// One per-image row set: a class's (or the pooled) measurements.
void PerImageRows(const ScoreResult& run, const ImageEvaluations& images, const std::string* class_name,
                  std::ostringstream* csv, Json* rows) {
  const auto& thresholds = run.result.options.iou_thresholds;
  const MatchTable& m = images.matches;
  for (size_t i = 0; i < run.gt->NumImages(); ++i) {
    const ImageInfo& info = run.gt->images()[i];
    std::string splits;
    Json split_list = Json::array();
    for (const Split& split : run.splits) {
      if (!split.Contains(info)) continue;
      splits += (splits.empty() ? "" : ";") + split.name;
      split_list.push_back(split.name);
    }
    std::vector<int64_t> tp(thresholds.size()), fp(thresholds.size());
    for (size_t t = 0; t < thresholds.size(); ++t) {
      for (uint32_t k = m.Begin(i); k < m.End(i); ++k) {
        const MatchOutcome o = m.Outcome(t, k);
        tp[t] += o == MatchOutcome::kTruePositive;
        fp[t] += o == MatchOutcome::kFalsePositive;
      }
    }
    std::optional<double> cd;
    int pairs = 0;
    if (!images.center_distance.empty()) {
      const CenterDistanceImage& c = images.center_distance[i];
      pairs = c.num_pairs;
      if (c.num_pairs > 0) cd = c.distance_sum / c.num_pairs;
    }
    if (csv) {
      *csv << CsvField(info.key) << "," << CsvField(splits);
      if (class_name) *csv << "," << CsvField(*class_name);
      *csv << "," << images.num_gt[i] << "," << images.num_gt_ignored[i] << "," << images.num_predictions[i];
      for (size_t t = 0; t < thresholds.size(); ++t) *csv << "," << tp[t] << "," << fp[t];
      *csv << "," << Full(cd) << "," << pairs << "\n";
    } else {
      Json row;
      row["image"] = info.key;
      if (info.id) row["id"] = *info.id;
      row["splits"] = split_list;
      if (class_name) row["class"] = *class_name;
      row["gt_boxes"] = images.num_gt[i];
      row["gt_ignored"] = images.num_gt_ignored[i];
      row["predictions"] = images.num_predictions[i];
      Json by = Json::object();
      for (size_t t = 0; t < thresholds.size(); ++t) by[ThresholdKey(thresholds[t])] = {{"TP", tp[t]}, {"FP", fp[t]}};
      row["matches"] = by;
      row["CD"] = OrNull(cd);
      row["CD_pairs"] = pairs;
      rows->push_back(row);
    }
  }
}

}  // namespace

std::string RenderPerImage(const ScoreResult& run, bool json) {
  const auto& thresholds = run.result.options.iou_thresholds;
  std::ostringstream csv;
  Json rows = Json::array();
  if (!json) {
    csv << "image,splits" << (run.per_class ? ",class" : "") << ",gt_boxes,gt_ignored,predictions";
    for (double t : thresholds) csv << ",TP@" << ThresholdKey(t) << ",FP@" << ThresholdKey(t);
    csv << ",CD,CD_pairs\n";
  }
  if (run.per_class) {
    for (const ClassScore& c : run.classes) PerImageRows(run, c.images, &c.name, json ? nullptr : &csv, &rows);
  } else {
    PerImageRows(run, run.images, nullptr, json ? nullptr : &csv, &rows);
  }
  if (!json) return csv.str();
  Json j;
  j["protocol"] = ProtocolName(run.result.options.protocol);
  j["max_dets"] = run.result.options.protocol == Protocol::kCoco ? Json(run.result.options.max_dets) : Json(nullptr);
  j["cd_min_score"] = run.result.options.center_distance.min_score;
  j["images"] = rows;
  return JsonText(j, 1) + "\n";
}

}  // namespace avdet
