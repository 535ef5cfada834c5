// avdet draw: the paper's qualitative figure (Fig. 5), a grid of images with
// the heatmap, the predicted boxes, the ground truth, static vehicles and
// each error's type. The job is pipelines/draw.h.
#include <cstdio>
#include <memory>
#include <optional>

#include "avdet/cli/commands.h"
#include "avdet/pipelines/draw.h"
#include "avdet/pipelines/report_page.h"

namespace avdet::cli {
namespace {

void RunDrawCommand(const DrawOptions& options) {
  const DrawResult result = RunDraw(options);
  for (const std::string& file : result.written) {
    std::printf("wrote %s: %zu images, %d x %d pixels\n", file.c_str(), result.cells.size(), result.width,
                result.height);
  }
}

struct ReportArgs {
  ReportPageOptions options;
  std::string iou = "0.1,0.2,0.3";
  std::optional<double> errors_iou, background_iou;
};

void RunReportCommand(ReportArgs& args) {
  ReportPageOptions& o = args.options;
  o.score.evaluation.iou_thresholds = ParseIouThresholds(args.iou);
  o.score.errors_iou = args.errors_iou;
  o.score.background_iou = args.background_iou;
  const ReportPageResult result = RunReportPage(o);
  for (const std::string& warning : result.run.warnings) std::fprintf(stderr, "avdet: warning: %s\n", warning.c_str());
  std::printf("wrote %s: %zu splits, %zu pictures\n", result.path.c_str(), result.run.result.splits.size(), result.images);
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  ReportPageOptions& o = a->options;
  CLI::App* cmd = app.add_subcommand(
      "report", "one self-contained HTML page of a score run: summary, PR curves, error breakdown, calibration, "
                "the images that lose the most AP");
  cmd->add_option("--gt", o.score.gt_path, "ground truth: COCO JSON, VOC XML directory or YOLO labels directory")
      ->required();
  cmd->add_option("--yolo-names", o.score.gt_read.yolo_names, "YOLO ground truth: data.yaml or classes.txt");
  cmd->add_option("--yolo-images", o.score.gt_read.images_dir, "YOLO ground truth: the images directory");
  cmd->add_option("--pred", o.score.pred_path, "predictions: COCO results JSON or a directory of YOLO prediction files")
      ->required();
  cmd->add_option("--pred-categories", o.score.pred_categories, "names of the predictions' category_id, as avdet score's");
  cmd->add_option("--splits", o.score.splits_path, "splits file (JSON); default: one split \"full\"");
  cmd->add_option("--iou", a->iou, "IoU thresholds, as avdet score's")->capture_default_str();
  cmd->add_option("--errors-iou", a->errors_iou, "the breakdown's foreground IoU (default: the first --iou)");
  cmd->add_option("--background-iou", a->background_iou,
                  "the breakdown's background IoU (default: the lower of 0.1 and half the foreground IoU)");
  cmd->add_option("--static", o.score.static_path, "static vehicles (ground truth keyed as --gt's): the static error type");
  cmd->add_option("--cd-min-score", o.score.evaluation.center_distance.min_score, "CD uses predictions with score >= this")
      ->capture_default_str();
  cmd->add_flag("--drop-unknown", o.score.drop_unknown, "drop predictions for images not in the ground truth");
  cmd->add_option("--images", o.images_dir, "the folder the image keys name files in: pictures of the worst images");
  cmd->add_option("--heatmaps", o.heatmaps_dir, "heatmaps folder, blended over the pictures");
  cmd->add_option("--worst", o.worst, "pictures of the N images that lose the most AP")->capture_default_str();
  cmd->add_option("--worst-split", o.worst_split, "the split they come from (default: the first)");
  cmd->add_option("--title", o.title, "the page's title")->capture_default_str();
  cmd->add_option("--threads", o.score.evaluation.num_threads, "threads (0: one per core)")->capture_default_str();
  cmd->add_option("--out", o.out, "the page: FILE.html (written atomically)")->required();
  cmd->callback([a] { RunReportCommand(*a); });
}

void AddDrawCommand(CLI::App& app) {
  auto o = std::make_shared<DrawOptions>();
  CLI::App* cmd = app.add_subcommand(
      "draw", "the qualitative figure: images with heatmap, predictions (green), ground truth (blue), "
              "static vehicles (dashed) and each error's type, as PNG and SVG");
  cmd->add_option("--gt", o->gt_path, "ground truth: COCO JSON, VOC XML directory or YOLO labels directory")
      ->required();
  cmd->add_option("--yolo-names", o->gt_read.yolo_names, "YOLO ground truth: data.yaml or classes.txt");
  cmd->add_option("--yolo-images", o->gt_read.images_dir, "YOLO ground truth: the images directory");
  cmd->add_option("--pred", o->pred_path, "predictions: COCO results JSON or a directory of YOLO prediction files")
      ->required();
  cmd->add_option("--images", o->images_dir,
                  "the folder the image keys name files in (<key>.jpg, .png, ...; the synthetic dataset's test/)")
      ->required();
  cmd->add_option("--heatmaps", o->heatmaps_dir, "heatmaps folder (<key>.npy, .png, .tiff), blended over the images");
  cmd->add_option("--static", o->static_path,
                  "static vehicles: ground truth of the same images (COCO, VOC, YOLO), drawn dashed; false "
                  "positives on them are `static` errors");
  cmd->add_option("--keys", o->keys, "the images drawn, by key, in this order")->delimiter(',');
  cmd->add_option("--worst", o->worst, "instead: the N images of --split that lose the most AP");
  cmd->add_option("--split", o->split, "with --worst: the split (\"full\": every image)");
  cmd->add_option("--splits", o->splits_path, "splits file (JSON); default: one split \"full\"");
  cmd->add_option("--cols", o->cols, "columns of the grid")->capture_default_str();
  cmd->add_option("--cell-width", o->cell_width, "pixels of each image in the figure")->capture_default_str();
  cmd->add_option("--heatmap-alpha", o->heatmap_alpha, "the heatmap's weight over the image")
      ->check(FiniteIn(0, 1))
      ->capture_default_str();
  cmd->add_option("--min-score", o->min_score, "predictions drawn: score >= this")
      ->check(FiniteIn(-1e300, 1e300))
      ->capture_default_str();
  cmd->add_option("--iou", o->foreground_iou, "the error breakdown's foreground IoU")
      ->check(FiniteIn(0, 1))
      ->capture_default_str();
  cmd->add_option("--background-iou", o->background_iou, "the error breakdown's background IoU")
      ->check(FiniteIn(0, 1))
      ->capture_default_str();
  cmd->add_option("--max-dets", o->max_dets, "predictions per image taken, highest score first; 0 keeps all")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "the figure: FILE.png and/or FILE.svg (written atomically)")->required();
  cmd->callback([o] { RunDrawCommand(*o); });
}

}  // namespace avdet::cli
