// avdet score: AP and CD of a predictions file against ground truth.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "avdet/cli/commands.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/io/process_memory.h"
#include "avdet/pipelines/score.h"
#include "avdet/report/score_report.h"

namespace avdet::cli {
namespace {

struct ScoreArgs {
  ScoreOptions options;
  std::string iou = "0.1,0.2,0.3";
  std::string protocol = "coco";
  std::string format = "table";
  std::string out;
  std::string per_image;
  bool no_curves = false;
  bool full_curves = false;
  bool timing = false;
  std::optional<double> errors_iou, background_iou;
};

// Prints the wall time of each phase to stderr when enabled.
class PhaseTimer {
 public:
  explicit PhaseTimer(bool enabled) : enabled_(enabled), last_(Clock::now()) {}
  void Mark(const char* phase) {
    if (!enabled_) return;
    const auto now = Clock::now();
    Print(phase, std::chrono::duration<double>(now - last_).count(), PeakMib());
    last_ = now;
  }
  // The stages a library call timed itself, then the rest of its time. A
  // stage that ran beside the one before it adds only the time it outlasted it.
  void Mark(const char* phase, const std::vector<ScoreStage>& stages) {
    if (!enabled_) return;
    const auto now = Clock::now();
    double rest = std::chrono::duration<double>(now - last_).count();
    for (size_t k = 0; k < stages.size(); ++k) {
      const ScoreStage& stage = stages[k];
      Print(stage.beside ? (stage.name + " (at once)").c_str() : stage.name.c_str(), stage.seconds, stage.peak_mib);
      rest -= stage.beside && k > 0 ? std::max(0.0, stage.seconds - stages[k - 1].seconds) : stage.seconds;
    }
    Print(phase, rest, PeakMib());
    last_ = now;
  }

 private:
  static void Print(const char* phase, double seconds, double peak_mib = -1) {
    if (peak_mib > 0) {
      std::fprintf(stderr, "avdet: %-34s %8.1f ms  peak %6.1f MiB\n", phase, seconds * 1000, peak_mib);
    } else {
      std::fprintf(stderr, "avdet: %-34s %8.1f ms\n", phase, seconds * 1000);
    }
  }
  static double PeakMib() { return PeakResidentMib(); }

  using Clock = std::chrono::steady_clock;
  bool enabled_;
  Clock::time_point last_;
};

void RunScoreCommand(ScoreArgs& args) {
  ScoreOptions& options = args.options;
  options.evaluation.protocol = *ProtocolFromName(args.protocol);  // validated by CLI11
  options.evaluation.iou_thresholds = ParseIouThresholds(args.iou);
  const ReportFormat format = *ReportFormatFromName(args.format);
  // Only JSON shows curves: every point with --full-curves, else the
  // protocol's fixed points (kept beside the AP, no curve needed) or, for
  // voc, the points where recall changes (read from the curve).
  options.evaluation.keep_curves = !args.no_curves && format == ReportFormat::kJson &&
                                   (args.full_curves || options.evaluation.protocol == Protocol::kVoc);
  options.errors_iou = args.errors_iou;
  options.background_iou = args.background_iou;
  options.errors = options.errors || args.errors_iou || args.background_iou || !options.static_path.empty();
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const std::vector<std::string> inputs = {options.gt_path, options.pred_path, options.splits_path,
                                           options.gt_read.yolo_names, options.gt_read.images_dir,
                                           options.pred_categories, options.static_path};
  for (const std::string* out : {&args.out, &args.per_image}) {
    if (!out->empty()) {
      RefuseOutputOverInput(*out, inputs, {{options.gt_path, {".xml", ".txt"}}, {options.pred_path, {".txt"}}});
    }
  }
  RefuseOverlappingOutputs({{"--out", args.out}, {"--per-image", args.per_image}});

  PhaseTimer timer(args.timing);
  const ScoreResult run = RunScore(options);
  timer.Mark("options, classes, other", run.stages);
  for (const std::string& note : run.notes) std::cerr << "avdet: note: " << note << "\n";
  for (const std::string& warning : run.warnings) std::cerr << "avdet: warning: " << warning << "\n";
  for (const SplitResult& s : run.result.splits) {
    if (s.num_images == 0) {
      std::cerr << "avdet: warning: split \"" << s.name << "\" matches no image\n";
    }
  }
  ScoreReportOptions report;
  report.curves = !args.no_curves;
  report.full_curves = args.full_curves;
  const std::string text = RenderScore(run, InputsOf(run, options), format, report);
  if (!args.per_image.empty()) {
    const bool json = std::filesystem::path(args.per_image).extension() == ".json";
    WriteFileAtomically(args.per_image, RenderPerImage(run, json));
  }
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomically(args.out, text);
  }
  timer.Mark("report");
}

}  // namespace

void AddScoreCommand(CLI::App& app) {
  auto args = std::make_shared<ScoreArgs>();
  ScoreOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "score", "AP at IoU thresholds and the centre-distance metric CD, per split and per class");
  cmd->add_option("--gt", o.gt_path,
                  "ground truth: a COCO JSON file, a directory of Pascal VOC XML files, or a YOLO labels "
                  "directory (<stem>.txt: class cx cy w h, normalised)")
      ->required();
  cmd->add_option("--pred", o.pred_path,
                  "predictions: COCO results JSON, or a directory of YOLO prediction files "
                  "(class cx cy w h conf)")
      ->required();
  cmd->add_option("--yolo-names", o.gt_read.yolo_names,
                  "YOLO class names: an Ultralytics data.yaml (names: list or map) or a classes.txt");
  cmd->add_option("--images", o.gt_read.images_dir,
                  "YOLO: the images directory (default: the labels path with its last \"labels\" "
                  "component replaced by \"images\")");
  cmd->add_option("--iou", args->iou,
                  "IoU thresholds: numbers and start:stop:step ranges, comma separated "
                  "(0.5:0.95:0.05 is COCO's ten, as np.linspace)")
      ->capture_default_str();
  cmd->add_option("--protocol", args->protocol, "AP protocol: coco, voc or voc11")
      ->check(CLI::IsMember({"coco", "voc", "voc11"}))
      ->capture_default_str();
  cmd->add_option("--classes", o.classes,
                  "class names to score, comma separated, on both sides (compared exactly); pooled "
                  "into one class and matched class-agnostically unless --per-class")
      ->delimiter(',');
  cmd->add_flag("--per-class", o.per_class,
                "score each selected class on its own (every class without --classes), as "
                "pycocotools per category, and their mean");
  cmd->add_option("--pred-categories", o.pred_categories,
                  "names of the predictions' category_id: gt (the ground truth's COCO categories; "
                  "default for COCO ground truth), ultralytics (ids 1..n into the YOLO names; default for "
                  "YOLO ground truth), yolov5 (0..n-1 into them; default for YOLO prediction files), coco "
                  "(COCO ids 1..90; default for VOC), coco80 (0..79), ultralytics:NAMES or yolov5:NAMES (a "
                  "data.yaml or classes.txt, for any ground truth), or a JSON file with a COCO categories list");
  cmd->add_flag("--coco-summary", o.coco_summary,
                "also the twelve figures of COCOeval.summarize() (AP, AP50, AP75, APs/m/l, AR1/10/100, "
                "ARs/m/l)");
  cmd->add_flag("--errors", o.errors,
                "the error breakdown per split (TIDE's types: classification, localisation, both, duplicate, "
                "background, missed, and all false positives or negatives fixed), each as dAP, the AP gained "
                "when that error alone is fixed (docs/metrics.md)");
  cmd->add_option("--errors-iou", args->errors_iou,
                  "the breakdown's foreground IoU (implies --errors; default: the first --iou)");
  cmd->add_option("--background-iou", args->background_iou,
                  "the breakdown's background IoU (implies --errors; default: the lower of 0.1 and half the "
                  "foreground IoU)");
  cmd->add_option("--static", o.static_path,
                  "static vehicles (COCO JSON, VOC or YOLO, keyed as the ground truth): never matched nor missed; a "
                  "false positive on one is the breakdown's \"static\" error (implies --errors)");
  cmd->add_option("--splits", o.splits_path, "splits file (JSON); default: one split \"full\"");
  cmd->add_option("--format", args->format, "output format: table, json, csv or markdown")
      ->check(CLI::IsMember({"table", "json", "csv", "markdown"}))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "write the report here (atomically) instead of stdout");
  cmd->add_option("--per-image", args->per_image,
                  "write per-image counts, TP/FP at each threshold and CD here (CSV, or JSON for a "
                  ".json name)");
  cmd->add_option("--max-dets", o.evaluation.max_dets,
                  "coco: predictions kept per image (per image and class with --per-class), by score; "
                  "0 keeps all")
      ->capture_default_str();
  cmd->add_option("--cd-min-score", o.evaluation.center_distance.min_score,
                  "CD uses predictions with score >= this")
      ->capture_default_str();
  cmd->add_flag("--drop-unknown", o.drop_unknown,
                "drop predictions for images not in the ground truth, with a warning");
  cmd->add_flag("--no-curves", args->no_curves, "leave precision/recall curves out of JSON");
  cmd->add_flag("--full-curves", args->full_curves,
                "JSON: every point of every precision/recall curve (default: the protocol's points)");
  cmd->add_option("--threads", o.evaluation.num_threads,
                  "threads (0: one per core): the predictions opened while the ground truth is read, images "
                  "matched in ranges; every figure is the same for any count")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  cmd->add_flag("--timing", args->timing, "print the wall time of each stage to stderr (reading each input, matching, combining, the report)");
  cmd->callback([args] { RunScoreCommand(*args); });
}

}  // namespace avdet::cli
