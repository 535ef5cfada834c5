#include "avdet/pipelines/baseline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/core/split.h"
#include "avdet/io/atomic_file.h"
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
  return source.IsValid(error) && baseline.IsValid(error);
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
  std::vector<std::string> inputs = {options.source.video, b.detector.detections, b.detector.model};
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
  if (!plan.skipped.empty() && warn) {
    warn(std::to_string(plan.skipped.size()) + " test image(s) have no earlier frame and get no boxes (first: " +
         plan.skipped.front() + ")");
  }
  result.run = RunBaseline(plan, b, progress, warn);
  WriteFileAtomically(options.out, baselines::ResultsJson(result.run));
  for (const auto& boxes : result.run.boxes) result.boxes += boxes.size();
  return result;
}

std::vector<double> TuneAxis::Values() const {
  std::vector<double> values;
  for (int k = 0; from + k * step <= to + 1e-9 * step && k < kMaxTuneValues + 1; ++k) values.push_back(from + k * step);
  return values;
}

bool TuneJobOptions::IsValid(std::string* error) const {
  if (source.dataset.empty()) return Invalid(error, "tune runs on a dataset: give --dataset DIR");
  if (!source.IsValid(error)) return false;
  if (axes.empty()) return Invalid(error, "give at least one --param NAME=FROM:TO:STEP");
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
  return baseline.IsValid(error);
}

TuneJobResult RunTuneJob(const TuneJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  std::vector<std::vector<double>> values;
  for (const TuneAxis& axis : options.axes) values.push_back(axis.Values());
  const GroundTruthSet gt = ReadGroundTruth(options.gt.empty() ? options.source.dataset + "/test" : options.gt);
  const std::vector<Split> splits = options.splits.empty() ? std::vector<Split>{FullSplit()} : ReadSplits(options.splits);
  const auto chosen = std::find_if(splits.begin(), splits.end(), [&](const Split& s) { return s.name == options.split; });
  if (chosen == splits.end()) throw std::invalid_argument("no split named " + options.split);
  const Split split = *chosen;
  const FramePlan plan = PlanFrames(options.source, !baselines::NeedsPreviousFrame(options.baseline.kind));
  EvaluationOptions eval;
  eval.iou_thresholds = {0.1};
  eval.keep_curves = false;
  TuneJobResult result;
  std::vector<size_t> index(values.size(), 0);
  for (;;) {
    baselines::BaselineOptions b = options.baseline;
    TunePoint point;
    for (size_t k = 0; k < values.size(); ++k) {
      point.values.push_back(values[k][index[k]]);
      if (!b.Set(options.axes[k].name, point.values.back(), &error)) throw std::invalid_argument(error);
    }
    const BaselineRun run = RunBaseline(plan, b);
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
    point.ap = r.splits[0].ap[0].ap.value_or(0.0);
    if (point.ap > (result.points.empty() ? -1.0 : result.points[result.best].ap)) result.best = result.points.size();
    result.points.push_back(std::move(point));
    size_t k = 0;
    for (; k < values.size(); ++k) {
      if (++index[k] < values[k].size()) break;
      index[k] = 0;
    }
    if (k == values.size()) break;
  }
  return result;
}

}  // namespace avdet
