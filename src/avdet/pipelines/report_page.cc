#include "avdet/pipelines/report_page.h"

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>

#include "avdet/core/error.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/pipelines/draw.h"
#include "avdet/report/html_report.h"

namespace avdet {

namespace fs = std::filesystem;

bool ReportPageOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "--out: a report file (.html) is required");
  if (fs::path(out).extension() != ".html" && fs::path(out).extension() != ".htm") {
    return Invalid(error, "--out: expected a .html file");
  }
  if (worst < 0 || worst > kMaxReportImages) {
    return Invalid(error, "--worst: expected 0 to " + std::to_string(kMaxReportImages));
  }
  for (const int w : {thumbnail_width, full_width}) {
    if (w < 64 || w > 4096) return Invalid(error, "image widths: expected 64 to 4096 pixels");
  }
  if (!heatmaps_dir.empty() && images_dir.empty()) return Invalid(error, "--heatmaps needs --images (the pictures they go over)");
  return score.IsValid(error);
}

namespace {

// A folder of this run's own for the drawn figures, removed however the run ends.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "avdet_report_XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder under " + fs::temp_directory_path().string());
    path_ = pattern;
    RegisterTemporary(path_);
  }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
    UnregisterTemporary(path_);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Each cell of a drawn figure as PNG bytes (the image with its boxes and labels).
std::vector<std::string> CellPngs(const DrawResult& drawn, const std::string& figure) {
  const cv::Mat image = cv::imread(figure, cv::IMREAD_COLOR);
  if (image.empty()) throw std::runtime_error("cannot read back the drawn figure " + figure);
  std::vector<std::string> out;
  for (const DrawnCell& c : drawn.cells) {
    const cv::Rect rect = cv::Rect(c.x, c.y, c.width, c.height) & cv::Rect(0, 0, image.cols, image.rows);
    std::vector<uchar> png;
    cv::imencode(".png", image(rect), png);
    out.emplace_back(png.begin(), png.end());
  }
  return out;
}

}  // namespace

ReportPageResult RunReportPage(const ReportPageOptions& options) {
  ReportPageOptions o = options;
  o.score.errors = true;
  o.score.evaluation.keep_curves = true;
  if (std::string error; !o.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<std::string> inputs = {o.score.gt_path, o.score.pred_path, o.score.splits_path, o.score.static_path,
                                     o.score.gt_read.yolo_names, o.score.gt_read.images_dir, o.images_dir, o.heatmaps_dir,
                                     o.score.pred_categories};
  RefuseOutputOverInput(o.out, inputs, {{o.score.gt_path, {".xml", ".txt"}}, {o.score.pred_path, {".txt"}}});
  ReportPageResult result;
  result.run = RunScore(o.score);
  const ScoreResult& run = result.run;
  HtmlReportContent content;
  content.title = o.title;
  content.inputs = InputsOf(run, o.score);
  content.links = o.links;
  content.worst_split = o.worst_split.empty() ? run.splits.front().name : o.worst_split;
  bool known = false;
  for (const Split& s : run.splits) known = known || s.name == content.worst_split;
  if (!known) throw std::invalid_argument("--worst-split: no split is named \"" + PrintableText(content.worst_split) + "\"");
  if (o.images_dir.empty()) {
    content.images_note = "No pictures: give the images' folder (--images) to see the images that lose the most AP.";
  } else if (o.worst == 0) {
    content.images_note = "No pictures (--worst 0).";
  } else {
    const ScratchFolder scratch;
    DrawOptions d;
    d.gt_path = o.score.gt_path;
    d.gt_read = o.score.gt_read;
    d.pred_path = o.score.pred_path;
    d.heatmaps_dir = o.heatmaps_dir;
    d.static_path = o.score.static_path;
    d.images_dir = o.images_dir;
    d.worst = o.worst;
    d.split = content.worst_split;
    d.splits_path = o.score.splits_path;
    d.cols = 1;
    d.cell_width = o.thumbnail_width;
    const ErrorOptions& eo = run.errors.front().options;
    d.foreground_iou = eo.foreground_iou;
    d.background_iou = eo.background_iou;
    d.max_dets = eo.max_dets;
    d.out = {(fs::path(scratch.path()) / "thumbnails.png").string()};
    const DrawResult thumbs = RunDraw(d);
    const std::vector<std::string> small = CellPngs(thumbs, d.out.front());
    d.worst = 0;
    d.split.clear();
    for (const DrawnCell& c : thumbs.cells) d.keys.push_back(c.key);
    d.cell_width = o.full_width;
    d.out = {(fs::path(scratch.path()) / "full.png").string()};
    const std::vector<std::string> large = d.keys.empty() ? std::vector<std::string>{} : CellPngs(RunDraw(d), d.out.front());
    for (size_t k = 0; k < thumbs.cells.size(); ++k) {
      ReportImage image;
      image.key = thumbs.cells[k].key;
      image.ap_lost = thumbs.cells[k].ap_lost;
      image.thumbnail_png = small[k];
      if (k < large.size()) image.full_png = large[k];
      content.worst.push_back(std::move(image));
    }
    if (content.worst.empty()) content.images_note = "No image of the split loses AP.";
  }
  WriteFileAtomically(o.out, RenderHtmlReport(run, content));
  result.path = o.out;
  result.images = content.worst.size();
  return result;
}

}  // namespace avdet
