// avdet score: AP and CD of a predictions file against ground truth.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "avdet/cli/commands.h"
#include "avdet/core/split.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/splits_reader.h"
#include "avdet/metrics/evaluation.h"
#include "avdet/report/score_report.h"

namespace avdet::cli {
namespace {

struct ScoreArgs {
  std::string gt;
  std::string pred;
  std::vector<double> iou = {0.1, 0.2, 0.3};
  std::string protocol = "coco";
  std::string splits;
  std::string format = "table";
  std::string out;
  int max_dets = 100;
  double cd_min_score = 0.5;
  std::vector<std::string> classes;
  bool drop_unknown = false;
  bool no_curves = false;
  bool timing = false;
};

// Prints the wall time of each phase to stderr when enabled.
class PhaseTimer {
 public:
  explicit PhaseTimer(bool enabled) : enabled_(enabled), last_(Clock::now()) {}
  void Mark(const char* phase) {
    if (!enabled_) return;
    const auto now = Clock::now();
    std::fprintf(stderr, "avdet: %-16s %8.1f ms\n", phase,
                 std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  Clock::time_point last_;
};

void RunScore(const ScoreArgs& args) {
  EvaluationOptions options;
  options.protocol = *ProtocolFromName(args.protocol);  // validated by CLI11
  options.iou_thresholds = args.iou;
  options.max_dets = args.max_dets;
  options.center_distance.min_score = args.cd_min_score;
  options.keep_curves = !args.no_curves && args.format == "json";  // only JSON shows them
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const ReportFormat format = *ReportFormatFromName(args.format);

  PhaseTimer timer(args.timing);
  const GroundTruthSet gt = ReadGroundTruth(args.gt, args.classes);
  timer.Mark("ground truth");
  const PredictionSet preds =
      ReadCocoResults(args.pred, gt, ResultsReadOptions{args.drop_unknown});
  timer.Mark("predictions");
  if (preds.num_dropped_unknown > 0) {
    std::cerr << "avdet: warning: dropped " << preds.num_dropped_unknown << " of "
              << preds.num_read << " predictions whose image is not in " << args.gt << "\n";
  }
  const std::vector<Split> splits =
      args.splits.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(args.splits);

  const EvaluationResult result = Evaluate(preds, gt, splits, options);
  timer.Mark("evaluation");
  for (const SplitResult& s : result.splits) {
    if (s.num_images == 0) {
      std::cerr << "avdet: warning: split \"" << s.name << "\" matches no image\n";
    }
  }
  ScoreInputs inputs{args.gt,          args.pred,     args.splits,
                     gt.NumImages(), gt.NumBoxes(), preds.num_read,
                     preds.num_dropped_unknown};
  const std::string report = RenderScoreReport(result, inputs, format);
  if (args.out.empty()) {
    std::cout << report;
  } else {
    WriteFileAtomically(args.out, report);
  }
  timer.Mark("report");
}

}  // namespace

void AddScoreCommand(CLI::App& app) {
  auto args = std::make_shared<ScoreArgs>();
  CLI::App* cmd = app.add_subcommand(
      "score", "AP at IoU thresholds and the centre-distance metric CD, per split");
  cmd->add_option("--gt", args->gt,
                  "ground truth: a directory of Pascal VOC XML files or a COCO JSON file")
      ->required();
  cmd->add_option("--pred", args->pred, "predictions as COCO results JSON")->required();
  cmd->add_option("--iou", args->iou, "IoU thresholds, comma separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--protocol", args->protocol, "AP protocol: coco, voc or voc11")
      ->check(CLI::IsMember({"coco", "voc", "voc11"}))
      ->capture_default_str();
  cmd->add_option("--splits", args->splits, "splits file (JSON); default: one split \"full\"");
  cmd->add_option("--format", args->format, "output format: table, json, csv or markdown")
      ->check(CLI::IsMember({"table", "json", "csv", "markdown"}))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "write the report here (atomically) instead of stdout");
  cmd->add_option("--max-dets", args->max_dets,
                  "coco: predictions kept per image, by score; 0 keeps all")
      ->capture_default_str();
  cmd->add_option("--cd-min-score", args->cd_min_score,
                  "CD uses predictions with score >= this")
      ->capture_default_str();
  cmd->add_option("--classes", args->classes,
                  "ground-truth class names that are vehicles, comma separated (default: all)")
      ->delimiter(',');
  cmd->add_flag("--drop-unknown", args->drop_unknown,
                "drop predictions for images not in the ground truth, with a warning");
  cmd->add_flag("--no-curves", args->no_curves, "leave precision/recall curves out of JSON");
  cmd->add_flag("--timing", args->timing, "print the wall time of each phase to stderr");
  cmd->callback([args] { RunScore(*args); });
}

}  // namespace avdet::cli
