// avdet baseline NAME, avdet tune NAME: the paper's classical baselines on
// frames, and a grid search of their parameters for the best AP@0.1.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

#include "avdet/baselines/baseline.h"
#include "avdet/cli/commands.h"
#include "avdet/pipelines/baseline.h"

namespace avdet::cli {
namespace {

using namespace avdet::baselines;

struct BaselineArgs {
  std::string name;
  FrameSource source;
  std::vector<std::string> sets;  // NAME=VALUE
  std::string preset;             // a preset file, applied before the --set values
  BaselineOptions options;
  std::string flow_backend = "dis-medium";
  std::string camera_motion = "auto";  // "" when given bare: on
  bool quiet = false;
};

void AddBaselineOptions(CLI::App* cmd, BaselineArgs* a) {
  std::vector<std::string> names;
  for (auto n : BaselineNames()) names.emplace_back(n);
  std::string listed;
  for (const std::string& n : names) listed += (listed.empty() ? "" : ", ") + n;
  cmd->add_option("name", a->name, "baseline: " + listed)
      ->required()
      ->check(CLI::IsMember(names));
  cmd->add_option("--dataset", a->source.dataset, "a dataset in the published layout: its test images, each with the frame before it");
  cmd->add_option("--frames", a->source.frames, "a directory of frames, in the order of the numbers in their names");
  cmd->add_option("--video", a->source.video, "a video file (keys are frame numbers)");
  cmd->add_option("--only", a->source.only, "only these keys, comma separated")->delimiter(',');
  cmd->add_option("--frame-gap", a->source.gap_s,
                  "pair each frame with the latest one at least this many seconds back (the source's rate: a "
                  "video's, --fps, the dataset's timestamps; 0: the previous frame)")
      ->capture_default_str();
  cmd->add_option("--frame-gap-frames", a->source.gap_frames, "pair each frame with the one this many frames back (overrides --frame-gap)");
  cmd->add_option("--fps", a->source.fps, "--frames: the directory's frame rate (default: unknown, consecutive frames)");
  cmd->add_option("--threads", a->options.threads, "worker threads")->capture_default_str();
  cmd->add_option("--preset", a->preset, "a preset file (avdet tune --preset-out): its parameters, before any --set");
  cmd->add_option("--set", a->sets, "NAME=VALUE: a parameter of the baseline (see docs/baselines.md)")
      ->type_name("NAME=VALUE");
  cmd->add_option("--flow-backend", a->flow_backend, "dis-ultrafast, dis-fast, dis-medium, farneback, tvl1 or flo")
      ->capture_default_str();
  cmd->add_option("--flo-dir", a->options.flow.flo_dir, "directory of precomputed <key>.flo files (flow backend flo)");
  cmd->add_option("--camera-motion", a->camera_motion,
                  "auto (default): measure each sequence's camera motion and compensate where the camera moves; "
                  "on (also the bare flag) or off force it. framediff: the previous frame warped onto the current "
                  "one; flow: a RANSAC homography fitted to the flow, subtracted; bgsub: each frame warped onto the "
                  "sequence's first (docs/baselines.md, \"Camera motion\")")
      ->expected(0, 1)
      ->check(CLI::IsMember({"auto", "on", "off"}));
  cmd->add_option("--model", a->options.detector.model, "detector: a YOLO ONNX model");
  cmd->add_option("--detections", a->options.detector.detections,
                  "detector: exported detections (COCO results JSON; image_id a frame key, its stem, or an "
                  "integer equal to a numeric stem)");
  cmd->add_option("--classes", a->options.detector.classes,
                  "detector: class names kept, comma separated (default car,motorcycle,bus,truck; \"all\" keeps "
                  "every class)")
      ->delimiter(',');
  cmd->add_option("--pred-categories", a->options.detector.pred_categories,
                  "detector: names of the exported category ids: coco (1..90), coco80 (0..79), "
                  "ultralytics:NAMES (1..n into a data.yaml's names), yolov5:NAMES (0..n-1) or a categories file")
      ->capture_default_str();
  cmd->add_option("--input-size", a->options.detector.input_size, "detector: model input size")->capture_default_str();
  cmd->add_option("--heatmaps", a->options.heatmap.dir, "heatmap: directory of <key>.{npy,png,tiff}");
  cmd->add_option("--array", a->options.srp_phat.array,
                  "srp-phat: the microphone array's calibration file (docs/formats.md; default: each scene's "
                  "train/<scene>/scene.json)");
  cmd->add_flag("--quiet", a->quiet, "no progress line");
}

// The options the command line gives: the kind, the backend, each --set.
BaselineOptions Options(const BaselineArgs& a) {
  BaselineOptions o = a.options;
  o.kind = *BaselineFromName(a.name);
  if (o.detector.classes == std::vector<std::string>{"all"}) o.detector.classes.clear();
  const auto backend = FlowBackendFromName(a.flow_backend);
  if (!backend) throw std::invalid_argument("unknown flow backend " + a.flow_backend);
  o.flow.backend = *backend;
  o.camera_motion = a.camera_motion.empty() ? CameraMotionMode::kOn : *CameraMotionModeFromName(a.camera_motion);
  if (!a.preset.empty()) {
    std::string problem;
    if (!o.ApplyPreset(ReadBaselinePreset(a.preset), &problem)) throw std::invalid_argument("--preset " + problem);
  }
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
    std::string problem;
    if (!o.Set(s.substr(0, eq), v, &problem)) throw std::invalid_argument("--set " + s + ": " + problem);
  }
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

struct BaselineCommandArgs {
  BaselineArgs baseline;
  std::string out;
};

void RunBaselineCommand(const BaselineCommandArgs& a) {
  BaselineJobOptions options;
  options.baseline = Options(a.baseline);
  options.source = a.baseline.source;
  options.out = a.out;
  const BaselineJobResult r =
      RunBaselineJob(options, Progress(a.baseline.name, a.baseline.quiet),
                     [](const std::string& warning) { std::fprintf(stderr, "avdet: warning: %s\n", warning.c_str()); });
  // Frames with no prediction by construction: without an earlier frame
  // (each sequence's first), in bgsub's warm-up.
  std::string none;
  if (r.no_prediction > 0) {
    none = "; no prediction by construction for " + std::to_string(r.no_prediction) +
           (r.no_prediction == 1 ? " frame (" : " frames (");
    if (!r.skipped.empty()) none += std::to_string(r.skipped.size()) + " without an earlier frame: " + r.skipped.front();
    if (!r.skipped.empty() && r.skipped.size() > 1) none += ", ...";
    if (r.run.warmup > 0) none += std::string(r.skipped.empty() ? "" : "; ") + std::to_string(r.run.warmup) + " in the warm-up";
    none += ")";
  }
  std::printf("%s: %zu frames, %zu boxes in %.2f s (%.0f pairs/s), written to %s%s\n", a.baseline.name.c_str(),
              r.run.keys.size(), r.boxes, r.run.seconds, r.run.seconds > 0 ? r.run.keys.size() / r.run.seconds : 0.0,
              a.out.c_str(), none.c_str());
  if (const std::string motion = baselines::DescribeMotion(r.run.motion, options.baseline.camera_motion); !motion.empty()) {
    std::printf("%s: %s\n", a.baseline.name.c_str(), motion.c_str());
  }
  if (const std::string sizes = baselines::DescribeSizes(r.run.sizes); !sizes.empty()) {
    std::printf("%s: %s\n", a.baseline.name.c_str(), sizes.c_str());
  }
  if (const std::string dense = baselines::DescribeDense(r.run.sizes); !dense.empty()) {
    std::printf("%s: %s\n", a.baseline.name.c_str(), dense.c_str());
  }
}

struct TuneArgs {
  BaselineArgs baseline;
  std::string gt, splits, tune_on, report_on, report_gt, preset_out;
  std::vector<std::string> params;  // NAME=FROM:TO:STEP
};

TuneAxis ParseAxis(const std::string& p) {
  const size_t eq = p.find('=');
  TuneAxis axis;
  char c1 = 0, c2 = 0;
  std::istringstream in(eq == std::string::npos ? "" : p.substr(eq + 1));
  if (eq == std::string::npos || !(in >> axis.from >> c1 >> axis.to >> c2 >> axis.step) || c1 != ':' || c2 != ':' ||
      !(in >> std::ws).eof()) {
    throw std::invalid_argument("--param expects NAME=FROM:TO:STEP with FROM <= TO and STEP > 0, got " + p);
  }
  axis.name = p.substr(0, eq);
  return axis;
}

// Seconds in words: "4.2 s", "12 min", "3.5 h", "2.1 days".
std::string Duration(double s) {
  char text[32];
  if (s < 60) std::snprintf(text, sizeof text, "%.1f s", s);
  else if (s < 3600) std::snprintf(text, sizeof text, "%.0f min", s / 60);
  else if (s < 86400) std::snprintf(text, sizeof text, "%.1f h", s / 3600);
  else std::snprintf(text, sizeof text, "%.1f days", s / 86400);
  return text;
}

void RunTuneCommand(const TuneArgs& t) {
  TuneJobOptions options;
  options.source = t.baseline.source;
  options.baseline = Options(t.baseline);
  for (const std::string& p : t.params) options.axes.push_back(ParseAxis(p));
  options.gt = t.gt;
  options.splits = t.splits;
  options.tune_on = t.tune_on;
  // --report-on naming a folder: another sequence (a dataset when it holds
  // test/, else frames), paired as the tuned one is.
  if (std::error_code ec; !t.report_on.empty() && std::filesystem::is_directory(t.report_on, ec)) {
    baselines::FrameSource& r = options.report_source;
    r = t.baseline.source;
    r.frames.clear();
    r.dataset.clear();
    r.video.clear();
    r.only.clear();
    (std::filesystem::is_directory(std::filesystem::path(t.report_on) / "test", ec) ? r.dataset : r.frames) = t.report_on;
  } else {
    options.report_on = t.report_on;
  }
  options.report_gt = t.report_gt;
  options.preset_out = t.preset_out;
  // One line on stderr: the grid's size before it starts, the estimate
  // once its first point has run.
  const TuneJobResult r = RunTuneJob(options, [&](const TuneEstimate& e) {
    if (e.first_s < 0) {
      std::fprintf(stderr, "avdet tune %s: %lld grid point%s of %zu frame pairs each; ", t.baseline.name.c_str(), e.points,
                   e.points == 1 ? "" : "s", e.pairs);
    } else {
      std::fprintf(stderr, "the first took %s: about %s in all\n", Duration(e.first_s).c_str(), Duration(e.total_s).c_str());
    }
    std::fflush(stderr);
  });
  std::printf("avdet tune %s on %s (%zu images; AP@0.1, coco), %zu points:\n", t.baseline.name.c_str(),
              r.tune_on.c_str(), r.tune_images, r.points.size());
  for (const TuneAxis& a : options.axes) std::printf("%12s", a.name.c_str());
  std::printf("%10s\n", "AP@0.1");
  for (const TunePoint& p : r.points) {
    for (double v : p.values) std::printf("%12g", v);
    std::printf("%10.4f\n", p.ap);
  }
  std::printf("best:");
  for (size_t k = 0; k < options.axes.size(); ++k) {
    std::printf(" --set %s=%g", options.axes[k].name.c_str(), r.points[r.best].values[k]);
  }
  std::printf("  (AP@0.1 %.4f)\n", r.points[r.best].ap);
  const SplitResult& held = r.report.splits[0];
  std::printf("held out, %s (%zu images):", r.report_on.c_str(), r.report_images);
  for (const ApResult& ap : held.ap) {
    std::printf(" AP@%g %s", ap.iou_threshold, ap.ap ? std::to_string(*ap.ap).substr(0, 6).c_str() : "n/a");
  }
  std::printf(" CD %s\n", held.center_distance.cd ? std::to_string(*held.center_distance.cd).c_str() : "n/a");
  if (!t.preset_out.empty()) std::printf("preset written to %s (avdet baseline --preset)\n", t.preset_out.c_str());
}

}  // namespace

void AddBaselineCommands(CLI::App& app) {
  {
    auto args = std::make_shared<BaselineCommandArgs>();
    CLI::App* cmd = app.add_subcommand("baseline", "run a classical baseline on frames; writes COCO results JSON");
    AddBaselineOptions(cmd, &args->baseline);
    cmd->add_option("--out", args->out, "results JSON to write")->required();
    cmd->footer(BaselineParameterReference(/*markdown=*/false));
    cmd->callback([args] { RunBaselineCommand(*args); });
  }
  {
    auto args = std::make_shared<TuneArgs>();
    CLI::App* cmd = app.add_subcommand("tune", "grid search of a baseline's parameters for the best AP@0.1");
    AddBaselineOptions(cmd, &args->baseline);
    cmd->add_option("--gt", args->gt, "ground truth (default: the dataset's test split; needed for --frames, --video)");
    cmd->add_option("--splits", args->splits, "splits file");
    cmd->add_option("--tune-on", args->tune_on,
                    "SPLIT or KEY,KEY...: the images the grid is scored on (default: the first half of the scored "
                    "images)");
    cmd->add_option("--report-on", args->report_on,
                    "SPLIT or KEY,KEY...: the images the chosen point is reported on (default: the second half); or "
                    "another frames folder or dataset, every scored image of which it is reported on (then --tune-on "
                    "defaults to every scored image of the tuned one)");
    cmd->add_option("--report-gt", args->report_gt,
                    "with --report-on FOLDER: its ground truth (default: a dataset's test split; needed for frames)");
    cmd->add_option("--preset-out", args->preset_out, "write the chosen parameters as a preset file");
    cmd->add_option("--param", args->params, "NAME=FROM:TO:STEP, one per searched parameter")
        ->type_name("NAME=FROM:TO:STEP")
        ->required();
    cmd->footer(BaselineParameterReference(/*markdown=*/false));
    cmd->callback([args] { RunTuneCommand(*args); });
  }
}

}  // namespace avdet::cli
