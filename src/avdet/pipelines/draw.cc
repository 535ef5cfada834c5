#include "avdet/pipelines/draw.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <stdexcept>

#include "avdet/baselines/heatmap.h"
#include "avdet/core/error.h"
#include "avdet/core/split.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/image_decode.h"
#include "avdet/io/image_keys.h"
#include "avdet/io/output_files.h"
#include "avdet/io/splits_reader.h"
#include "avdet/io/yolo_predictions.h"
#include "avdet/pipelines/score.h"
#include "avdet/report/html_report.h"

namespace avdet {

namespace fs = std::filesystem;

namespace {

// The image extensions a key's file may have, tried in this order.
constexpr const char* kDrawImageExtensions[] = {".jpg", ".jpeg", ".png", ".JPG", ".JPEG", ".PNG",
                                                ".bmp", ".tif", ".tiff"};

// Colours, BGR: the paper's green predictions and blue ground truth.
const cv::Scalar kPredColour(0, 210, 0);
const cv::Scalar kGtColour(255, 60, 0);
const cv::Scalar kStaticColour(255, 190, 110);  // light blue, dashed
const cv::Scalar kGtTextColour(255, 160, 60);

std::string DrawExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// The image file a key names inside `dir`.
std::string FindKeyImage(const std::string& dir, const std::string& key, const std::string& gt_path) {
  const std::string base = PathInside(dir, key, {}, gt_path, "image \"" + PrintableText(key) + "\"");
  for (const char* ext : kDrawImageExtensions) {
    std::error_code ec;
    if (fs::is_regular_file(base + ext, ec)) return base + ext;
  }
  throw InputError(base, "", "no image (.jpg, .jpeg, .png, .bmp, .tif) for this key in --images " + dir);
}

// The images drawn, in figure order, and their AP lost (worst only).
std::vector<uint32_t> ChooseImages(const DrawOptions& o, const GroundTruthSet& gt, const PredictionSet& preds,
                                   const ErrorOptions& eo, const StaticBoxes& statics, std::vector<double>* lost) {
  std::vector<uint32_t> chosen;
  if (!o.keys.empty()) {
    const ImageKeyResolver resolver(gt);
    for (const std::string& key : o.keys) {
      // The rule of a results file's string keys: the key, without its extension, or a stem one image has.
      const auto at = resolver.ByKey(key, o.gt_path, "--keys");
      if (!at) {
        throw InputError(o.gt_path, "--keys \"" + PrintableText(key) + "\"", "no image with this key in the ground truth");
      }
      chosen.push_back(static_cast<uint32_t>(*at));
    }
    return chosen;
  }
  const std::vector<Split> splits = o.splits_path.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(o.splits_path);
  const auto split = std::find_if(splits.begin(), splits.end(), [&](const Split& s) { return s.name == o.split; });
  if (split == splits.end()) {
    throw InputError(o.splits_path.empty() ? std::string("--split") : o.splits_path, "split \"" + PrintableText(o.split) + "\"",
                     o.splits_path.empty() ? "no such split: without --splits the only split is \"full\""
                                           : "no such split in the splits file");
  }
  std::vector<uint32_t> members;
  for (size_t i = 0; i < gt.NumImages(); ++i) {
    if (split->Contains(gt.images()[i])) members.push_back(static_cast<uint32_t>(i));
  }
  if (members.empty()) {
    throw InputError(o.gt_path, "split \"" + PrintableText(o.split) + "\"", "no image of the ground truth is in this split");
  }
  const std::vector<double> per_image = ApLostPerImage(preds, gt, members, eo, statics);
  std::vector<size_t> order(members.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return per_image[a] > per_image[b]; });
  order.resize(std::min(order.size(), static_cast<size_t>(o.worst)));
  for (size_t k : order) {
    chosen.push_back(members[k]);
    lost->push_back(per_image[k]);
  }
  return chosen;
}

// Flat offsets of each image's boxes in a set (num_images + 1).
template <class Set>
std::vector<size_t> FlatOffsets(const Set& set, size_t num_images) {
  std::vector<size_t> offsets(num_images + 1, 0);
  for (size_t i = 0; i < num_images; ++i) offsets[i + 1] = offsets[i] + set.BoxesOf(i).size();
  return offsets;
}

std::string ScoreText(double score) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", score);
  return buffer;
}

// The label of a ground truth box by its type.
std::string GtLabel(ErrorType type) {
  if (type == ErrorType::kMissed) return "missed";
  if (type == ErrorType::kFalseNegative) return "unmatched";
  return "";
}

cv::Point At(double x, double y) { return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))}; }

// A dashed rectangle: dashes of `dash` pixels with gaps as long.
void DashedRectangle(cv::Mat& img, const cv::Rect2d& r, const cv::Scalar& colour, int thickness, int dash) {
  auto line = [&](cv::Point2d a, cv::Point2d b) {
    const double length = cv::norm(b - a);
    if (length <= 0) return;
    const cv::Point2d step = (b - a) / length;
    for (double s = 0; s < length; s += 2 * dash) {
      const double e = std::min(length, s + dash);
      cv::line(img, At(a.x + step.x * s, a.y + step.y * s), At(a.x + step.x * e, a.y + step.y * e), colour, thickness,
               cv::LINE_8);
    }
  };
  const cv::Point2d tl(r.x, r.y), tr(r.x + r.width, r.y), br(r.x + r.width, r.y + r.height), bl(r.x, r.y + r.height);
  line(tl, tr);
  line(tr, br);
  line(br, bl);
  line(bl, tl);
}

// Text with a dark outline, readable over any image.
void OutlinedText(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
                  int thickness) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), thickness + 2, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

struct DrawStyle {
  int thickness = 2;
  double text_scale = 0.5;
  int text_thickness = 1;
  int caption_height = 24;
  int gap = 6;
};

DrawStyle StyleFor(int cell_width) {
  const double f = cell_width / 800.0;
  DrawStyle s;
  s.thickness = std::max(1, static_cast<int>(std::lround(2 * f)));
  s.text_scale = std::max(0.3, 0.5 * f);
  s.text_thickness = std::max(1, static_cast<int>(std::lround(f)));
  s.caption_height = std::max(14, static_cast<int>(std::lround(26 * f)));
  s.gap = std::max(2, static_cast<int>(std::lround(6 * f)));
  return s;
}

// The boxes of one cell drawn on its image (cell coordinates: box - origin).
void DrawBoxes(cv::Mat& img, const DrawnCell& cell, const DrawStyle& style) {
  for (const DrawnBox& b : cell.boxes) {
    const cv::Rect2d r(b.box.x - cell.x, b.box.y - cell.y, b.box.w, b.box.h);
    if (b.kind == DrawnKind::kStatic) {
      DashedRectangle(img, r, kStaticColour, style.thickness, 4 * style.thickness + 2);
    } else {
      cv::rectangle(img, At(r.x, r.y), At(r.x + r.width, r.y + r.height),
                    b.kind == DrawnKind::kPrediction ? kPredColour : kGtColour, style.thickness, cv::LINE_8);
    }
  }
  // Labels after every box, so that no box covers one.
  for (const DrawnBox& b : cell.boxes) {
    if (b.label.empty()) continue;
    OutlinedText(img, b.label, At(b.label_x - cell.x, b.label_y - cell.y), style.text_scale,
                 b.kind == DrawnKind::kPrediction ? kPredColour : kGtTextColour, style.text_thickness);
  }
}

// Places the cell's labels (figure pixels): each where it overlaps no label
// placed before it, the highest-scored predictions first, then the ground
// truth; candidates above the box, below it, inside its top, then stacked
// upwards; all kept inside the cell's image.
void PlaceLabels(DrawnCell* cell, const DrawStyle& style) {
  std::vector<size_t> order;
  for (size_t k = cell->boxes.size(); k-- > 0;) {
    if (!cell->boxes[k].label.empty() && cell->boxes[k].kind == DrawnKind::kPrediction) order.push_back(k);
  }
  for (size_t k = 0; k < cell->boxes.size(); ++k) {
    if (!cell->boxes[k].label.empty() && cell->boxes[k].kind != DrawnKind::kPrediction) order.push_back(k);
  }
  std::vector<cv::Rect2d> placed;
  for (size_t k : order) {
    DrawnBox& b = cell->boxes[k];
    int baseline = 0;
    const cv::Size size = cv::getTextSize(b.label, cv::FONT_HERSHEY_SIMPLEX, style.text_scale, style.text_thickness, &baseline);
    const double w = size.width + 2, h = size.height + baseline + 2, pad = style.thickness + 1;
    // Top-left corners of the text's rectangle.
    const double above = b.box.y - pad - h, below = b.box.Bottom() + pad, inside = b.box.y + pad;
    std::vector<double> tops = b.kind == DrawnKind::kPrediction ? std::vector<double>{above, below, inside}
                                                                : std::vector<double>{below, above};
    for (int up = 1; up <= 4; ++up) tops.push_back(above - up * h);
    const double x = std::clamp(b.box.x, static_cast<double>(cell->x), std::max<double>(cell->x, cell->x + cell->width - w));
    auto fit = [&](double top) { return std::clamp(top, static_cast<double>(cell->y), std::max<double>(cell->y, cell->y + cell->height - h)); };
    cv::Rect2d chosen(x, fit(tops[0]), w, h);
    for (double top : tops) {
      const cv::Rect2d r(x, fit(top), w, h);
      if (std::none_of(placed.begin(), placed.end(), [&](const cv::Rect2d& p) { return (p & r).area() > 0; })) {
        chosen = r;
        break;
      }
    }
    placed.push_back(chosen);
    b.label_x = chosen.x + 1;
    b.label_y = chosen.y + size.height + 1;
  }
}

// The image with the heatmap blended over it, at the cell's size.
cv::Mat CellImage(const std::string& image_path, const std::string& heatmap_path, int cell_width, double alpha,
                  double* scale) {
  const cv::Mat image = DecodeImage(image_path, ImageDecodeMode::kColor, kMaxImagePixels);
  *scale = static_cast<double>(cell_width) / image.cols;
  const int64_t height = std::max<int64_t>(1, std::llround(image.rows * *scale));
  if (const std::string problem = ImagePixelsProblem(cell_width, height); !problem.empty()) {
    throw InputError(image_path, "", "scaled to --cell-width " + std::to_string(cell_width) + " it " + problem);
  }
  // (the height rounded: boxes are placed at `scale` both ways, within half a pixel)
  cv::Mat cell;
  cv::resize(image, cell, cv::Size(cell_width, static_cast<int>(height)), 0, 0, cv::INTER_AREA);
  if (!heatmap_path.empty()) {
    const cv::Mat heat = baselines::ReadHeatmap(heatmap_path);
    cv::Mat scaled, clipped, bytes, coloured;
    cv::resize(heat, scaled, cell.size(), 0, 0, cv::INTER_LINEAR);
    cv::min(cv::max(scaled, 0.0), 1.0, clipped);
    clipped.convertTo(bytes, CV_8U, 255.0);
    cv::applyColorMap(bytes, coloured, cv::COLORMAP_JET);
    cv::addWeighted(coloured, alpha, cell, 1.0 - alpha, 0.0, cell);
  }
  return cell;
}

std::string EncodePng(const cv::Mat& img, const std::string& named) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", img, bytes)) throw std::runtime_error(named + ": PNG encoding failed");
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

// Text as XML character data or an attribute value: the five special
// characters escaped, bytes that are not printable ASCII as PrintableText
// writes them (so every name parses whatever its bytes).
std::string XmlText(std::string_view text) { return HtmlEscape(PrintableText(text)); }

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", v);
  std::string s = buffer;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string SvgColour(const cv::Scalar& bgr) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "#%02x%02x%02x", static_cast<int>(bgr[2]), static_cast<int>(bgr[1]),
                static_cast<int>(bgr[0]));
  return buffer;
}

std::string SvgFigure(const DrawResult& r, const std::vector<std::string>& cell_pngs, const DrawStyle& style) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"" +
       std::to_string(r.width) + "\" height=\"" + std::to_string(r.height) + "\" viewBox=\"0 0 " +
       std::to_string(r.width) + " " + std::to_string(r.height) + "\" style=\"background-color:#ffffff\">\n";
  const std::string font = "font-family=\"sans-serif\" font-size=\"" + Number(style.text_scale * 26) + "\"";
  for (size_t c = 0; c < r.cells.size(); ++c) {
    const DrawnCell& cell = r.cells[c];
    s += "<g>\n<title>" + XmlText(cell.key) + "</title>\n";
    s += "<image x=\"" + std::to_string(cell.x) + "\" y=\"" + std::to_string(cell.y) + "\" width=\"" +
         std::to_string(cell.width) + "\" height=\"" + std::to_string(cell.height) +
         "\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64," + Base64(cell_pngs[c]) + "\"/>\n";
    for (const DrawnBox& b : cell.boxes) {
      const cv::Scalar colour = b.kind == DrawnKind::kPrediction ? kPredColour
                                : b.kind == DrawnKind::kGroundTruth ? kGtColour
                                                                    : kStaticColour;
      const char* kind = b.kind == DrawnKind::kPrediction ? "prediction" : b.kind == DrawnKind::kGroundTruth ? "ground-truth" : "static";
      s += "<rect class=\"" + std::string(kind) + "\" x=\"" + Number(b.box.x) + "\" y=\"" + Number(b.box.y) +
           "\" width=\"" + Number(b.box.w) + "\" height=\"" + Number(b.box.h) + "\" fill=\"none\" stroke=\"" +
           SvgColour(colour) + "\" stroke-width=\"" + std::to_string(style.thickness) + "\"" +
           (b.kind == DrawnKind::kStatic ? " stroke-dasharray=\"" + std::to_string(4 * style.thickness + 2) + "\"" : "") +
           "/>\n";
    }
    for (const DrawnBox& b : cell.boxes) {
      if (b.label.empty()) continue;
      const bool pred = b.kind == DrawnKind::kPrediction;
      s += "<text x=\"" + Number(b.label_x) + "\" y=\"" + Number(b.label_y) + "\" " + font + " fill=\"" +
           SvgColour(pred ? kPredColour : kGtTextColour) + "\" stroke=\"#000000\" stroke-width=\"0.6\" paint-order=\"stroke\">" +
           XmlText(b.label) + "</text>\n";
    }
    s += "<text x=\"" + std::to_string(cell.x + 4) + "\" y=\"" +
         std::to_string(cell.y + cell.height + style.caption_height * 3 / 4) + "\" " + font + " fill=\"#000000\">" +
         XmlText(cell.key) + "</text>\n</g>\n";
  }
  s += "</svg>\n";
  return s;
}

}  // namespace

bool DrawOptions::IsValid(std::string* error) const {
  if (gt_path.empty()) return Invalid(error, "--gt is required");
  if (pred_path.empty()) return Invalid(error, "--pred is required");
  if (images_dir.empty()) return Invalid(error, "--images is required");
  if (keys.empty() == (worst == 0)) return Invalid(error, "give either --keys KEY... or --worst N (with --split NAME)");
  if (!keys.empty() && keys.size() > static_cast<size_t>(kMaxDrawCells)) {
    return Invalid(error, "--keys: at most " + std::to_string(kMaxDrawCells) + " images in one figure");
  }
  if (worst != 0 && (worst < 1 || worst > kMaxDrawCells)) {
    return Invalid(error, "--worst must lie in [1, " + std::to_string(kMaxDrawCells) + "]");
  }
  if (worst != 0 && split.empty()) return Invalid(error, "--worst needs --split NAME (\"full\": every image)");
  if (worst == 0 && !split.empty()) return Invalid(error, "--split goes with --worst N");
  if (cols < 1 || cols > kMaxDrawCells) return Invalid(error, "--cols must lie in [1, " + std::to_string(kMaxDrawCells) + "]");
  if (cell_width < 64 || cell_width > 4096) return Invalid(error, "--cell-width must lie in [64, 4096]");
  if (!(heatmap_alpha >= 0 && heatmap_alpha <= 1)) return Invalid(error, "--heatmap-alpha must lie in [0, 1]");
  if (!std::isfinite(min_score)) return Invalid(error, "--min-score must be a finite number");
  if (max_dets < 0) return Invalid(error, "--max-dets must be >= 0");
  if (!(foreground_iou > 0 && foreground_iou <= 1)) return Invalid(error, "--iou must lie in (0, 1]");
  if (!(background_iou >= 0 && background_iou <= foreground_iou)) {
    return Invalid(error, "--background-iou must lie in [0, --iou]");
  }
  if (out.empty()) return Invalid(error, "--out FILE (.png or .svg) is required");
  for (const std::string& file : out) {
    const std::string ext = DrawExtension(file);
    if (ext != ".png" && ext != ".svg") {
      return Invalid(error, "--out " + PrintableText(file) + ": expected a .png or .svg file name");
    }
  }
  return true;
}

std::vector<std::string> DrawOptions::Inputs() const {
  return {gt_path, pred_path, heatmaps_dir, static_path, images_dir, splits_path, gt_read.yolo_names, gt_read.images_dir};
}

DrawResult RunDraw(const DrawOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<NamedOutput> outputs;
  for (const std::string& file : o.out) {
    RefuseOutputOverInput(file, o.Inputs(),
                          {{o.images_dir, {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff"}},
                           {o.heatmaps_dir, {".npy", ".png", ".tif", ".tiff"}},
                           {o.gt_path, {".xml", ".txt"}},
                           {o.pred_path, {".txt"}},
                           {o.static_path, {".xml", ".txt"}}});
    outputs.push_back({"--out", file, false});
  }
  RefuseOverlappingOutputs(outputs);

  const GroundTruthSet gt = ReadGroundTruth(o.gt_path, o.gt_read);
  std::error_code ec;
  const PredictionSet preds = fs::is_directory(o.pred_path, ec) ? ReadYoloPredictions(o.pred_path, gt)
                                                                 : ReadCocoResults(o.pred_path, gt);
  const StaticBoxes statics = o.static_path.empty() ? StaticBoxes{} : ReadStaticBoxes(o.static_path, gt);
  ErrorOptions eo;
  eo.foreground_iou = o.foreground_iou;
  eo.background_iou = o.background_iou;
  eo.max_dets = o.max_dets;
  std::vector<double> lost;
  const std::vector<uint32_t> chosen = ChooseImages(o, gt, preds, eo, statics, &lost);
  // The types over the drawn images, each once (a key may be drawn twice).
  std::vector<uint32_t> distinct = chosen;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  ErrorTypes types;
  BreakDownErrors(preds, gt, distinct, eo, statics, &types);
  const std::vector<size_t> pred_at = FlatOffsets(preds, gt.NumImages());
  const std::vector<size_t> gt_at = FlatOffsets(gt, gt.NumImages());

  // Each cell's image first (bounded one at a time), then the layout.
  const DrawStyle style = StyleFor(o.cell_width);
  DrawResult result;
  std::vector<cv::Mat> images;
  int64_t cell_pixels = 0;
  const int cols = std::min<int>(o.cols, static_cast<int>(chosen.size()));
  std::vector<int> row_height((chosen.size() + static_cast<size_t>(cols) - 1) / static_cast<size_t>(cols), 0);
  for (size_t c = 0; c < chosen.size(); ++c) {
    const ImageInfo& info = gt.images()[chosen[c]];
    const std::string image_path = FindKeyImage(o.images_dir, info.key, o.gt_path);
    const std::string heatmap_path = o.heatmaps_dir.empty() ? "" : baselines::FindHeatmap(o.heatmaps_dir, info.key);
    DrawnCell cell;
    cell.key = info.key;
    images.push_back(CellImage(image_path, heatmap_path, o.cell_width, o.heatmap_alpha, &cell.scale));
    cell.width = images.back().cols;
    cell.height = images.back().rows;
    // The figure holds every cell: their pixels so far bound it before the next is read.
    cell_pixels += static_cast<int64_t>(cell.width) * cell.height;
    if (cell_pixels > kMaxImagePixels) {
      throw InputError(image_path, "", "the figure's images up to this one have " + std::to_string(cell_pixels) +
                                           " pixels; a figure may have at most 64 megapixels (fewer images or a smaller --cell-width)");
    }
    cell.ap_lost = lost.empty() ? 0.0 : lost[c];
    int& row = row_height[c / static_cast<size_t>(cols)];
    row = std::max(row, cell.height + style.caption_height);
    result.cells.push_back(std::move(cell));
  }
  int64_t figure_height = style.gap;
  for (int h : row_height) figure_height += h + style.gap;
  const int64_t figure_width = style.gap + static_cast<int64_t>(cols) * (o.cell_width + style.gap);
  if (const std::string problem = ImagePixelsProblem(figure_width, figure_height); !problem.empty()) {
    throw InputError(o.images_dir, "", "the figure of these " + std::to_string(chosen.size()) + " images " + problem +
                                           " (fewer images or a smaller --cell-width)");
  }
  result.width = static_cast<int>(figure_width);
  result.height = static_cast<int>(figure_height);

  // Positions and boxes in figure pixels.
  int y = style.gap;
  for (size_t c = 0; c < chosen.size(); ++c) {
    const size_t row = c / static_cast<size_t>(cols);
    if (c > 0 && c % static_cast<size_t>(cols) == 0) y += row_height[row - 1] + style.gap;
    DrawnCell& cell = result.cells[c];
    cell.x = style.gap + static_cast<int>(c % static_cast<size_t>(cols)) * (o.cell_width + style.gap);
    cell.y = y;
    auto place = [&](const Box& b) {
      return Box{cell.x + b.x * cell.scale, cell.y + b.y * cell.scale, b.w * cell.scale, b.h * cell.scale};
    };
    const uint32_t image = chosen[c];
    for (const Box& b : statics.Of(image)) cell.boxes.push_back({DrawnKind::kStatic, place(b), 1.0, ErrorType::kNone, ""});
    const auto gts = gt.BoxesOf(image);
    for (size_t k = 0; k < gts.size(); ++k) {
      const ErrorType type = types.gt_types.empty() ? ErrorType::kNone : types.gt_types[gt_at[image] + k];
      cell.boxes.push_back({DrawnKind::kGroundTruth, place(gts[k].box), 1.0, type, GtLabel(type)});
    }
    // The predictions the breakdown takes: the highest max_dets (ties in
    // file order), of score >= min_score.
    const auto ps = preds.BoxesOf(image);
    const auto file_order = preds.FileOrderOf(image);
    std::vector<size_t> order(ps.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return ps[a].score != ps[b].score ? ps[a].score > ps[b].score : file_order[a] < file_order[b];
    });
    if (o.max_dets > 0 && order.size() > static_cast<size_t>(o.max_dets)) order.resize(static_cast<size_t>(o.max_dets));
    std::reverse(order.begin(), order.end());  // the highest drawn last, on top
    for (size_t k : order) {
      if (!(ps[k].score >= o.min_score)) continue;
      const ErrorType type = types.prediction_types.empty() ? ErrorType::kNone
                                                            : types.prediction_types[pred_at[image] + k];
      std::string label = ScoreText(ps[k].score);
      if (type != ErrorType::kNone) label += std::string(" ") + ErrorTypeName(type);
      cell.boxes.push_back({DrawnKind::kPrediction, place(ps[k].box), ps[k].score, type, label});
    }
    PlaceLabels(&cell, style);
  }

  // The raster figure, and each cell's image for the SVG.
  cv::Mat figure(result.height, result.width, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<std::string> cell_pngs;
  const bool svg = std::any_of(o.out.begin(), o.out.end(), [](const std::string& f) { return DrawExtension(f) == ".svg"; });
  for (size_t c = 0; c < result.cells.size(); ++c) {
    const DrawnCell& cell = result.cells[c];
    if (svg) cell_pngs.push_back(EncodePng(images[c], cell.key));
    cv::Mat drawn = images[c].clone();
    DrawBoxes(drawn, cell, style);
    drawn.copyTo(figure(cv::Rect(cell.x, cell.y, cell.width, cell.height)));
    cv::Mat caption = figure(cv::Rect(cell.x, cell.y + cell.height, cell.width, style.caption_height));
    cv::putText(caption, PrintableText(cell.key), cv::Point(4, style.caption_height * 3 / 4), cv::FONT_HERSHEY_SIMPLEX,
                style.text_scale, cv::Scalar(0, 0, 0), style.text_thickness, cv::LINE_AA);
    images[c].release();
  }
  // Every output encoded before the first is written.
  std::vector<std::string> contents;
  for (const std::string& file : o.out) {
    contents.push_back(DrawExtension(file) == ".png" ? EncodePng(figure, file) : SvgFigure(result, cell_pngs, style));
  }
  for (size_t k = 0; k < o.out.size(); ++k) {
    WriteFileAtomically(o.out[k], contents[k]);
    result.written.push_back(o.out[k]);
  }
  return result;
}

}  // namespace avdet
