#include "avdet/report/html_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "avdet/metrics/errors.h"

namespace avdet {

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t k = 0;
  for (; k + 2 < bytes.size(); k += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[k]) << 16) | (static_cast<uint8_t>(bytes[k + 1]) << 8) |
                       static_cast<uint8_t>(bytes[k + 2]);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += kDigits[v & 63];
  }
  if (k < bytes.size()) {
    const bool two = k + 1 < bytes.size();
    const uint32_t v = (static_cast<uint8_t>(bytes[k]) << 16) | (two ? static_cast<uint8_t>(bytes[k + 1]) << 8 : 0);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += two ? kDigits[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Figure(const std::optional<double>& v, int digits) { return v ? Num(*v, digits) : "n/a"; }

constexpr std::array<const char*, 6> kColours = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf"};

struct Series {
  std::string name;
  std::string colour;
  std::vector<std::pair<double, double>> points;  // in [0, 1] x [0, 1]
  bool dashed = false;
  bool dots = false;
};

// `points` thinned evenly to at most kMaxCurvePoints, the last kept.
std::vector<std::pair<double, double>> Thin(const std::vector<std::pair<double, double>>& points) {
  if (points.size() <= kMaxCurvePoints) return points;
  std::vector<std::pair<double, double>> out;
  const double step = static_cast<double>(points.size() - 1) / static_cast<double>(kMaxCurvePoints - 1);
  for (size_t k = 0; k < kMaxCurvePoints; ++k) out.push_back(points[static_cast<size_t>(std::llround(k * step))]);
  return out;
}

// A plot over [0, 1] x [0, 1] as inline SVG: axes, ticks, the series, a
// vertical marker at `marker_x` (when in [0, 1]) and a legend.
std::string Plot(const std::string& title, const std::string& x_label, const std::string& y_label,
                 const std::vector<Series>& series, double marker_x = -1, const std::string& marker_label = "",
                 bool legend_below = false) {
  constexpr double W = 440, H = 320, L = 52, R = 16, T = 30, B = 44;
  const auto px = [&](double x) { return L + std::clamp(x, 0.0, 1.0) * (W - L - R); };
  const auto py = [&](double y) { return H - B - std::clamp(y, 0.0, 1.0) * (H - T - B); };
  std::ostringstream s;
  s << "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << " " << H << "\" role=\"img\" aria-label=\"" << HtmlEscape(title) << "\">\n"
    << "<text x=\"" << W / 2 << "\" y=\"18\" text-anchor=\"middle\" class=\"title\">" << HtmlEscape(title) << "</text>\n"
    << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\"" << H - T - B
    << "\" fill=\"#fff\" stroke=\"#999\"/>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = k / 4.0;
    s << "<line x1=\"" << px(v) << "\" y1=\"" << T << "\" x2=\"" << px(v) << "\" y2=\"" << H - B
      << "\" stroke=\"#eee\"/><line x1=\"" << L << "\" y1=\"" << py(v) << "\" x2=\"" << W - R << "\" y2=\"" << py(v)
      << "\" stroke=\"#eee\"/>\n<text x=\"" << px(v) << "\" y=\"" << H - B + 16 << "\" text-anchor=\"middle\">"
      << Num(v, 2) << "</text><text x=\"" << L - 6 << "\" y=\"" << py(v) + 4 << "\" text-anchor=\"end\">" << Num(v, 2)
      << "</text>\n";
  }
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 8 << "\" text-anchor=\"middle\">" << HtmlEscape(x_label)
    << "</text>\n<text transform=\"translate(14 " << (T + H - B) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << HtmlEscape(y_label) << "</text>\n";
  if (marker_x >= 0 && marker_x <= 1) {
    s << "<line x1=\"" << px(marker_x) << "\" y1=\"" << T << "\" x2=\"" << px(marker_x) << "\" y2=\"" << H - B
      << "\" stroke=\"#444\" stroke-dasharray=\"3 3\"/><text x=\"" << (marker_x > 0.6 ? px(marker_x) - 4 : px(marker_x) + 4)
      << "\" text-anchor=\"" << (marker_x > 0.6 ? "end" : "start") << "\" y=\"" << H - B - 8
      << "\">" << HtmlEscape(marker_label) << "</text>\n";
  }
  for (const Series& line : series) {
    if (line.points.empty()) continue;
    s << "<polyline fill=\"none\" stroke=\"" << line.colour << "\" stroke-width=\"2\""
      << (line.dashed ? " stroke-dasharray=\"6 4\"" : "") << " points=\"";
    for (const auto& [x, y] : Thin(line.points)) s << Num(px(x), 1) << "," << Num(py(y), 1) << " ";
    s << "\"/>\n";
    if (line.dots) {
      for (const auto& [x, y] : line.points) {
        s << "<circle cx=\"" << Num(px(x), 1) << "\" cy=\"" << Num(py(y), 1) << "\" r=\"3\" fill=\"" << line.colour << "\"/>";
      }
      s << "\n";
    }
  }
  double ly = legend_below ? H - B - 10 - 16 * static_cast<double>(series.size() - 1) : T + 14;
  for (const Series& line : series) {
    s << "<line x1=\"" << L + 8 << "\" y1=\"" << ly - 4 << "\" x2=\"" << L + 26 << "\" y2=\"" << ly - 4
      << "\" stroke=\"" << line.colour << "\" stroke-width=\"2\"" << (line.dashed ? " stroke-dasharray=\"6 4\"" : "")
      << "/><text x=\"" << L + 30 << "\" y=\"" << ly << "\">" << HtmlEscape(line.name) << "</text>\n";
    ly += 16;
  }
  s << "</svg>\n";
  return s.str();
}

// dAP by type as horizontal bars.
std::string ErrorChart(const ErrorSummary& e, bool statics, const std::string& title) {
  std::vector<size_t> slots;
  for (size_t k = 0; k < kErrorSlotNames.size(); ++k) {
    if (k != 6 || statics) slots.push_back(k);
  }
  constexpr double W = 440, L = 120, R = 110, row = 24, T = 30;
  const double H = T + row * static_cast<double>(slots.size()) + 10;
  double top = 0.05;
  for (size_t k : slots) top = std::max(top, e.dap[k]);
  std::ostringstream s;
  s << "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << " " << H << "\" role=\"img\" aria-label=\"" << HtmlEscape(title) << "\">\n"
    << "<text x=\"" << W / 2 << "\" y=\"18\" text-anchor=\"middle\" class=\"title\">" << HtmlEscape(title) << "</text>\n";
  double y = T;
  for (size_t k : slots) {
    const double v = std::max(0.0, e.dap[k]);
    const double len = (W - L - R) * v / top;
    const char* colour = k >= 7 ? "#888" : k == 5 ? "#d62728" : k == 6 ? "#9467bd" : "#1f77b4";
    s << "<text x=\"" << L - 6 << "\" y=\"" << y + 15 << "\" text-anchor=\"end\">" << kErrorSlotNames[k] << "</text>"
      << "<rect x=\"" << L << "\" y=\"" << y + 4 << "\" width=\"" << Num(std::max(len, 0.5), 1) << "\" height=\""
      << row - 8 << "\" fill=\"" << colour << "\"/><text x=\"" << L + len + 6 << "\" y=\"" << y + 15 << "\">"
      << Num(e.dap[k], 4) << " (" << e.counts[k] << ")</text>\n";
    y += row;
  }
  s << "</svg>\n";
  return s.str();
}

// Calibration at one threshold, from its curve (score, precision, and a
// true positive wherever recall grows).
std::string Calibration(const ApResult& ap, const std::string& split) {
  const PrecisionRecallCurve& c = ap.curve;
  if (c.score.empty()) return "<p class=\"note\">No prediction counts in this split: no calibration.</p>\n";
  const double lo = std::min(0.0, *std::min_element(c.score.begin(), c.score.end()));
  const double hi = std::max(1.0, *std::max_element(c.score.begin(), c.score.end()));
  const auto unit = [&](double score) { return (score - lo) / (hi - lo); };
  Series precision{"precision", kColours[0], {}, false, false};
  for (size_t k = 0; k < c.score.size(); ++k) precision.points.emplace_back(unit(c.score[k]), c.precision[k]);
  std::reverse(precision.points.begin(), precision.points.end());  // ascending score
  // Deciles of the predictions by score: mean score against the fraction of true positives.
  Series reliability{"true positives per score decile", kColours[1], {}, false, true};
  const size_t n = c.score.size();
  for (size_t d = 0; d < 10; ++d) {
    const size_t b = n * d / 10, e = n * (d + 1) / 10;
    if (e <= b) continue;
    double score = 0, tp = 0;
    for (size_t k = b; k < e; ++k) {
      score += c.score[k];
      tp += (k == 0 ? c.recall[0] > 0 : c.recall[k] > c.recall[k - 1]) ? 1 : 0;
    }
    reliability.points.emplace_back(unit(score / static_cast<double>(e - b)), tp / static_cast<double>(e - b));
  }
  std::sort(reliability.points.begin(), reliability.points.end());
  Series diagonal{"perfect calibration", "#999", {{0, 0}, {1, 1}}, true, false};
  const std::string x_label = lo == 0.0 && hi == 1.0 ? "score" : "score, scaled from [" + Num(lo, 3) + ", " + Num(hi, 3) + "]";
  double marker = -1;
  std::string marker_label;
  if (ap.best_f1) {
    marker = unit(ap.best_f1->score_threshold);
    marker_label = "best F1 " + Num(ap.best_f1->f1, 3) + " at " + Num(ap.best_f1->score_threshold, 3);
  }
  return Plot(split + ": precision at a score threshold (IoU " + Num(ap.iou_threshold, 2) + ")", x_label,
              "precision of predictions >= score", {precision}, marker, marker_label) +
         Plot(split + ": reliability (IoU " + Num(ap.iou_threshold, 2) + ")", x_label, "fraction true positive",
              {reliability, diagonal});
}

std::string PrCurves(const SplitResult& s, Protocol protocol) {
  std::vector<Series> series;
  for (size_t t = 0; t < s.ap.size(); ++t) {
    const ApResult& ap = s.ap[t];
    Series line{"IoU " + Num(ap.iou_threshold, 2) + ": AP " + Figure(ap.ap, 3), kColours[t % kColours.size()], {}, false, false};
    if (protocol == Protocol::kCoco && !ap.interpolated_precision.empty()) {
      const size_t n = ap.interpolated_precision.size();
      for (size_t k = 0; k < n; ++k) {
        const bool reached = k < ap.interpolated_score.size() && std::isfinite(ap.interpolated_score[k]);
        if (!reached) break;
        line.points.emplace_back(static_cast<double>(k) / static_cast<double>(n - 1), ap.interpolated_precision[k]);
      }
    } else {
      for (size_t k = 0; k < ap.curve.recall.size(); ++k) line.points.emplace_back(ap.curve.recall[k], ap.curve.precision[k]);
    }
    series.push_back(std::move(line));
  }
  return Plot(s.name + ": precision-recall", "recall", "precision", series, -1, "", true);
}

constexpr const char* kStyle = R"(
body { font: 14px/1.45 "DejaVu Sans", Arial, sans-serif; margin: 24px auto; max-width: 1400px; color: #222; padding: 0 16px; }
h1 { font-size: 22px; } h2 { font-size: 18px; border-bottom: 1px solid #ddd; padding-bottom: 4px; margin-top: 28px; }
table { border-collapse: collapse; margin: 8px 0; } th, td { border: 1px solid #ccc; padding: 3px 8px; }
td.n { text-align: right; font-variant-numeric: tabular-nums; } th { background: #f3f3f3; }
.plots { display: flex; flex-wrap: wrap; gap: 12px; } svg.plot { font-size: 11px; background: #fafafa; }
svg .title { font-size: 12px; font-weight: bold; } .note { color: #555; } .bad { color: #b00; font-weight: bold; }
.worst { display: flex; flex-wrap: wrap; gap: 12px; } .worst figure { margin: 0; max-width: 440px; }
.worst img { max-width: 440px; border: 1px solid #ccc; } figcaption { font-size: 12px; color: #444; word-break: break-all; }
.lightbox { display: none; position: fixed; inset: 0; background: rgba(0,0,0,0.85); z-index: 10; align-items: center;
            justify-content: center; flex-direction: column; }
.lightbox:target { display: flex; } .lightbox img { max-width: 96vw; max-height: 88vh; } .lightbox a { color: #fff; }
code { background: #f3f3f3; padding: 0 3px; } .lightbox p { color: #fff; }
)";

constexpr const char* kScript = R"(
addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images), ok = 0;
  images.forEach(function (img) {
    if (img.complete && img.naturalWidth > 0) { ok++; return; }
    var note = document.createElement('p');
    note.className = 'bad';
    note.textContent = 'this image could not be decoded';
    img.parentNode.insertBefore(note, img.nextSibling);
  });
  document.body.setAttribute('data-decoded', ok + '/' + images.length);
});
)";

}  // namespace

std::string RenderHtmlReport(const ScoreResult& run, const HtmlReportContent& content) {
  const EvaluationResult& result = run.result;
  const EvaluationOptions& o = result.options;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << HtmlEscape(content.title)
    << "</title>\n<style>" << kStyle << "</style>\n<script>" << kScript << "</script>\n</head>\n<body>\n<h1>"
    << HtmlEscape(content.title) << "</h1>\n" << content.intro_html;
  if (!content.links.empty()) {
    h << "<p>";
    for (size_t k = 0; k < content.links.size(); ++k) {
      h << (k ? " · " : "") << "<a href=\"" << HtmlEscape(content.links[k].second) << "\">"
        << HtmlEscape(content.links[k].first) << "</a>";
    }
    h << "</p>\n";
  }
  const ScoreInputs& in = content.inputs;
  h << "<p>Ground truth <code>" << HtmlEscape(in.gt_path) << "</code> (" << in.num_images << " images, "
    << in.num_gt_boxes << " boxes); predictions <code>" << HtmlEscape(in.pred_path) << "</code> ("
    << in.num_predictions << ")";
  if (!in.splits_path.empty()) h << "; splits <code>" << HtmlEscape(in.splits_path) << "</code>";
  h << ".<br>Protocol <code>" << ProtocolName(o.protocol) << "</code>";
  if (o.protocol == Protocol::kCoco) h << ", maxDets " << o.max_dets;
  h << "; CD over predictions with score &gt;= " << HtmlEscape(FormatThreshold(o.center_distance.min_score)) << "; classes: "
    << (run.per_class ? "each on its own, split figures the means" : run.selection.empty() ? "every box one class" : "pooled");
  for (size_t k = 0; k < run.selection.size(); ++k) h << (k ? ", " : " ") << HtmlEscape(run.selection[k]);
  h << ".</p>\n";
  for (const std::string& w : run.warnings) h << "<p class=\"note\">Warning: " << HtmlEscape(w) << "</p>\n";
  // Summary.
  h << "<h2>Summary</h2>\n<table>\n<tr><th>split</th><th>images</th><th>gt</th><th>pred</th>";
  for (double t : o.iou_thresholds) h << "<th>" << HtmlEscape(ApKey(t)) << "</th>";
  h << "<th>CD (px)</th></tr>\n";
  for (const SplitResult& s : result.splits) {
    h << "<tr><td>" << HtmlEscape(s.name) << "</td><td class=\"n\">" << s.num_images << "</td><td class=\"n\">" << s.num_gt
      << "</td><td class=\"n\">" << s.num_predictions << "</td>";
    for (const ApResult& ap : s.ap) h << "<td class=\"n\">" << Figure(ap.ap, 4) << "</td>";
    h << "<td class=\"n\">" << Figure(s.center_distance.cd, 2) << "</td></tr>\n";
  }
  h << "</table>\n";
  // PR curves.
  h << "<h2>Precision-recall curves</h2>\n<div class=\"plots\">\n";
  for (const SplitResult& s : result.splits) h << PrCurves(s, o.protocol);
  h << "</div>\n";
  // Errors.
  if (!run.errors.empty()) {
    const ErrorOptions& eo = run.errors.front().options;
    h << "<h2>Why: the error breakdown</h2>\n<p class=\"note\">TIDE's error types at IoU "
      << HtmlEscape(FormatThreshold(eo.foreground_iou)) << " (background " << HtmlEscape(FormatThreshold(eo.background_iou))
      << "): each bar is the AP gained when that error alone is fixed (the count beside it); false_positives and "
         "false_negatives fix every one of their kind. Definitions in docs/metrics.md.</p>\n<div class=\"plots\">\n";
    for (size_t k = 0; k < run.errors.size() && k < result.splits.size(); ++k) {
      const ErrorSummary& e = run.errors[k].mean;
      if (!e.defined) {
        h << "<p class=\"note\">" << HtmlEscape(result.splits[k].name) << ": no ground truth and no prediction.</p>\n";
        continue;
      }
      h << ErrorChart(e, !run.static_boxes.empty(), result.splits[k].name + ": AP " + Num(e.ap, 4) + ", dAP by type");
    }
    h << "</div>\n";
  }
  // Calibration.
  h << "<h2>Calibration</h2>\n<p class=\"note\">At the first threshold: the precision of the predictions kept at "
       "each score threshold (the dashed line: the best-F1 threshold), and the fraction of true positives among "
       "each tenth of the predictions by score against their mean score.</p>\n<div class=\"plots\">\n";
  for (const SplitResult& s : result.splits) {
    if (!s.ap.empty()) h << Calibration(s.ap.front(), s.name);
  }
  h << "</div>\n";
  // Worst images.
  h << "<h2>The images that lose the most AP";
  if (!content.worst_split.empty()) h << " (" << HtmlEscape(content.worst_split) << ")";
  h << "</h2>\n";
  if (content.worst.empty()) {
    h << "<p class=\"note\">" << HtmlEscape(content.images_note.empty() ? "No images." : content.images_note) << "</p>\n";
  } else {
    h << "<p class=\"note\">Predictions green (score beside), ground truth blue, static vehicles dashed; each false "
         "positive and missed box labelled with its error type. Click an image for its full size.</p>\n"
         "<div class=\"worst\">\n";
    for (size_t k = 0; k < content.worst.size(); ++k) {
      const ReportImage& im = content.worst[k];
      const std::string id = "image-" + std::to_string(k + 1);
      h << "<figure><a href=\"#" << id << "\"><img alt=\"" << HtmlEscape(im.key) << "\" src=\"data:image/png;base64,"
        << Base64(im.thumbnail_png) << "\"></a><figcaption>" << k + 1 << ". " << HtmlEscape(im.key) << ": AP lost "
        << Num(im.ap_lost, 4) << "</figcaption></figure>\n";
    }
    h << "</div>\n";
    for (size_t k = 0; k < content.worst.size(); ++k) {
      const ReportImage& im = content.worst[k];
      h << "<div class=\"lightbox\" id=\"image-" << k + 1 << "\"><img alt=\"" << HtmlEscape(im.key)
        << " (full size)\" src=\"data:image/png;base64,"
        << Base64(im.full_png.empty() ? im.thumbnail_png : im.full_png) << "\"><p><a href=\"#\">close</a> · "
        << HtmlEscape(im.key) << "</p></div>\n";
    }
  }
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace avdet
