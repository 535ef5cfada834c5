#include "avdet/pipelines/baseline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "avdet/audio/snippets.h"
#include "avdet/audio/srp_phat.h"
#include "avdet/core/error.h"
#include "avdet/core/split.h"
#include "avdet/io/atomic_file.h"
#include "avdet/io/audio_file.h"
#include "avdet/io/image_size.h"
#include "avdet/io/ground_truth_reader.h"
#include "avdet/io/image_sequence.h"
#include "avdet/io/output_files.h"
#include "avdet/io/splits_reader.h"
#include "avdet/metrics/evaluation.h"

namespace avdet {

using baselines::BaselineRun;
using baselines::FramePair;
using baselines::FramePlan;

bool BaselineJobOptions::IsValid(std::string* error) const {
  if (out.empty()) return Invalid(error, "an output file is required");
  if (baseline.kind == baselines::BaselineKind::kSrpPhat && source.dataset.empty()) {
    return Invalid(error, "srp-phat reads the audio of a dataset in the published layout: give --dataset");
  }
  return source.IsValid(error) && baseline.IsValid(error);
}

baselines::BaselineRun RunSrpPhatBaseline(const FramePlan& plan, const std::string& dataset,
                                          const baselines::SrpPhatOptions& options,
                                          const std::function<void(size_t, size_t)>& progress) {
  namespace fs = std::filesystem;
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const auto start = std::chrono::steady_clock::now();
  SteeredPowerOptions steer;
  steer.fft_size = options.fft;
  steer.min_hz = options.min_hz;
  steer.max_hz = options.max_hz;
  steer.interpolation = options.interpolation;
  steer.azimuth_step = options.azimuth_step;
  steer.speed_of_sound = options.speed_of_sound;
  if (!steer.IsValid(&error)) throw std::invalid_argument(error);
  const size_t n = plan.pairs.size();
  BaselineRun run;
  run.keys.resize(n);
  run.boxes.resize(n);
  // The plan's images by scene, in plan order.
  std::vector<std::string> scenes;
  std::map<std::string, std::vector<size_t>> of_scene;
  for (size_t i = 0; i < n; ++i) {
    run.keys[i] = plan.pairs[i].key;
    auto [it, added] = of_scene.try_emplace(plan.pairs[i].scene);
    if (added) scenes.push_back(plan.pairs[i].scene);
    it->second.push_back(i);
  }
  const std::optional<baselines::ArrayGeometry> shared =
      options.array.empty() ? std::nullopt : std::optional(baselines::ReadArrayGeometry(options.array));
  const fs::path train = fs::path(dataset) / "train";
  size_t done = 0;
  for (const std::string& scene : scenes) {
    const baselines::ArrayGeometry geometry =
        shared ? *shared : [&] {
          const std::string path = (train / scene / "scene.json").string();
          if (std::error_code ec; !fs::exists(path, ec)) {
            throw InputError(path, "", "missing: srp-phat needs the microphones' positions and the camera (scene.json "
                                       "of the synthetic dataset, or --array FILE for your own array, docs/formats.md)");
          }
          return baselines::ReadArrayGeometry(path);
        }();
    const std::string frames_dir = (train / scene / "eval" / "cam0_rectified").string();
    const std::vector<Frame> frames = ListFrames(frames_dir);
    const std::vector<double> times = FrameTimes(frames, FrameTimeOptions{}, frames_dir);
    std::map<std::string, double> time_of;
    for (size_t f = 0; f < frames.size(); ++f) time_of[frames[f].stem] = times[f];
    AudioReader reader((train / (scene + ".wav")).string());
    if (static_cast<size_t>(reader.channels()) != geometry.microphones.size()) {
      throw InputError(reader.path(), "", "has " + std::to_string(reader.channels()) + " channel(s) but the array (" +
                                              geometry.path + ") lists " + std::to_string(geometry.microphones.size()) +
                                              " microphones, one per channel in order");
    }
    for (size_t i = 0; i < geometry.microphones.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (cv::norm(geometry.microphones[i] - geometry.microphones[j]) / steer.speed_of_sound >
            MaxPairDelay(steer, reader.sample_rate())) {
          throw InputError(geometry.path, "microphones[" + std::to_string(i) + "]",
                           "lies further from microphone " + std::to_string(j) + " than a frame of fft = " +
                               std::to_string(steer.fft_size) + " samples can delay at " +
                               std::to_string(reader.sample_rate()) + " Hz (a quarter frame); raise fft");
        }
      }
    }
    const std::vector<size_t>& members = of_scene.at(scene);
    std::vector<double> image_times, centres;
    std::vector<std::string> stems;
    for (const size_t i : members) {
      const FramePair& pair = plan.pairs[i];
      const std::string stem = fs::path(pair.current_ref).stem().string();
      const auto it = time_of.find(stem);
      if (it == time_of.end()) {
        throw InputError(pair.current_ref, "", "a test image without its frame in " + frames_dir + " (whose time it needs)");
      }
      const ImageSize size = ReadImageSize(pair.current_ref);
      if (size.width != geometry.width || size.height != geometry.height) {
        throw InputError(pair.current_ref, "", "is " + std::to_string(size.width) + " x " + std::to_string(size.height) +
                                                   " pixels but the camera of " + geometry.path + " is " +
                                                   std::to_string(geometry.width) + " x " + std::to_string(geometry.height));
      }
      image_times.push_back(it->second);
      stems.push_back(stem);
    }
    const int64_t length = std::max<int64_t>(1, std::llround(options.window * reader.sample_rate()));
    CheckSnippetTimes(reader, image_times, length, &stems);
    const double duration = static_cast<double>(reader.frames()) / reader.sample_rate();
    for (const double t : image_times) centres.push_back(std::clamp(t + options.delay, 0.0, duration));
    ForEachSnippet(reader, centres, length, nullptr, [&](size_t k, const std::vector<float>& snippet) {
      const SteeredPower power = SrpPhat(snippet, reader.sample_rate(), geometry.microphones, steer);
      run.boxes[members[k]] = baselines::SrpPhatBoxes(power.azimuth, power.power, geometry, options);
      ++done;
      if (progress && (done % 8 == 0 || done == n)) progress(done, n);
    });
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

baselines::BaselineRun RunBaselineOnSource(const FramePlan& plan, const baselines::FrameSource& source,
                                           const baselines::BaselineOptions& options,
                                           const std::function<void(size_t, size_t)>& progress,
                                           const std::function<void(const std::string&)>& warn) {
  if (options.kind != baselines::BaselineKind::kSrpPhat) return RunBaseline(plan, options, progress, warn);
  if (source.dataset.empty()) {
    throw std::invalid_argument("srp-phat reads the audio of a dataset in the published layout: give --dataset");
  }
  return RunSrpPhatBaseline(plan, source.dataset, options.srp_phat, progress);
}

BaselineJobResult RunBaselineJob(const BaselineJobOptions& options, const std::function<void(size_t, size_t)>& progress,
                                 const std::function<void(const std::string&)>& warn) {
  std::string error;
  if (!options.baseline.IsValid(&error)) throw std::invalid_argument(error);
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  const baselines::BaselineOptions& b = options.baseline;
  const FramePlan plan = PlanFrames(options.source, !baselines::NeedsPreviousFrame(b.kind));
  // Never over an input: the frames the plan reads, the side inputs, and
  // the kinds of file read from the input directories.
  std::vector<std::string> inputs = {options.source.video, b.detector.detections, b.detector.model, b.srp_phat.array};
  for (const FramePair& pair : plan.pairs) {
    if (plan.video.empty()) {
      inputs.push_back(pair.previous_ref);
      inputs.push_back(pair.current_ref);
    }
  }
  RefuseOutputOverInput(options.out, inputs,
                        {{options.source.frames, kFrameImageExtensions},
                         {options.source.dataset, kFrameImageExtensions},
                         {b.heatmap.dir, {".npy", ".png", ".tif", ".tiff"}},
                         {b.flow.flo_dir, {".flo"}}});
  BaselineJobResult result;
  result.skipped = plan.skipped;
  if (!plan.skipped.empty() && warn && !options.source.dataset.empty()) {
    warn(std::to_string(plan.skipped.size()) + " test image(s) have no earlier frame and get no boxes (first: " +
         plan.skipped.front() + ")");
  }
  result.run = RunBaselineOnSource(plan, options.source, b, progress, warn);
  result.no_prediction = plan.skipped.size() + result.run.warmup;
  WriteFileAtomically(options.out, baselines::ResultsJson(result.run));
  for (const auto& boxes : result.run.boxes) result.boxes += boxes.size();
  return result;
}

std::vector<double> TuneAxis::Values() const {
  std::vector<double> values;
  for (int k = 0; from + k * step <= to + 1e-9 * step && k < kMaxTuneValues + 1; ++k) values.push_back(from + k * step);
  return values;
}

long long TuneJobOptions::GridPoints() const {
  long long points = 1;
  for (const TuneAxis& axis : axes) {
    const double count = std::floor((axis.to - axis.from) / axis.step + 1e-9) + 1;
    if (!(count >= 1)) return 0;
    points = count > kMaxTunePoints || points * static_cast<long long>(count) > kMaxTunePoints
                 ? kMaxTunePoints + 1
                 : points * static_cast<long long>(count);
  }
  return points;
}

bool TuneJobOptions::IsValid(std::string* error) const {
  if (!source.IsValid(error)) return false;
  if (source.dataset.empty() && gt.empty()) return Invalid(error, "tune on frames or a video needs --gt");
  if (ReportsElsewhere()) {
    std::string problem;
    if (!report_source.IsValid(&problem)) return Invalid(error, "--report-on: " + problem);
    if (report_source.dataset.empty() && report_gt.empty()) {
      return Invalid(error, "--report-on frames or a video needs --report-gt");
    }
  } else if (!report_gt.empty()) {
    return Invalid(error, "--report-gt needs --report-on naming another frames folder, video or dataset");
  }
  if (axes.empty()) return Invalid(error, "give at least one --param NAME=FROM:TO:STEP");
  for (size_t i = 0; i < axes.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (axes[j].name == axes[i].name) {
        return Invalid(error, "--param " + axes[i].name + " is given twice; give each parameter one grid");
      }
    }
  }
  for (const TuneAxis& axis : axes) {
    if (!std::isfinite(axis.from) || !std::isfinite(axis.to) || !std::isfinite(axis.step)) {
      return Invalid(error, "--param " + axis.name + ": FROM, TO and STEP must be finite numbers");
    }
    if (!(axis.step > 0) || axis.to < axis.from) {
      return Invalid(error, "--param " + axis.name + ": expected FROM <= TO and STEP > 0");
    }
    // The count first: a tiny step would otherwise build a huge grid.
    const double count = std::floor((axis.to - axis.from) / axis.step + 1e-9) + 1;
    if (!(count <= kMaxTuneValues)) {
      return Invalid(error, "--param " + axis.name + " has more than " + std::to_string(kMaxTuneValues) + " values");
    }
    baselines::BaselineOptions probe = baseline;
    for (const double v : axis.Values()) {
      std::string problem;
      if (!probe.Set(axis.name, v, &problem)) return Invalid(error, "--param " + axis.name + ": " + problem);
    }
  }
  if (GridPoints() > kMaxTunePoints) {
    // The exact count, for the message (each axis at most kMaxTuneValues).
    double points = 1;
    std::string factors;
    for (const TuneAxis& axis : axes) {
      const double count = std::floor((axis.to - axis.from) / axis.step + 1e-9) + 1;
      points *= count;
      factors += (factors.empty() ? "" : " x ") + std::to_string(static_cast<long long>(count));
    }
    char text[64];
    std::snprintf(text, sizeof text, "%.0f", points);
    return Invalid(error, "--param: the grid has " + std::string(text) + " points (" + factors + "), each a full run; at most " +
                              std::to_string(kMaxTunePoints) + " (use fewer values or fewer parameters)");
  }
  return baseline.IsValid(error);
}

namespace {

// The ground truth of some images only, in the order given.
GroundTruthSet Subset(const GroundTruthSet& gt, const std::vector<size_t>& images) {
  std::vector<ImageInfo> infos;
  std::vector<std::vector<Detection>> boxes;
  for (size_t i : images) {
    infos.push_back(gt.images()[i]);
    boxes.emplace_back(gt.BoxesOf(i).begin(), gt.BoxesOf(i).end());
  }
  GroundTruthSet out;
  out.Assign(std::move(infos), boxes);
  return out;
}

// A run's boxes as predictions of `gt` (frames without ground truth dropped).
PredictionSet PredictionsOf(const BaselineRun& run, const GroundTruthSet& gt) {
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
  return preds;
}

// The images of one part: a split's (every image of the ground truth in
// it, as `avdet score` counts them), listed keys, or a half of `scored`.
std::vector<size_t> Part(const std::string& spec, bool first_half, const std::vector<size_t>& scored,
                         const GroundTruthSet& gt, const std::vector<Split>& splits, const char* option,
                         std::string* description, bool whole = false) {
  std::vector<size_t> out;
  if (spec.empty() && whole) {
    *description = "every scored image";
    return scored;
  }
  if (spec.empty()) {
    const size_t half = scored.size() / 2;
    out.assign(first_half ? scored.begin() : scored.begin() + static_cast<std::ptrdiff_t>(half),
               first_half ? scored.begin() + static_cast<std::ptrdiff_t>(half) : scored.end());
    *description = std::string(first_half ? "the first" : "the second") + " half of the scored images";
    return out;
  }
  for (const Split& split : splits) {
    if (split.name != spec) continue;
    for (size_t i = 0; i < gt.NumImages(); ++i) {
      if (split.Contains(gt.images()[i])) out.push_back(i);
    }
    *description = "split \"" + spec + "\"";
    return out;
  }
  std::stringstream keys(spec);
  for (std::string key; std::getline(keys, key, ',');) {
    const auto image = gt.FindByKey(key);
    if (!image) {
      throw std::invalid_argument(std::string(option) + ": \"" + PrintableText(key) + "\" is neither a split of the splits file nor "
                                  "an image key of the ground truth");
    }
    // A key twice would count its image twice in the AP.
    if (std::find(out.begin(), out.end(), *image) != out.end()) {
      throw std::invalid_argument(std::string(option) + ": \"" + PrintableText(key) + "\" is given twice");
    }
    out.push_back(*image);
  }
  *description = std::to_string(out.size()) + " listed image(s)";
  return out;
}

}  // namespace

TuneJobResult RunTuneJob(const TuneJobOptions& options, const std::function<void(const TuneEstimate&)>& estimate) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<std::vector<double>> values;
  for (const TuneAxis& axis : options.axes) values.push_back(axis.Values());
  const GroundTruthSet gt = ReadGroundTruth(options.gt.empty() ? options.source.dataset + "/test" : options.gt);
  const std::vector<Split> splits = options.splits.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(options.splits);
  const FramePlan plan = PlanFrames(options.source, !baselines::NeedsPreviousFrame(options.baseline.kind));
  if (!options.preset_out.empty()) {
    const baselines::BaselineOptions& b = options.baseline;
    RefuseOutputOverInput(options.preset_out,
                          {options.gt, options.splits, options.source.video, b.detector.detections, b.detector.model,
                           b.srp_phat.array,
                           options.report_gt, options.report_source.video},
                          {{options.source.frames, kFrameImageExtensions},
                           {options.source.dataset, kFrameImageExtensions},
                           {options.report_source.frames, kFrameImageExtensions},
                           {options.report_source.dataset, kFrameImageExtensions},
                           {b.heatmap.dir, {".npy", ".png", ".tif", ".tiff"}},
                           {b.flow.flo_dir, {".flo"}}});
  }
  // The scored images: those of a plan with ground truth, in plan order.
  auto scored_of = [](const FramePlan& p, const GroundTruthSet& g) {
    std::vector<size_t> scored;
    for (const FramePair& pair : p.pairs) {
      if (const auto image = g.FindByKey(pair.key)) scored.push_back(*image);
    }
    return scored;
  };
  const bool elsewhere = options.ReportsElsewhere();
  const GroundTruthSet other_gt =
      elsewhere ? ReadGroundTruth(options.report_gt.empty() ? options.report_source.dataset + "/test" : options.report_gt)
                : GroundTruthSet{};
  const FramePlan other_plan =
      elsewhere ? PlanFrames(options.report_source, !baselines::NeedsPreviousFrame(options.baseline.kind)) : FramePlan{};
  const GroundTruthSet& report_from = elsewhere ? other_gt : gt;
  const std::vector<size_t> scored = scored_of(plan, gt);
  TuneJobResult result;
  const std::vector<size_t> tune_part =
      Part(options.tune_on, true, scored, gt, splits, "--tune-on", &result.tune_on, elsewhere);
  const std::vector<size_t> report_part =
      Part(options.report_on, false, elsewhere ? scored_of(other_plan, other_gt) : scored, report_from,
           splits, "--report-on", &result.report_on, elsewhere);
  if (elsewhere) {
    const baselines::FrameSource& r = options.report_source;
    result.report_on = (!r.frames.empty() ? r.frames : !r.dataset.empty() ? r.dataset : r.video) + ", " + result.report_on;
  }
  if (tune_part.empty()) throw std::invalid_argument("--tune-on: " + result.tune_on + " holds no image");
  if (report_part.empty()) throw std::invalid_argument("--report-on: " + result.report_on + " holds no image");
  result.tune_images = tune_part.size();
  result.report_images = report_part.size();
  const GroundTruthSet tune_gt = Subset(gt, tune_part), report_gt = Subset(report_from, report_part);
  EvaluationOptions eval;
  eval.iou_thresholds = {0.1};
  eval.keep_curves = false;
  BaselineRun best_run;
  baselines::BaselineOptions best_options = options.baseline;
  std::vector<size_t> index(values.size(), 0);
  for (;;) {
    baselines::BaselineOptions b = options.baseline;
    TunePoint point;
    for (size_t k = 0; k < values.size(); ++k) {
      point.values.push_back(values[k][index[k]]);
      if (!b.Set(options.axes[k].name, point.values.back(), &error)) throw std::invalid_argument(error);
    }
    if (result.points.empty() && estimate) {
      TuneEstimate e;
      e.points = options.GridPoints();
      e.pairs = plan.pairs.size();
      estimate(e);
    }
    const auto started = std::chrono::steady_clock::now();
    BaselineRun run = RunBaselineOnSource(plan, options.source, b);
    const EvaluationResult r = Evaluate(PredictionsOf(run, tune_gt), tune_gt, {FullSplit()}, eval);
    point.ap = r.splits[0].ap[0].ap.value_or(0.0);
    if (result.points.empty() && estimate) {
      TuneEstimate e;
      e.points = options.GridPoints();
      e.pairs = plan.pairs.size();
      e.first_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      e.total_s = e.first_s * static_cast<double>(e.points);
      estimate(e);
    }
    if (result.points.empty() || point.ap > result.points[result.best].ap) {
      result.best = result.points.size();
      best_run = std::move(run);
      best_options = b;
    }
    result.points.push_back(std::move(point));
    size_t k = 0;
    for (; k < values.size(); ++k) {
      if (++index[k] < values[k].size()) break;
      index[k] = 0;
    }
    if (k == values.size()) break;
  }
  EvaluationOptions report_eval;
  report_eval.keep_curves = false;
  if (elsewhere) best_run = RunBaselineOnSource(other_plan, options.report_source, best_options);
  result.report = Evaluate(PredictionsOf(best_run, report_gt), report_gt, {Split{"report", {"*"}}}, report_eval);
  result.preset.baseline = std::string(baselines::BaselineName(options.baseline.kind));
  for (const BoundParameter& p : best_options.Parameters()) result.preset.parameters.emplace_back(std::string(p.spec->name), p.Get());
  result.preset.tuned_text = {{"tune_on", result.tune_on}, {"report_on", result.report_on}};
  const SplitResult& s = result.report.splits[0];
  result.preset.tuned_numbers = {{"tune_images", static_cast<double>(result.tune_images)},
                                 {"tune_AP@0.1", result.points[result.best].ap},
                                 {"report_images", static_cast<double>(result.report_images)}};
  for (const ApResult& ap : s.ap) {
    char key[32];
    std::snprintf(key, sizeof(key), "report_AP@%g", ap.iou_threshold);
    result.preset.tuned_numbers.emplace_back(key, ap.ap);
  }
  result.preset.tuned_numbers.emplace_back("report_CD", s.center_distance.cd);
  if (!options.preset_out.empty()) WriteFileAtomically(options.preset_out, BaselinePresetJson(result.preset));
  return result;
}

}  // namespace avdet
