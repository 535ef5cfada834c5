// One report page of a score run: a single self-contained HTML file (no
// network, no external script, style sheet or font; plots as inline SVG,
// images as data URIs) that a person opens in a browser:
//   - what was scored (inputs, protocol, classes);
//   - the summary table per split (images, boxes, AP at each threshold, CD);
//   - the precision-recall curves per split (coco: the 101 interpolated
//     points; voc, voc11: the curve at most kMaxCurvePoints points);
//   - the error breakdown per split as a bar chart of dAP by type (with the
//     run's errors: ScoreOptions::errors);
//   - calibration at the first threshold: precision against the score
//     threshold, the best-F1 threshold marked, and the reliability curve
//     (the fraction of true positives among the predictions of each score
//     decile against the decile's mean score, beside the diagonal);
//   - the images that lose the most AP (given as PNG bytes), each a
//     thumbnail that opens its full-size picture on the page (CSS :target,
//     no script needed).
// A short inline script marks an image the browser cannot decode with a
// visible note and counts the decoded ones in <body data-decoded="k/n">.
// Every text from the inputs (paths, class and split names, keys) is
// escaped.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "avdet/pipelines/score.h"
#include "avdet/report/score_report.h"

namespace avdet {

// The most points of one plotted curve (a longer one is thinned evenly,
// its last point kept).
inline constexpr size_t kMaxCurvePoints = 400;

struct ReportImage {
  std::string key;
  double ap_lost = 0.0;       // the AP its errors cost (ApLostPerImage)
  std::string thumbnail_png;  // PNG bytes
  std::string full_png;       // PNG bytes; empty: the thumbnail is shown
};

struct HtmlReportContent {
  std::string title = "avdet report";
  ScoreInputs inputs;
  std::string worst_split;                // the split the images come from
  std::vector<ReportImage> worst;         // most AP lost first
  std::string images_note;                // why there are no images, when there are none
  std::vector<std::pair<std::string, std::string>> links;  // (text, relative href) listed at the top
  std::string intro_html;                 // trusted HTML placed under the title (the caller's own markup)
};

std::string RenderHtmlReport(const ScoreResult& run, const HtmlReportContent& content);

// Text escaped for HTML element content and attribute values.
std::string HtmlEscape(std::string_view text);

// RFC 4648 base64 of `bytes` (with padding), for data URIs.
std::string Base64(std::string_view bytes);

}  // namespace avdet
