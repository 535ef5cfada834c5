// avdet baseline NAME, avdet tune NAME: the paper's classical baselines on
// frames, and a grid search of their parameters for the best AP@0.1.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "avdet/baselines/baseline.h"
#include "avdet/cli/commands.h"
#include "avdet/core/split.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/output_files.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/splits_reader.h"
#include "avdet/metrics/evaluation.h"

namespace avdet::cli {
namespace {

using namespace avdet::baselines;

struct BaselineArgs {
  std::string name;
  std::string dataset, frames, video, out;
  std::vector<std::string> only;
  std::vector<std::string> sets;  // NAME=VALUE
  BaselineOptions options;
  std::string flow_backend = "dis-medium";
  bool quiet = false;
};

void AddBaselineOptions(CLI::App* cmd, BaselineArgs* a) {
  std::vector<std::string> names;
  for (auto n : BaselineNames()) names.emplace_back(n);
  cmd->add_option("name", a->name, "baseline: framediff, flow, detector, detector+flow, heatmap")
      ->required()
      ->check(CLI::IsMember(names));
  cmd->add_option("--dataset", a->dataset, "a dataset in the published layout: its test images, each with the frame before it");
  cmd->add_option("--frames", a->frames, "a directory of frames, in the order of the numbers in their names");
  cmd->add_option("--video", a->video, "a video file (keys are frame numbers)");
  cmd->add_option("--only", a->only, "only these keys, comma separated")->delimiter(',');
  cmd->add_option("--threads", a->options.threads, "worker threads")->capture_default_str();
  cmd->add_option("--set", a->sets, "NAME=VALUE: a parameter of the baseline (see docs/baselines.md)");
  cmd->add_option("--flow-backend", a->flow_backend, "dis-ultrafast, dis-fast, dis-medium, farneback, tvl1 or flo")
      ->capture_default_str();
  cmd->add_option("--flo-dir", a->options.flow.flo_dir, "directory of precomputed <key>.flo files (flow backend flo)");
  cmd->add_flag("--camera-motion", a->options.flow.compensate_camera,
                "remove camera motion (a RANSAC homography fitted to the flow) before thresholding");
  cmd->add_option("--model", a->options.detector.model, "detector: a YOLO ONNX model");
  cmd->add_option("--detections", a->options.detector.detections,
                  "detector: exported detections (COCO results JSON; image_id a frame key, its stem, or an "
                  "integer equal to a numeric stem)");
  cmd->add_option("--classes", a->options.detector.classes,
                  "detector: class names kept, comma separated (default car,motorcycle,bus,truck; \"all\" keeps "
                  "every class)")
      ->delimiter(',');
  cmd->add_option("--pred-categories", a->options.detector.pred_categories,
                  "detector: names of the exported category ids: coco (1..90), coco80 (0..79) or a categories "
                  "file")
      ->capture_default_str();
  cmd->add_option("--input-size", a->options.detector.input_size, "detector: model input size")->capture_default_str();
  cmd->add_option("--heatmaps", a->options.heatmap.dir, "heatmap: directory of <key>.{npy,png,tiff}");
  cmd->add_flag("--quiet", a->quiet, "no progress line");
}

// Refuses --only keys that name no frame of the plan.
void CheckOnly(const BaselineArgs& a, const FramePlan& plan) {
  std::set<std::string> planned;
  for (const FramePair& pair : plan.pairs) planned.insert(pair.key);
  for (const std::string& key : plan.skipped) planned.insert(key);
  for (const std::string& key : a.only) {
    if (!planned.count(key)) {
      throw std::invalid_argument("--only: no frame has the key \"" + key + "\"" +
                                  (planned.empty() ? std::string() : "; keys look like \"" + *planned.begin() + "\""));
    }
  }
}

FramePlan Plan(const BaselineArgs& a) {
  const int sources = !a.dataset.empty() + !a.frames.empty() + !a.video.empty();
  if (sources != 1) throw std::invalid_argument("give exactly one of --dataset, --frames, --video");
  const auto kind = BaselineFromName(a.name);
  const bool with_first = kind && !NeedsPreviousFrame(*kind);
  // Every frame first, so that an --only key that names none is an error.
  FramePlan plan = !a.dataset.empty() ? PlanDataset(a.dataset, {}, with_first)
                   : !a.frames.empty() ? PlanDirectory(a.frames, {}, with_first)
                                       : PlanVideo(a.video, {}, with_first);
  if (a.only.empty()) return plan;
  CheckOnly(a, plan);
  const std::set<std::string> only(a.only.begin(), a.only.end());
  std::erase_if(plan.pairs, [&](const FramePair& pair) { return !only.count(pair.key); });
  std::erase_if(plan.skipped, [&](const std::string& key) { return !only.count(key); });
  return plan;
}

BaselineOptions Options(const BaselineArgs& a) {
  BaselineOptions o = a.options;
  o.kind = *BaselineFromName(a.name);
  if (o.detector.classes == std::vector<std::string>{"all"}) o.detector.classes.clear();
  const auto backend = FlowBackendFromName(a.flow_backend);
  if (!backend) throw std::invalid_argument("unknown flow backend " + a.flow_backend);
  o.flow.backend = *backend;
  for (const std::string& s : a.sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("--set expects NAME=VALUE, got " + s);
    size_t used = 0;
    const std::string value = s.substr(eq + 1);
    double v = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) throw std::invalid_argument("--set " + s + ": not a number");
    if (!std::isfinite(v)) throw std::invalid_argument("--set " + s + ": expected a finite number");
    std::string problem;
    if (!o.Set(s.substr(0, eq), v, &problem)) throw std::invalid_argument("--set " + s + ": " + problem);
  }
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  return o;
}

std::function<void(size_t, size_t)> Progress(const std::string& name, bool quiet) {
  if (quiet || !::isatty(2)) return {};
  const auto start = std::chrono::steady_clock::now();
  return [name, start](size_t done, size_t total) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\ravdet baseline %s: %zu/%zu pairs, %.0f pairs/s ", name.c_str(), done, total,
                 s > 0 ? done / s : 0.0);
    if (done == total) std::fprintf(stderr, "\n");
  };
}

void RunBaselineCommand(const BaselineArgs& a) {
  const BaselineOptions options = Options(a);
  const FramePlan plan = Plan(a);
  // Never over an input: the frames the plan reads, the side inputs, and
  // the kinds of file read from the input directories.
  std::vector<std::string> inputs = {a.video, options.detector.detections, options.detector.model};
  for (const FramePair& pair : plan.pairs) {
    if (plan.video.empty()) {
      inputs.push_back(pair.previous_ref);
      inputs.push_back(pair.current_ref);
    }
  }
  const std::vector<std::string> images = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff"};
  RefuseOutputOverInput(a.out, inputs,
                        {{a.frames, images}, {a.dataset, images}, {options.heatmap.dir, {".npy", ".png", ".tif", ".tiff"}},
                         {options.flow.flo_dir, {".flo"}}});
  if (!plan.skipped.empty()) {
    std::fprintf(stderr, "avdet: warning: %zu test image(s) have no earlier frame and get no boxes (first: %s)\n",
                 plan.skipped.size(), plan.skipped.front().c_str());
  }
  const BaselineRun run = RunBaseline(plan, options, Progress(a.name, a.quiet), [](const std::string& warning) {
    std::fprintf(stderr, "avdet: warning: %s\n", warning.c_str());
  });
  WriteFileAtomically(a.out, ResultsJson(run));
  size_t boxes = 0;
  for (const auto& b : run.boxes) boxes += b.size();
  std::printf("%s: %zu frames, %zu boxes in %.2f s (%.0f pairs/s), written to %s\n", a.name.c_str(), run.keys.size(),
              boxes, run.seconds, run.seconds > 0 ? run.keys.size() / run.seconds : 0.0, a.out.c_str());
}

struct TuneArgs {
  BaselineArgs baseline;
  std::string gt, splits, split = "full";
  std::vector<std::string> params;  // NAME=FROM:TO:STEP
};

void RunTuneCommand(const TuneArgs& t) {
  if (t.baseline.dataset.empty()) throw std::invalid_argument("tune runs on a dataset: give --dataset DIR");
  if (t.params.empty()) throw std::invalid_argument("give at least one --param NAME=FROM:TO:STEP");
  struct Axis {
    std::string name;
    std::vector<double> values;
  };
  std::vector<Axis> axes;
  for (const std::string& p : t.params) {
    const size_t eq = p.find('=');
    double from, to, step;
    char c1, c2;
    std::istringstream in(eq == std::string::npos ? "" : p.substr(eq + 1));
    if (eq == std::string::npos || !(in >> from >> c1 >> to >> c2 >> step) || c1 != ':' || c2 != ':' || !(step > 0) ||
        to < from) {
      throw std::invalid_argument("--param expects NAME=FROM:TO:STEP with FROM <= TO and STEP > 0, got " + p);
    }
    if (!std::isfinite(from) || !std::isfinite(to) || !std::isfinite(step)) {
      throw std::invalid_argument("--param " + p + ": FROM, TO and STEP must be finite numbers");
    }
    // The count first: a tiny step would otherwise build a huge grid.
    const double count = std::floor((to - from) / step + 1e-9) + 1;
    if (!(count <= 200)) throw std::invalid_argument("--param " + p + " has more than 200 values");
    Axis axis{p.substr(0, eq), {}};
    for (int k = 0; from + k * step <= to + 1e-9 * step; ++k) axis.values.push_back(from + k * step);
    axes.push_back(axis);
  }
  const GroundTruthSet gt = ReadGroundTruth(t.gt.empty() ? t.baseline.dataset + "/test" : t.gt);
  std::vector<Split> splits = t.splits.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(t.splits);
  const auto chosen = std::find_if(splits.begin(), splits.end(), [&](const Split& s) { return s.name == t.split; });
  if (chosen == splits.end()) throw std::invalid_argument("no split named " + t.split);
  const Split split = *chosen;
  const FramePlan plan = Plan(t.baseline);
  EvaluationOptions eval;
  eval.iou_thresholds = {0.1};
  eval.keep_curves = false;
  // Every point of the grid.
  std::vector<size_t> index(axes.size(), 0);
  std::vector<std::pair<double, std::vector<double>>> rows;
  for (;;) {
    BaselineArgs args = t.baseline;
    std::vector<double> point;
    for (size_t k = 0; k < axes.size(); ++k) {
      point.push_back(axes[k].values[index[k]]);
      args.sets.push_back(axes[k].name + "=" + std::to_string(point.back()));
    }
    const BaselineRun run = RunBaseline(plan, Options(args));
    std::vector<Detection> boxes;
    std::vector<uint32_t> image_of;
    for (size_t i = 0; i < run.keys.size(); ++i) {
      const auto image = gt.FindByKey(run.keys[i]);
      if (!image) continue;
      for (const Detection& d : run.boxes[i]) {
        boxes.push_back(d);
        image_of.push_back(static_cast<uint32_t>(*image));
      }
    }
    PredictionSet preds;
    preds.Assign(gt.NumImages(), boxes, image_of);
    const EvaluationResult r = Evaluate(preds, gt, {split}, eval);
    rows.push_back({r.splits[0].ap[0].ap.value_or(0.0), point});
    size_t k = 0;
    for (; k < axes.size(); ++k) {
      if (++index[k] < axes[k].values.size()) break;
      index[k] = 0;
    }
    if (k == axes.size()) break;
  }
  std::printf("avdet tune %s on split \"%s\" (AP@0.1, coco), %zu points:\n", t.baseline.name.c_str(), t.split.c_str(),
              rows.size());
  for (const Axis& a : axes) std::printf("%12s", a.name.c_str());
  std::printf("%10s\n", "AP@0.1");
  size_t best = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    for (double v : rows[i].second) std::printf("%12g", v);
    std::printf("%10.4f\n", rows[i].first);
    if (rows[i].first > rows[best].first) best = i;
  }
  std::printf("best:");
  for (size_t k = 0; k < axes.size(); ++k) std::printf(" --set %s=%g", axes[k].name.c_str(), rows[best].second[k]);
  std::printf("  (AP@0.1 %.4f)\n", rows[best].first);
}

}  // namespace

void AddBaselineCommands(CLI::App& app) {
  {
    auto args = std::make_shared<BaselineArgs>();
    CLI::App* cmd = app.add_subcommand("baseline", "run a classical baseline on frames; writes COCO results JSON");
    AddBaselineOptions(cmd, args.get());
    cmd->add_option("--out", args->out, "results JSON to write")->required();
    cmd->footer(BaselineParameterReference(/*markdown=*/false));
    cmd->callback([args] { RunBaselineCommand(*args); });
  }
  {
    auto args = std::make_shared<TuneArgs>();
    CLI::App* cmd = app.add_subcommand("tune", "grid search of a baseline's parameters for the best AP@0.1");
    AddBaselineOptions(cmd, &args->baseline);
    cmd->add_option("--gt", args->gt, "ground truth (default: the dataset's test split)");
    cmd->add_option("--splits", args->splits, "splits file");
    cmd->add_option("--split", args->split, "the split to maximise AP@0.1 on")->capture_default_str();
    cmd->add_option("--param", args->params, "NAME=FROM:TO:STEP, one per searched parameter")->required();
    cmd->footer(BaselineParameterReference(/*markdown=*/false));
    cmd->callback([args] { RunTuneCommand(*args); });
  }
}

}  // namespace avdet::cli
